//! One physical robot (or the hulk of one): its state and the changes of its life.

use nalgebra::Point2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use swarm_protocol::scenario::FaultModel;
use swarm_protocol::{RobotId, Scenario};

use crate::degradation::{Coefficients, LEFT, RIGHT, SENSOR};
use crate::heading::Heading;

/// The physical state of a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyState {
    /// Driven by its agent.
    Active,
    /// A motor has failed: the body cannot move, its agent still runs.
    Immobile,
    /// Shut down and left where it stood: an inanimate obstacle with no agent.
    Hulk,
    /// Shut down inside the base and carried away.
    Removed,
    /// A replacement waiting for room in the base to appear.
    Waiting,
}

/// Where a body that takes up no space is, as far as collisions and sensing go.
pub(crate) const NOWHERE: Point2<f64> = Point2::new(1e12, 1e12);

/// What every fresh or repaired body starts with.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fresh {
    /// The fault model its drop probabilities come from.
    pub(crate) faults: FaultModel,
    /// Coefficient levels of a healthy body.
    pub(crate) levels: u32,
    /// A full battery, `P_0`.
    pub(crate) p0: f64,
}

impl Fresh {
    /// The fresh body of `scenario`.
    pub(crate) fn of(scenario: &Scenario) -> Self {
        Fresh {
            faults: scenario.degradation.faults,
            levels: scenario.degradation_levels(),
            p0: scenario.power.p0,
        }
    }
}

/// Tracks how long a body has stayed in one place.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StuckTracker {
    pub(crate) anchor: Point2<f64>,
    pub(crate) since_tick: u64,
    pub(crate) stuck_ticks: u64,
    pub(crate) longest_ticks: u64,
}

/// One physical robot (or the hulk of one).
#[derive(Clone, Debug)]
pub(crate) struct Body {
    pub(crate) slot: Option<RobotId>,
    pub(crate) state: BodyState,
    pub(crate) pos: Point2<f64>,
    /// `theta`, with its sine and cosine.
    pub(crate) heading: Heading,
    pub(crate) odometry: [f64; 2],
    pub(crate) power: f64,
    pub(crate) coefficients: Coefficients,
    pub(crate) probabilities: [f64; 3],
    pub(crate) afflicted: bool,
    pub(crate) carrying: bool,
    pub(crate) energy_used: f64,
    pub(crate) battery: f64,
    pub(crate) motor_failed_tick: Option<u64>,
    pub(crate) sensor_failed_tick: Option<u64>,
    pub(crate) stuck: StuckTracker,
    pub(crate) rng: ChaCha8Rng,
    /// Detection kinds already recorded for this body (one record per kind per life).
    pub(crate) detected: u32,
    /// Under `T_P`: detected, on its way to the base for repair.
    pub(crate) maintenance: bool,
    /// Under `T_P`: its motors failed before it reached the base.
    pub(crate) stranded: bool,
    /// The next observation tells the agent it drives a fresh robot.
    pub(crate) reset: bool,
}

impl Body {
    /// A fresh, healthy robot of `slot` at `pos`, with its own random stream.
    pub(crate) fn new(
        slot: RobotId,
        pos: Point2<f64>,
        theta: f64,
        afflicted: bool,
        fresh: &Fresh,
        mut rng: ChaCha8Rng,
    ) -> Self {
        let probabilities = probabilities_for(&fresh.faults, afflicted, &mut rng);
        Body {
            slot: Some(slot),
            state: BodyState::Active,
            pos,
            heading: Heading::new(theta),
            odometry: [0.0; 2],
            power: 0.0,
            coefficients: Coefficients::healthy(fresh.levels),
            probabilities,
            afflicted,
            carrying: false,
            energy_used: 0.0,
            battery: fresh.p0,
            motor_failed_tick: None,
            sensor_failed_tick: None,
            stuck: StuckTracker { anchor: pos, since_tick: 0, stuck_ticks: 0, longest_ticks: 0 },
            rng,
            detected: 0,
            maintenance: false,
            stranded: false,
            reset: false,
        }
    }

    /// True if it takes up space: not removed, not a replacement waiting for room.
    pub(crate) fn solid(&self) -> bool {
        !matches!(self.state, BodyState::Removed | BodyState::Waiting)
    }

    /// Where it is for collisions and sensing: [`NOWHERE`] unless it is solid.
    pub(crate) fn solid_pos(&self) -> Point2<f64> {
        if self.solid() {
            self.pos
        } else {
            NOWHERE
        }
    }

    /// Notes at `tick` a coefficient that has reached 0, and stops an active body whose
    /// motor failed if `immobilises`.
    pub(crate) fn note_failures(&mut self, tick: u64, immobilises: bool) {
        let c = self.coefficients;
        if (c.failed(LEFT) || c.failed(RIGHT)) && self.motor_failed_tick.is_none() {
            self.motor_failed_tick = Some(tick);
        }
        if c.failed(SENSOR) && self.sensor_failed_tick.is_none() {
            self.sensor_failed_tick = Some(tick);
        }
        if self.state == BodyState::Active && immobilises && self.motor_failed_tick.is_some() {
            self.state = BodyState::Immobile;
        }
    }

    /// `T_P` in the base: as good as new, with fresh drop probabilities.
    pub(crate) fn repair(&mut self, fresh: &Fresh) {
        self.coefficients = Coefficients::healthy(fresh.levels);
        self.probabilities = probabilities_for(&fresh.faults, self.afflicted, &mut self.rng);
        self.state = BodyState::Active;
        self.detected = 0;
        self.maintenance = false;
        self.stranded = false;
        self.motor_failed_tick = None;
        self.sensor_failed_tick = None;
        self.reset = true;
    }

    /// `T_R`: stops for good, removed if `in_base`, else left as a hulk. Its resource is
    /// lost either way.
    pub(crate) fn shut_down(&mut self, in_base: bool) {
        self.carrying = false;
        self.slot = None;
        self.maintenance = false;
        self.state = if in_base { BodyState::Removed } else { BodyState::Hulk };
    }

    /// Appears at `pos` facing `theta` at `tick`, free to move, as a fresh robot to its agent.
    pub(crate) fn place(&mut self, pos: Point2<f64>, theta: f64, tick: u64) {
        self.pos = pos;
        self.heading = Heading::new(theta);
        self.state = BodyState::Active;
        self.stuck.anchor = pos;
        self.stuck.since_tick = tick;
        self.reset = true;
    }
}

/// The per-period drop probabilities `[p_l, p_r, p_S]` of one robot.
fn probabilities_for(faults: &FaultModel, afflicted: bool, rng: &mut ChaCha8Rng) -> [f64; 3] {
    match (*faults, afflicted) {
        (_, false) | (FaultModel::None, _) => [0.0; 3],
        (FaultModel::Motor { p, .. }, true) => [p, p, 0.0],
        (FaultModel::Sensor { p, .. }, true) => [0.0, 0.0, p],
        (FaultModel::All { p_min, p_max }, true) => {
            [0; 3].map(|_| if p_max > p_min { rng.random_range(p_min..=p_max) } else { p_min })
        }
    }
}
