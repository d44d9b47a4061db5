//! Algorithms 1 (GPF) and 2 (LPF): the foraging controller.
//!
//! Priorities, as the paper's pseudocode orders them: avoid an object within the avoid
//! distance; else, carrying, return to the base by the straight line and deposit inside
//! it; else collect at a nest edge within the collect distance; else approach the
//! nearest sensed nest; else explore at random. LPF wraps all of it in "act only when
//! the closest networked node is within the link range, else wait", decided by the
//! caller ([`Forager::decide`]'s `can_act`).
//!
//! Avoidance is not a mode of its own that forgets the goal: it bends the heading the
//! goal asks for around whatever is in the way (see [`crate::navigation`]), so robots
//! keep making progress in crowds and corridors instead of dithering.

use rand::Rng;
use swarm_protocol::message::obs_flags;
use swarm_protocol::scenario::Base;
use swarm_protocol::{Action, ControllerMode, Observation, Scenario};

use crate::navigation::{blocking, choose_side, clearance, skirt, steer, wrap, Cone};

/// The controller's parameters, in ticks and radians where the scenario gives seconds and
/// degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForagingParams {
    /// Cruise speed, m/s.
    pub v_cruise: f64,
    /// Heading gain, 1/s.
    pub turn_gain: f64,
    /// Angular speed limit, rad/s.
    pub omega_max: f64,
    /// Avoid distance, m.
    pub avoid_distance: f64,
    /// The cone ahead in which obstacles count as in the way.
    pub avoid_cone: Cone,
    /// The cone in which clearance is measured.
    pub clearance_cone: Cone,
    /// Collect distance, m.
    pub collect_distance: f64,
    /// Random-walk leg bounds, ticks.
    pub leg_ticks: (u64, u64),
    /// No progress for this long triggers the escape, ticks.
    pub unstick_after: u64,
    /// Radius that counts as no progress, m.
    pub unstick_radius: f64,
    /// Escape length, ticks.
    pub unstick_for: u64,
    /// Keep-right margin, rad.
    pub keep_right_margin: f64,
    /// Random-walk legs that start inside the base head out of it.
    pub leave_base: bool,
    /// The base: where a robot returns to, and which way is out of it.
    pub base: Base,
}

impl ForagingParams {
    /// The parameters of `scenario`.
    pub fn from_scenario(s: &Scenario) -> Self {
        let f = &s.foraging;
        let ticks = |secs: f64| s.ticks_in(secs);
        Self {
            v_cruise: f.cruise_speed * s.robot.v_max,
            turn_gain: f.turn_gain,
            omega_max: s.robot.omega_max,
            avoid_distance: f.avoid_distance,
            avoid_cone: Cone::new(f.avoid_cone_deg.to_radians()),
            clearance_cone: Cone::new(CLEARANCE_HALF_WIDTH),
            collect_distance: f.collect_distance,
            leg_ticks: (ticks(f.leg_min_s).max(1), ticks(f.leg_max_s).max(1)),
            unstick_after: ticks(f.unstick_after_s).max(1),
            unstick_radius: f.unstick_radius,
            unstick_for: ticks(f.unstick_for_s),
            keep_right_margin: f.keep_right_margin_deg.to_radians(),
            leave_base: f.explore_leaves_base,
            base: Base::of(&s.arena),
        }
    }
}

/// What the controller decided this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// Commanded linear velocity, m/s.
    pub v: f64,
    /// Commanded angular velocity, rad/s.
    pub omega: f64,
    /// Resource action.
    pub action: Action,
    /// Controller state.
    pub mode: ControllerMode,
}

impl Decision {
    fn still(mode: ControllerMode) -> Self {
        Self { v: 0.0, omega: 0.0, action: Action::None, mode }
    }
}

/// The foraging controller's memory.
#[derive(Clone, Debug)]
pub struct Forager {
    params: ForagingParams,
    walk_heading: f64,
    leg_end: u64,
    side: f64,
    side_until: u64,
    anchor: [f64; 2],
    anchor_tick: u64,
    escape_heading: f64,
    escape_until: u64,
    turned_until: u64,
}

/// How long a chosen side of an obstacle is kept after it stops blocking, ticks.
const SIDE_MEMORY_TICKS: u64 = 12;
/// How long a walker keeps a heading it turned to, unless it closes in, ticks.
const TURN_COMMIT_TICKS: u64 = 6;
/// Headings compared when escaping from a place the robot could not leave.
const ESCAPE_HEADINGS: usize = 8;
/// Spread of the sideways legs of a walker under a wall block, rad (20 degrees).
const SIDEWAYS_SPREAD: f64 = 0.35;
/// Random headings tried when a random walk turns away from an obstacle.
const EXPLORE_CANDIDATES: usize = 6;
/// Half-width of the cone in which clearance is measured, rad (45 degrees).
const CLEARANCE_HALF_WIDTH: f64 = std::f64::consts::FRAC_PI_4;
/// A side whose clearance is below this share of the avoid distance counts as blocked.
const SIDE_BLOCKED_FRACTION: f64 = 0.5;

impl Forager {
    /// A controller that has not moved yet.
    pub fn new(params: ForagingParams) -> Self {
        Self {
            params,
            walk_heading: 0.0,
            leg_end: 0,
            side: -1.0,
            side_until: 0,
            anchor: [f64::NAN; 2],
            anchor_tick: 0,
            escape_heading: 0.0,
            escape_until: 0,
            turned_until: 0,
        }
    }

    /// One tick of Algorithm 1; `can_act` is Algorithm 2's condition (always true for GPF).
    pub fn decide<R: Rng>(&mut self, obs: &Observation, can_act: bool, rng: &mut R) -> Decision {
        let t = obs.tick;
        if obs.has(obs_flags::IMMOBILE) {
            self.anchor = [f64::NAN; 2];
            return Decision::still(ControllerMode::Stopped);
        }
        if !can_act {
            self.anchor = [f64::NAN; 2];
            return Decision::still(ControllerMode::Wait);
        }
        let heading = obs.pose[2];
        let mut action = Action::None;
        let mut carrying = obs.has(obs_flags::CARRYING);
        if carrying && obs.has(obs_flags::IN_BASE) {
            action = Action::Deposit;
            carrying = false;
            self.new_leg(t, wrap(heading + std::f64::consts::PI), rng);
        }
        // Detected as faulty under predictive resolution: head for the base (the world
        // repairs the robot the moment it is inside).
        let returning = carrying || obs.has(obs_flags::MAINTENANCE);
        self.unstick(obs, rng);
        let (desired, mode) = match self.goal(obs, returning, rng) {
            Ok(goal) => goal,
            Err(collect) => return collect,
        };
        let (desired, mode) = self.avoid(obs, desired, mode, rng);
        let p = self.params;
        let (v, omega) = steer(heading, desired, p.v_cruise, p.turn_gain, p.omega_max);
        Decision { v, omega, action, mode }
    }

    /// No progress for too long while trying to move: drive off somewhere else, toward
    /// the freest of a ring of headings with a random phase. (A NaN anchor, set while
    /// waiting, also counts as "moved".)
    fn unstick<R: Rng>(&mut self, obs: &Observation, rng: &mut R) {
        let (t, p) = (obs.tick, self.params);
        let [x, y, heading] = obs.pose;
        let stayed = (x - self.anchor[0]).hypot(y - self.anchor[1]) <= p.unstick_radius;
        if !stayed {
            self.anchor = [x, y];
            self.anchor_tick = t;
        } else if t - self.anchor_tick > p.unstick_after && t >= self.escape_until {
            let phase = rng.random_range(0.0..std::f64::consts::TAU);
            let ring = (0..ESCAPE_HEADINGS)
                .map(|i| wrap(phase + i as f64 * std::f64::consts::TAU / ESCAPE_HEADINGS as f64));
            self.escape_heading = ring
                .map(|h| (clearance(obs.obstacles(), heading, h, p.clearance_cone), h))
                .fold((f64::NEG_INFINITY, heading), |best, c| if c.0 > best.0 { c } else { best })
                .1;
            self.escape_until = t + p.unstick_for;
            self.anchor_tick = t;
        }
    }

    /// Where to head and why: escaping, back to the base, to the nearest visible nest, or
    /// on the random walk; `Err` is the decision to collect at a nest within reach.
    fn goal<R: Rng>(
        &mut self,
        obs: &Observation,
        returning: bool,
        rng: &mut R,
    ) -> Result<(f64, ControllerMode), Decision> {
        let (t, heading) = (obs.tick, obs.pose[2]);
        if t < self.escape_until {
            return Ok((self.escape_heading, ControllerMode::Avoid));
        }
        if returning {
            let [x, y, _] = obs.pose;
            return Ok((self.params.base.heading_from(x, y), ControllerMode::ReturnToBase));
        }
        let nearest =
            obs.nests.iter().filter(|n| n.visible != 0).min_by(|a, b| a.distance.total_cmp(&b.distance));
        if let Some(nest) = nearest {
            if nest.distance <= self.params.collect_distance {
                return Err(Decision {
                    action: Action::Collect,
                    ..Decision::still(ControllerMode::Approach)
                });
            }
            return Ok((wrap(heading + nest.bearing()), ControllerMode::Approach));
        }
        if t >= self.leg_end {
            let h = self.leg_heading(obs, rng);
            self.new_leg(t, h, rng);
        }
        Ok((self.walk_heading, ControllerMode::Explore))
    }

    /// The heading of a new random-walk leg. The base holds no nests: a walker inside it
    /// draws headings that leave it, and under a wall block, where the way up is shut,
    /// walks along it to find a way out instead of milling about in the crowd beneath.
    fn leg_heading<R: Rng>(&self, obs: &Observation, rng: &mut R) -> f64 {
        let (p, heading) = (self.params, obs.pose[2]);
        if p.leave_base && obs.has(obs_flags::IN_BASE) {
            // The half-plane out of the base: [0, pi) for the paper's strip, exactly.
            use std::f64::consts::{FRAC_PI_2, PI};
            let out = p.base.exit_heading;
            let up = (out - FRAC_PI_2) + rng.random_range(0.0..PI);
            if clearance(obs.obstacles(), heading, up, p.clearance_cone) > p.avoid_distance {
                up
            } else {
                let along = if rng.random_bool(0.5) { out - FRAC_PI_2 } else { out + FRAC_PI_2 };
                along + rng.random_range(-SIDEWAYS_SPREAD..SIDEWAYS_SPREAD)
            }
        } else {
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
        }
    }

    /// Obstacle avoidance over the `desired` heading: a walker turns onto a fresh clear
    /// leg, anything else skirts the obstacle on a remembered side.
    fn avoid<R: Rng>(
        &mut self,
        obs: &Observation,
        desired: f64,
        mode: ControllerMode,
        rng: &mut R,
    ) -> (f64, ControllerMode) {
        let (t, heading, p) = (obs.tick, obs.pose[2], self.params);
        let Some((toward, nearest)) =
            blocking(obs.obstacles(), heading, desired, p.avoid_distance, p.avoid_cone)
        else {
            return (desired, mode);
        };
        let committed = t < self.turned_until
            && clearance(obs.obstacles(), heading, desired, p.clearance_cone)
                >= SIDE_BLOCKED_FRACTION * p.avoid_distance;
        let desired = if mode == ControllerMode::Explore && committed {
            // Keep the heading just chosen for a moment: in a crowd something is always
            // within the avoid distance, and re-choosing every tick dithers.
            desired
        } else if mode == ControllerMode::Explore {
            self.turn_away(obs, toward, rng)
        } else {
            self.skirt_side(obs, toward, nearest, desired)
        };
        (desired, ControllerMode::Avoid)
    }

    /// A random walk just turns away: a fresh leg pointing off the obstacle, the first of
    /// a few random candidates that is clear, else the clearest.
    fn turn_away<R: Rng>(&mut self, obs: &Observation, toward: f64, rng: &mut R) -> f64 {
        let (t, heading, p) = (obs.tick, obs.pose[2], self.params);
        let mut best = (f64::NEG_INFINITY, 0.0);
        for _ in 0..EXPLORE_CANDIDATES {
            let spread = rng.random_range(-std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2);
            let h = wrap(toward + std::f64::consts::PI + spread);
            let free = clearance(obs.obstacles(), heading, h, p.clearance_cone);
            if free > best.0 {
                best = (free, h);
            }
            if free > p.avoid_distance {
                break;
            }
        }
        self.new_leg(t, best.1, rng);
        self.turned_until = t + TURN_COMMIT_TICKS;
        self.walk_heading
    }

    /// Skirt the obstacle: keep the side chosen a moment ago unless it has closed, take
    /// the only open side, else the side the keep-right rule picks.
    fn skirt_side(&mut self, obs: &Observation, toward: f64, nearest: f64, desired: f64) -> f64 {
        let (t, heading, p) = (obs.tick, obs.pose[2], self.params);
        let free = |side: f64| {
            let h = skirt(toward, side, nearest, p.avoid_distance);
            clearance(obs.obstacles(), heading, h, p.clearance_cone)
        };
        let tight = SIDE_BLOCKED_FRACTION * p.avoid_distance;
        if t > self.side_until || free(self.side) < tight {
            let (ccw, cw) = (free(1.0), free(-1.0));
            self.side = if (ccw < tight) != (cw < tight) {
                if ccw >= tight {
                    1.0
                } else {
                    -1.0
                }
            } else {
                choose_side(toward, desired, p.keep_right_margin)
            };
        }
        self.side_until = t + SIDE_MEMORY_TICKS;
        skirt(toward, self.side, nearest, p.avoid_distance)
    }

    fn new_leg<R: Rng>(&mut self, t: u64, heading: f64, rng: &mut R) {
        let (lo, hi) = self.params.leg_ticks;
        self.walk_heading = heading;
        self.leg_end = t + rng.random_range(lo..=hi.max(lo));
    }
}
