//! Fault detection as the world sees it, and what happens to a detected robot.
//!
//! The world records every detection with the ground truth the agent cannot see (the
//! coefficients, and so `delta`), runs the ideal detector (a fault the tick any
//! coefficient drops below `d0`), and carries out the scenario's resolution:
//! - none: recorded only (the paper's unchecked baseline);
//! - `T_P` (predictive): the robot is told to return to the base; inside it is repaired
//!   at once (coefficients back to 1, fresh drop probabilities, detector reset) and
//!   forages again; if its motors fail on the way it is stranded, with no replacement;
//! - `T_R` (reactive): shut down at once; outside the base it stays as an inanimate
//!   obstacle and its resource is lost, inside it is removed; either way a replacement
//!   spawns in the base as soon as there is room.
//!
//! A body records each kind of fault once per life (until it is repaired or replaced).

use swarm_protocol::message::detection;
use swarm_protocol::scenario::{DetectorKind, ResolutionPolicy};
use swarm_protocol::{Command, RobotId, Scenario};

use crate::arena::Arena;
use crate::body::{Body, BodyState, Fresh};
use crate::degradation::{Coefficients, LEFT, RIGHT, SENSOR};
use crate::spawn::Spawner;

/// Which part a detection blames (`motor` or `sensor` in the results).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultKind {
    /// The motors (`X_M`, or `d_l`/`d_r` below `d0`).
    Motor,
    /// The sensor (`X_S`, or `d_S` below `d0`).
    Sensor,
}

/// One detection, with the ground truth at that moment.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectionRecord {
    /// When.
    pub tick: u64,
    /// Which slot.
    pub robot: RobotId,
    /// Which body (its [`crate::BodyView::id`]): under `T_R` the slot moves on to a
    /// replacement the same tick, the body stays where it was detected.
    pub body: u32,
    /// What it blamed.
    pub kind: FaultKind,
    /// The paper's `delta`: `min(d_l, d_r)` for a motor fault, `d_S` for a sensor fault.
    pub delta: f64,
    /// `[d_l, d_r, d_S]`.
    pub coefficients: [f64; 3],
    /// `delta` was still at or above `detector.false_detection_above`.
    pub false_detection: bool,
    /// The robot was inside the base.
    pub in_base: bool,
}

/// Everything detection and resolution did in a trial.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Resolution {
    /// Every detection, in order.
    pub detections: Vec<DetectionRecord>,
    /// `T_P`: robots repaired in the base.
    pub repairs: u64,
    /// `T_P`: robots whose motors failed before they reached the base.
    pub strandings: u64,
    /// `T_R`: robots shut down outside the base (left as obstacles).
    pub shutdowns: u64,
    /// `T_R`: robots shut down inside the base (removed).
    pub removals: u64,
    /// `T_R`: replacements spawned.
    pub replacements: u64,
    /// Detections while the blamed coefficient was still at or above the threshold.
    pub false_detections: u64,
}

/// The bodies of a trial and which one each slot drives.
pub(crate) struct Slots<'a> {
    /// Every body ever made, hulks and removed ones included.
    pub(crate) bodies: &'a mut Vec<Body>,
    /// The body of each slot.
    pub(crate) slot_body: &'a mut [usize],
}

/// The scenario's detector and resolution policy, and what they did so far.
#[derive(Clone, Debug)]
pub(crate) struct Resolver {
    kind: DetectorKind,
    policy: ResolutionPolicy,
    d0: f64,
    false_detection_above: f64,
    fresh: Fresh,
    done: Resolution,
}

impl Resolver {
    /// The detector and policy of `scenario`, with nothing done yet.
    pub(crate) fn new(scenario: &Scenario) -> Self {
        Resolver {
            kind: scenario.detector.kind,
            policy: scenario.resolution.policy,
            d0: scenario.detector.d0,
            false_detection_above: scenario.detector.false_detection_above,
            fresh: Fresh::of(scenario),
            done: Resolution::default(),
        }
    }

    /// What detection and resolution did so far.
    pub(crate) fn done(&self) -> &Resolution {
        &self.done
    }

    /// Detects and resolves at `tick`, after degradation; `commands` are the ones the
    /// world accepted, one per slot.
    pub(crate) fn run(
        &mut self,
        tick: u64,
        commands: &[Option<Command>],
        arena: &Arena,
        mut slots: Slots<'_>,
        spawner: &mut Spawner,
    ) {
        for (slot, &command) in commands.iter().enumerate() {
            let b = slots.slot_body[slot];
            if slots.bodies[b].state == BodyState::Waiting {
                spawner.place_waiting(arena, slots.bodies, b, tick);
                continue;
            }
            let body = &slots.bodies[b];
            let found = self.detect(body.coefficients, command);
            let new = if body.maintenance { 0 } else { found & !body.detected };
            if new != 0 {
                self.record(tick, slot as RobotId, b as u32, &mut slots.bodies[b], arena, new);
                match self.policy {
                    ResolutionPolicy::None => {}
                    ResolutionPolicy::Predictive => slots.bodies[b].maintenance = true,
                    ResolutionPolicy::Reactive => {
                        self.shut_down_and_replace(tick, slot, arena, &mut slots, spawner);
                        continue;
                    }
                }
            }
            let body = &mut slots.bodies[b];
            if body.maintenance {
                if arena.in_base(&body.pos) {
                    body.repair(&self.fresh);
                    self.done.repairs += 1;
                } else if body.state == BodyState::Immobile && !body.stranded {
                    body.stranded = true;
                    self.done.strandings += 1;
                }
            }
        }
    }

    /// `T_R`: slot `slot`'s body stops for good; a new one for the slot waits for room.
    fn shut_down_and_replace(
        &mut self,
        tick: u64,
        slot: usize,
        arena: &Arena,
        slots: &mut Slots<'_>,
        spawner: &mut Spawner,
    ) {
        let body = &mut slots.bodies[slots.slot_body[slot]];
        let in_base = arena.in_base(&body.pos);
        body.shut_down(in_base);
        if in_base {
            self.done.removals += 1;
        } else {
            self.done.shutdowns += 1;
        }
        let afflicted = body.afflicted;
        slots.slot_body[slot] = spawner.replacement(arena, slots.bodies, slot as RobotId, afflicted, tick);
        self.done.replacements += 1;
    }

    /// The [`detection`] bits the scenario's detector raises for a body with
    /// coefficients `c` whose agent sent `command`.
    fn detect(&self, c: Coefficients, command: Option<Command>) -> u32 {
        match self.kind {
            DetectorKind::None => 0,
            DetectorKind::Aapd => {
                command.map_or(0, |cmd| cmd.detection) & (detection::MOTOR | detection::SENSOR)
            }
            DetectorKind::Ideal => {
                let mut bits = 0;
                if c.get(LEFT).min(c.get(RIGHT)) < self.d0 {
                    bits |= detection::MOTOR;
                }
                if c.get(SENSOR) < self.d0 {
                    bits |= detection::SENSOR;
                }
                bits
            }
        }
    }

    /// Records the detections `bits` of body `id`, `body` (slot `robot`), with their `delta`.
    fn record(&mut self, tick: u64, robot: RobotId, id: u32, body: &mut Body, arena: &Arena, bits: u32) {
        body.detected |= bits;
        let c = body.coefficients.all();
        let in_base = arena.in_base(&body.pos);
        for (bit, kind, delta) in [
            (detection::MOTOR, FaultKind::Motor, c[LEFT].min(c[RIGHT])),
            (detection::SENSOR, FaultKind::Sensor, c[SENSOR]),
        ] {
            if bits & bit != 0 {
                let false_detection = delta >= self.false_detection_above;
                self.done.false_detections += false_detection as u64;
                self.done.detections.push(DetectionRecord {
                    tick,
                    robot,
                    body: id,
                    kind,
                    delta,
                    coefficients: c,
                    false_detection,
                    in_base,
                });
            }
        }
    }
}
