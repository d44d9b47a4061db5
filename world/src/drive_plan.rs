//! The half of a tick's moves that each robot works out alone: what its wheels do, where
//! it would go unobstructed, what that costs in power, and the heading its odometry
//! measures along. None of it reads another body, so the slots are planned in pieces,
//! over threads for a large swarm ([`crate::parallel`]), with the same result; only the
//! collisions, which see the moves made before, are left to the world's pass in slot
//! order, and of those only the moves that may meet something ([`free_margins`]).

use nalgebra::Point2;
use rayon::prelude::*;
use swarm_protocol::{Action, Command};

use crate::arena::Arena;
use crate::body::{Body, BodyState};
use crate::collision::{free_margin, Discs};
use crate::degradation::{LEFT, RIGHT};
use crate::drive::{integrate, wrap_angle, DiffDrive, SpeedLimits};
use crate::heading::Heading;
use crate::power::PowerModel;

/// What a robot's move is made from: its drive, its power model and the tick's commands.
pub(crate) struct Planner<'a> {
    pub(crate) drive: DiffDrive,
    pub(crate) power: PowerModel,
    /// The wheels' limits `v_{l,r}` by coefficient level.
    pub(crate) speed_limits: &'a SpeedLimits,
    /// The tick, s.
    pub(crate) dt: f64,
    /// `power.load = "command"`: the motor load follows the commanded wheel speed.
    pub(crate) load_from_command: bool,
    /// `power.load_before_limit`: the load is the wheel target, not the limited speed.
    pub(crate) load_before_limit: bool,
    pub(crate) finite_battery: bool,
    pub(crate) bodies: &'a [Body],
    pub(crate) slot_body: &'a [usize],
    /// The tick's valid command per slot.
    pub(crate) commands: &'a [Option<Command>],
}

/// One solid robot's move of a tick, before collisions.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Move {
    /// What the robot asks of the world's resources.
    pub(crate) action: Action,
    /// Where the arc of its wheels' motion ends, unobstructed.
    pub(crate) target: Point2<f64>,
    /// Its heading after the tick, wrapped.
    pub(crate) heading: Heading,
    /// Its angular velocity, rad/s (the odometry's second reading).
    pub(crate) omega: f64,
    /// Cosine and sine of the heading halfway through the tick, along which the odometry
    /// measures the motion that actually happened.
    pub(crate) mid: [f64; 2],
    /// `Delta P` of the tick.
    pub(crate) power: f64,
    /// The energy used so far, this tick's included.
    pub(crate) energy_used: f64,
    /// The battery after this tick's draw (finite batteries only; before any recharge in
    /// the base, which depends on where the robot ends up).
    pub(crate) battery: f64,
}

impl Planner<'_> {
    /// Sets `moves` to every slot's move in slot order (`None` for a slot whose body takes
    /// no space), in pieces over the current pool's threads when the swarm is large.
    pub(crate) fn plan_all(&self, moves: &mut Vec<Option<Move>>) {
        let n = self.slot_body.len();
        moves.clear();
        moves.resize(n, None);
        let Some(len) = crate::parallel::chunk_len(n) else {
            return self.plan_piece(0, moves);
        };
        moves.par_chunks_mut(len).enumerate().for_each(|(k, piece)| self.plan_piece(k * len, piece));
    }

    /// The moves of slots `first..first + moves.len()`.
    fn plan_piece(&self, first: usize, moves: &mut [Option<Move>]) {
        for (k, m) in moves.iter_mut().enumerate() {
            *m = self.plan(first + k);
        }
    }

    /// Slot `slot`'s move.
    fn plan(&self, slot: usize) -> Option<Move> {
        let body = &self.bodies[self.slot_body[slot]];
        if !body.solid() {
            return None;
        }
        let (v, omega, action) = match (body.state, self.commands[slot]) {
            (BodyState::Active, Some(c)) => (c.v, c.omega, Action::from_u32(c.action).unwrap_or_default()),
            (BodyState::Immobile, Some(c)) => (0.0, 0.0, Action::from_u32(c.action).unwrap_or_default()),
            _ => (0.0, 0.0, Action::None),
        };
        let coefficients = [body.coefficients.get(LEFT), body.coefficients.get(RIGHT)];
        let limits = [LEFT, RIGHT].map(|i| self.speed_limits.of(&body.coefficients, i));
        let wheels = self.drive.wheels(v, omega, limits);
        let u = if self.load_from_command {
            let load = if self.load_before_limit { wheels.target } else { wheels.actual };
            load.map(|w| (w.abs() / self.drive.v_max).min(1.0))
        } else {
            [1.0, 1.0]
        };
        let power = self.power.total(coefficients, u);
        let battery =
            if self.finite_battery { (body.battery - power * self.dt).max(0.0) } else { body.battery };
        let theta0 = body.heading.theta;
        let (x, y, h1) = integrate(body.pos.x, body.pos.y, body.heading, wheels.v, wheels.omega, self.dt);
        let mid = body.heading.to(theta0 + 0.5 * wheels.omega * self.dt);
        Some(Move {
            action,
            target: Point2::new(x, y),
            heading: h1.to(wrap_angle(h1.theta)),
            omega: wheels.omega,
            mid: [mid.cos, mid.sin],
            power,
            energy_used: body.energy_used + power * self.dt,
            battery,
        })
    }
}

/// Each slot's [`free_margin`] (`None` where it has no move, or its move may meet
/// something), in pieces over threads for a large swarm, looking 2 radii beyond each
/// move's reach: further than a tick's moves drift in a crowd, near enough to stay among
/// a few cells of the collisions' grid.
pub(crate) fn free_margins(
    arena: &Arena,
    discs: &Discs<'_>,
    (bodies, slot_body): (&[Body], &[usize]),
    moves: &[Option<Move>],
    radius: f64,
    margins: &mut Vec<Option<f64>>,
) {
    let margin = |slot: usize| {
        let m = moves[slot]?;
        let b = slot_body[slot];
        free_margin(arena, discs, b, radius, (bodies[b].pos, m.target), 2.0 * radius)
    };
    let n = moves.len();
    margins.clear();
    margins.resize(n, None);
    let Some(len) = crate::parallel::chunk_len(n) else {
        return margins.iter_mut().enumerate().for_each(|(slot, out)| *out = margin(slot));
    };
    margins.par_chunks_mut(len).enumerate().for_each(|(k, piece)| {
        for (i, out) in piece.iter_mut().enumerate() {
            *out = margin(k * len + i);
        }
    });
}
