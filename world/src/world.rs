//! The world state machine: `step(commands of t) -> observations of t + 1`.

use nalgebra::Point2;
use swarm_protocol::scenario::{Algorithm, Battery, MotorLoad};
use swarm_protocol::{Action, Command, ControllerMode, Observation, Radio, RobotId, Scenario};

use crate::arena::Arena;
use crate::body::{Body, BodyState};
use crate::collision;
use crate::degradation::{degrade_once, Coefficients, SENSOR};
use crate::drive::{DiffDrive, SpeedLimits};
use crate::drive_plan::{free_margins, Move, Planner};
use crate::error::WorldError;
use crate::grid::Grid;
use crate::intake::{self, Rejections};
use crate::noise::SensorNoise;
use crate::observe::{self, Scene, Scratch};
use crate::parallel::chunk_len;
use crate::power::PowerModel;
use crate::radio;
use crate::report::{BodyView, SlotReport};
use crate::resolution::{Resolution, Resolver, Slots};
use crate::sensing::{sensing_range, Seen};
use crate::spawn::Spawner;

/// The world of one trial.
#[derive(Clone, Debug)]
pub struct World {
    scenario: Scenario,
    spawner: Spawner,
    resolver: Resolver,
    arena: Arena,
    drive: DiffDrive,
    /// The drive's wheel limits `v_{l,r}` at every coefficient level.
    speed_limits: SpeedLimits,
    power: PowerModel,
    radius: f64,
    r_max: f64,
    dt: f64,
    levels: u32,
    gps: bool,
    failed_motor_immobilises: bool,
    finite_battery: bool,
    load_before_limit: bool,
    /// `power.load = "command"`: the motor load follows the commanded wheel speed.
    load_from_command: bool,
    /// `sensing.nest_min_range`, m.
    nest_min_range: f64,
    p0: f64,
    collect_distance: f64,
    degrade_every: u64,
    stuck_radius: f64,
    stuck_grace_ticks: u64,
    tick: u64,
    /// Every body ever made, hulks and removed ones included.
    bodies: Vec<Body>,
    /// The body each slot drives.
    slot_body: Vec<usize>,
    resources: Vec<u32>,
    rejections: Rejections,
    observations: Vec<Observation>,
    // Per-tick scratch, kept to avoid allocating in the tick loop.
    commands: Vec<Option<Command>>,
    positions: Vec<Point2<f64>>,
    seen: Vec<Seen>,
    /// Each slot's `RESET` flag of this tick's observation, taken from its body.
    resets: Vec<bool>,
    /// Every body's centre binned, rebuilt before the moves and before sensing.
    grid: Grid,
    /// The candidates of one grid query (moves).
    near: Vec<u32>,
    /// Every slot's move before collisions.
    moves: Vec<Option<Move>>,
    /// Every slot's move's [`collision::free_margin`].
    margins: Vec<Option<f64>>,
    /// The sensors' scratch, one per piece of the slots sensed at once.
    scratch: Vec<Scratch>,
    /// The radio's own grid (slots, under local exchange).
    medium: radio::Medium,
    /// Each slot's radio under local exchange (empty under global, where all are alike).
    radios: Vec<Radio>,
    /// Whether [`World::step_then`] keeps the observations it hands on.
    keep_observations: bool,
    /// Whether `observations` are the current tick's.
    kept: bool,
    /// `[noise]`, or `None` when every sigma is 0.
    noise: Option<SensorNoise>,
}

impl World {
    /// The world of `scenario` at tick 0, with every random choice drawn from `seed`.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Self, WorldError> {
        let arena = Arena::new(scenario);
        let n = scenario.trial.robots;
        let mut spawner = Spawner::new(scenario, seed);
        let bodies = spawner.first_bodies(&arena, n)?;
        let mut world = World {
            scenario: scenario.clone(),
            spawner,
            resolver: Resolver::new(scenario),
            arena,
            drive: DiffDrive {
                wheel_separation: scenario.robot.wheel_separation,
                v_max: scenario.robot.v_max,
                omega_max: scenario.robot.omega_max,
            },
            speed_limits: SpeedLimits::new(scenario.robot.v_max, scenario.degradation_levels()),
            power: PowerModel::new(scenario.power.p0),
            radius: scenario.robot.radius,
            r_max: scenario.robot.r_max,
            dt: scenario.dt(),
            levels: scenario.degradation_levels(),
            gps: scenario.trial.algorithm == Algorithm::Gpf,
            failed_motor_immobilises: scenario.robot.failed_motor_immobilises,
            finite_battery: scenario.power.battery == Battery::Finite,
            load_before_limit: scenario.power.load_before_limit,
            load_from_command: scenario.power.load == MotorLoad::Command,
            nest_min_range: scenario.sensing.nest_min_range,
            p0: scenario.power.p0,
            collect_distance: scenario.foraging.collect_distance,
            degrade_every: scenario.ticks_in(scenario.degradation.period_s).max(1),
            stuck_radius: scenario.metrics.stuck_radius,
            stuck_grace_ticks: scenario.ticks_in(scenario.metrics.stuck_grace_s),
            tick: 0,
            bodies,
            slot_body: (0..n as usize).collect(),
            resources: vec![0; n as usize],
            rejections: Rejections::default(),
            observations: (0..n).map(|i| Observation::empty(0, i)).collect(),
            commands: vec![None; n as usize],
            positions: Vec::with_capacity(n as usize),
            seen: Vec::with_capacity(n as usize),
            resets: Vec::with_capacity(n as usize),
            grid: Grid::default(),
            near: Vec::new(),
            moves: Vec::with_capacity(n as usize),
            margins: Vec::with_capacity(n as usize),
            scratch: Vec::new(),
            medium: radio::Medium::default(),
            radios: Vec::new(),
            keep_observations: true,
            kept: true,
            noise: SensorNoise::new(scenario.noise, seed, n),
        };
        let mut pieces = vec![(); crate::parallel::pieces(n as usize).1];
        world.observe(true, &mut pieces, &|_, _, _| {});
        Ok(world)
    }

    /// The current tick.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The arena.
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// Robot body radius, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The observations of the current tick, one per slot in slot order: those
    /// [`World::new`] and [`World::step`] made, or [`World::step_then`] while the world
    /// keeps them ([`World::keep_observations`]).
    ///
    /// # Panics
    ///
    /// After a [`World::step_then`] that handed them on without keeping them.
    pub fn observations(&self) -> &[Observation] {
        assert!(
            self.kept,
            "the observations of tick {} were handed on, not kept: keep them with \
             World::keep_observations(true) (Simulation::keep_observations in-process)",
            self.tick
        );
        &self.observations
    }

    /// Whether [`World::step_then`] keeps the observations it hands on, so that
    /// [`World::observations`] reads them (it does unless told otherwise). Not keeping
    /// them, it makes each run in a piece's scratch of some 80 KB: a large swarm's
    /// observations, 2.6 KB each, are 26 MB at N = 10,000, past the cache, and writing
    /// them all is much of a tick's memory traffic.
    pub fn keep_observations(&mut self, keep: bool) {
        self.keep_observations = keep;
    }

    /// Refused commands so far.
    pub fn rejections(&self) -> Rejections {
        self.rejections
    }

    /// Every body's centre (live robots and hulks), for invariant checks and drawing.
    pub fn body_positions(&self) -> impl Iterator<Item = (Point2<f64>, BodyState)> + '_ {
        self.bodies.iter().map(|b| (b.pos, b.state))
    }

    /// Every body that takes up space (live robots and hulks), for recording and drawing.
    pub fn bodies(&self) -> Vec<BodyView> {
        self.bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.solid())
            .map(|(id, b)| {
                let range = sensing_range(self.r_max, b.coefficients.get(SENSOR));
                let mode = b.slot.and_then(|s| self.commands[s as usize]).map(|c| (c.mode, c.networked != 0));
                BodyView::of(id as u32, b, range, mode)
            })
            .collect()
    }

    /// The pose `(x, y, theta)` of slot `slot`'s robot.
    pub fn pose(&self, slot: RobotId) -> [f64; 3] {
        let b = &self.bodies[self.slot_body[slot as usize]];
        [b.pos.x, b.pos.y, b.heading.theta]
    }

    /// The coefficients of slot `slot`'s robot.
    pub fn coefficients(&self, slot: RobotId) -> Coefficients {
        self.bodies[self.slot_body[slot as usize]].coefficients
    }

    /// Overrides the coefficients of slot `slot`'s robot (scripted scenes, tests).
    pub fn set_coefficients(&mut self, slot: RobotId, c: Coefficients) {
        let b = self.slot_body[slot as usize];
        self.bodies[b].coefficients = c;
        self.bodies[b].note_failures(self.tick, self.failed_motor_immobilises);
    }

    /// What detection and resolution did so far.
    pub fn resolution(&self) -> &Resolution {
        self.resolver.done()
    }

    /// Applies the commands of the current tick `t`, advances to `t + 1` and returns its
    /// observations. Commands are taken in slot order whatever order they arrive in; a
    /// command for another tick, from an unknown robot, with a non-finite value or a bad
    /// code is refused and counted, and a robot without a valid command stands still.
    pub fn step(&mut self, commands: &[Command]) -> &[Observation] {
        let mut pieces = vec![(); crate::parallel::pieces(self.slot_body.len()).1];
        self.advance(commands);
        self.observe(true, &mut pieces, &|_, _, _| {});
        &self.observations
    }

    /// [`World::step`], handing the observations of `t + 1` on as they are made: every
    /// run of a few consecutive slots' observations goes to `then`, with the first slot
    /// and the `P` of the piece the run is in, before the next are made. An agent that
    /// reads its observation there finds it in the core's cache; once a large swarm's
    /// every observation is made, the first ones are back in memory.
    ///
    /// `pieces` holds one `P` per piece of [`crate::parallel::pieces`] of the slots. The
    /// pieces run over the current rayon pool's threads when the swarm is large, each
    /// piece's runs in slot order; what `then` does changes nothing the world computes.
    /// The world keeps them too unless told not to ([`World::keep_observations`]).
    ///
    /// ```
    /// use swarm_world::{parallel, World};
    /// use swarm_protocol::{Command, Scenario};
    /// let mut world = World::new(&Scenario::default(), 1).unwrap();
    /// let n = world.observations().len();
    /// let idle: Vec<_> = (0..n as u32).map(|i| Command::idle(0, i)).collect();
    /// let mut seen = vec![Vec::new(); parallel::pieces(n).1];
    /// world.keep_observations(false);
    /// world.step_then(&idle, &mut seen, |s, first, obs| s.extend((first..).zip(obs.iter().map(|o| o.robot))));
    /// assert!(seen.concat().iter().all(|&(slot, robot)| robot == slot as u32));
    /// assert_eq!(seen.concat().len(), n);
    /// ```
    pub fn step_then<P: Send>(
        &mut self,
        commands: &[Command],
        pieces: &mut [P],
        then: impl Fn(&mut P, usize, &[Observation]) + Sync,
    ) {
        self.advance(commands);
        self.observe(self.keep_observations, pieces, &then);
    }

    /// Applies the commands of the current tick and advances to the next, but for its
    /// observations.
    fn advance(&mut self, commands: &[Command]) {
        intake::accept(
            commands,
            self.tick,
            &self.bodies,
            &self.slot_body,
            &mut self.commands,
            &mut self.rejections,
        );
        self.drive_all();
        self.tick += 1;
        if self.tick.is_multiple_of(self.degrade_every) {
            self.degrade_all();
        }
        let slots = Slots { bodies: &mut self.bodies, slot_body: &mut self.slot_body };
        self.resolver.run(self.tick, &self.commands, &self.arena, slots, &mut self.spawner);
        self.track_stuck();
    }

    /// A report per slot, in slot order.
    pub fn reports(&self) -> Vec<SlotReport> {
        self.slot_body
            .iter()
            .enumerate()
            .map(|(slot, &b)| SlotReport::of(slot as RobotId, &self.bodies[b], self.resources[slot], self.dt))
            .collect()
    }

    fn drive_all(&mut self) {
        let planner = Planner {
            drive: self.drive,
            speed_limits: &self.speed_limits,
            power: self.power,
            dt: self.dt,
            load_from_command: self.load_from_command,
            load_before_limit: self.load_before_limit,
            finite_battery: self.finite_battery,
            bodies: &self.bodies,
            slot_body: &self.slot_body,
            commands: &self.commands,
        };
        let (positions, grid, bodies, arena) =
            (&mut self.positions, &mut self.grid, &self.bodies, &self.arena);
        let cell = 4.0 * self.radius;
        // A move meets the discs within 2 r plus its step: cells of a few robots.
        let mut bin_all = || {
            positions.clear();
            positions.extend(bodies.iter().map(Body::solid_pos));
            bin(grid, arena, cell, positions.iter().copied());
        };
        // The grid is binned while the moves are planned, if the plan is split at all.
        if chunk_len(self.slot_body.len()).is_some() {
            rayon::join(|| planner.plan_all(&mut self.moves), bin_all);
        } else {
            planner.plan_all(&mut self.moves);
            bin_all();
        }
        let discs = collision::Discs { centres: &self.positions, grid: &self.grid, drift: 0.0 };
        let (bodies, slots) = (&self.bodies[..], &self.slot_body[..]);
        free_margins(&self.arena, &discs, (bodies, slots), &self.moves, self.radius, &mut self.margins);
        // How far the bodies moved so far this tick: the grid is that stale.
        let mut drift = 0.0f64;
        for slot in 0..self.slot_body.len() {
            let Some(m) = self.moves[slot] else {
                continue;
            };
            let b = self.slot_body[slot];
            let from = self.bodies[b].pos;
            let to = match self.margins[slot] {
                Some(margin) if drift < margin => m.target,
                _ => collision::resolve_move(
                    &self.arena,
                    &collision::Discs { centres: &self.positions, grid: &self.grid, drift },
                    b,
                    self.radius,
                    (from, m.target),
                    &mut self.near,
                ),
            };
            drift = drift.max((to.x - from.x).abs()).max((to.y - from.y).abs());
            let body = &mut self.bodies[b];
            body.power = m.power;
            body.energy_used = m.energy_used;
            body.battery = m.battery;
            body.pos = to;
            body.heading = m.heading;
            self.positions[b] = to;
            // Odometry as the robot measures it: the motion that actually happened.
            let moved = to - from;
            body.odometry = [(moved.x * m.mid[0] + moved.y * m.mid[1]) / self.dt, m.omega];
            match m.action {
                Action::Collect
                    if !body.carrying
                        && self.arena.nests.iter().any(|n| n.edge_distance(&to) <= self.collect_distance) =>
                {
                    body.carrying = true;
                }
                Action::Deposit if body.carrying && self.arena.in_base(&to) => {
                    body.carrying = false;
                    self.resources[slot] += 1;
                }
                _ => {}
            }
            if self.finite_battery && self.arena.in_base(&to) {
                body.battery = self.p0;
            }
        }
    }

    fn degrade_all(&mut self) {
        for b in 0..self.bodies.len() {
            let body = &mut self.bodies[b];
            if body.slot.is_none() || !body.solid() {
                continue;
            }
            degrade_once(&mut body.coefficients, &body.probabilities, &mut body.rng);
            body.note_failures(self.tick, self.failed_motor_immobilises);
        }
    }

    fn track_stuck(&mut self) {
        for slot in 0..self.slot_body.len() {
            let body = &mut self.bodies[self.slot_body[slot]];
            let waiting = self.commands[slot].is_none_or(|c| {
                c.mode == ControllerMode::Wait as u32 || c.mode == ControllerMode::Stopped as u32
            });
            let battery_empty = self.finite_battery && body.battery <= 0.0;
            let s = &mut body.stuck;
            if waiting
                || body.state != BodyState::Active
                || battery_empty
                || (body.pos - s.anchor).norm() > self.stuck_radius
            {
                s.anchor = body.pos;
                s.since_tick = self.tick;
                continue;
            }
            let in_place = self.tick - s.since_tick;
            s.longest_ticks = s.longest_ticks.max(in_place);
            if in_place > self.stuck_grace_ticks {
                s.stuck_ticks += 1;
            }
        }
    }

    /// Makes the observations of the current tick, handing each run on to `then`; keeps
    /// them if `keep`.
    fn observe<P: Send>(
        &mut self,
        keep: bool,
        pieces: &mut [P],
        then: &(impl Fn(&mut P, usize, &[Observation]) + Sync),
    ) {
        self.seen.clear();
        self.seen.extend(self.bodies.iter().map(|b| Seen { pos: b.solid_pos(), slot: b.slot }));
        // Cells half the longest sensing reach: a query's 5 x 5 cells or fewer hold about
        // two thirds of the candidates of 3 x 3 cells as wide as the reach.
        bin(&mut self.grid, &self.arena, (self.r_max + self.radius) / 2.0, self.seen.iter().map(|s| s.pos));
        // Gathered here, not written into the observations: a swarm's observations are
        // then met once per tick, by the pass that fills them, not by a pass of their own.
        let bodies = &mut self.bodies;
        self.resets.clear();
        self.resets.extend(self.slot_body.iter().map(|&b| std::mem::take(&mut bodies[b].reset)));
        let c = &self.scenario.communication;
        let common = radio::common(c.exchange, self.observations.len());
        if common.is_none() {
            // First, so that each observation is whole when it is handed on.
            let (bodies, slot_body) = (&self.bodies, &self.slot_body);
            let position =
                |slot: usize| Some(bodies[slot_body[slot]].pos).filter(|_| bodies[slot_body[slot]].solid());
            self.radios.resize(self.slot_body.len(), Radio::default());
            radio::mark_heard(c.exchange, c.range_m, position, &mut self.radios, &mut self.medium);
        }
        let scene = Scene {
            arena: &self.arena,
            bodies: &self.bodies,
            slot_body: &self.slot_body,
            seen: &self.seen,
            resets: &self.resets,
            radio: common,
            radios: &self.radios,
            grid: &self.grid,
            tick: self.tick,
            radius: self.radius,
            r_max: self.r_max,
            nest_min_range: self.nest_min_range,
            gps: self.gps,
            finite_battery: self.finite_battery,
        };
        let kept = keep.then_some(&mut self.observations[..]);
        observe::observe_all(&scene, kept, self.noise.as_mut(), &mut self.scratch, pieces, then);
        self.kept = keep;
    }

    /// Number of coefficient levels (`1 / step`).
    pub fn degradation_levels(&self) -> u32 {
        self.levels
    }
}

/// Bins every body's centre into `grid` in cells of at least `cell`, those out of the
/// arena too: they meet each other in the corner cell, as a scan of every body would.
fn bin(grid: &mut Grid, arena: &Arena, cell: f64, centres: impl Iterator<Item = Point2<f64>>) {
    grid.rebuild([0.0, 0.0, arena.width, arena.height], cell, centres.enumerate());
}
