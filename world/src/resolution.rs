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

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarm_protocol::message::detection;
use swarm_protocol::scenario::{DetectorKind, ResolutionPolicy};
use swarm_protocol::seed::stream_seed;
use swarm_protocol::RobotId;

use crate::collision;
use crate::degradation::{Coefficients, LEFT, RIGHT, SENSOR};
use crate::world::{probabilities_for, Body, BodyState, World, NOWHERE};

/// Which part a detection blames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// Room left around a spawned replacement, m.
const SPAWN_MARGIN: f64 = 0.02;

impl World {
    /// What detection and resolution did so far.
    pub fn resolution(&self) -> &Resolution {
        &self.resolution
    }

    /// Runs after degradation, once per tick.
    pub(crate) fn detect_and_resolve(&mut self) {
        let kind = self.scenario.detector.kind;
        let policy = self.scenario.resolution.policy;
        let d0 = self.scenario.detector.d0;
        for slot in 0..self.slot_body.len() {
            let b = self.slot_body[slot];
            if self.bodies[b].state == BodyState::Waiting {
                self.try_place(b);
                continue;
            }
            let body = &self.bodies[b];
            let c = body.coefficients;
            let found = match kind {
                DetectorKind::None => 0,
                DetectorKind::Aapd => {
                    self.commands[slot].map_or(0, |cmd| cmd.detection)
                        & (detection::MOTOR | detection::SENSOR)
                }
                DetectorKind::Ideal => {
                    let mut bits = 0;
                    if c.get(LEFT).min(c.get(RIGHT)) < d0 {
                        bits |= detection::MOTOR;
                    }
                    if c.get(SENSOR) < d0 {
                        bits |= detection::SENSOR;
                    }
                    bits
                }
            };
            let new = if body.maintenance { 0 } else { found & !body.detected };
            if new != 0 {
                self.record(slot, b, new);
                match policy {
                    ResolutionPolicy::None => {}
                    ResolutionPolicy::Predictive => self.bodies[b].maintenance = true,
                    ResolutionPolicy::Reactive => {
                        self.shut_down_and_replace(slot, b);
                        continue;
                    }
                }
            }
            let body = &mut self.bodies[b];
            if body.maintenance {
                if self.arena.in_base(&body.pos) {
                    self.repair(b);
                } else if body.state == BodyState::Immobile && !body.stranded {
                    body.stranded = true;
                    self.resolution.strandings += 1;
                }
            }
        }
    }

    fn record(&mut self, slot: usize, b: usize, bits: u32) {
        let body = &mut self.bodies[b];
        body.detected |= bits;
        let c = body.coefficients.all();
        let in_base = self.arena.in_base(&body.pos);
        let above = self.scenario.detector.false_detection_above;
        for (bit, kind, delta) in [
            (detection::MOTOR, FaultKind::Motor, c[LEFT].min(c[RIGHT])),
            (detection::SENSOR, FaultKind::Sensor, c[SENSOR]),
        ] {
            if bits & bit != 0 {
                let false_detection = delta >= above;
                self.resolution.false_detections += false_detection as u64;
                self.resolution.detections.push(DetectionRecord {
                    tick: self.tick,
                    robot: slot as RobotId,
                    kind,
                    delta,
                    coefficients: c,
                    false_detection,
                    in_base,
                });
            }
        }
    }

    /// `T_P` in the base: as good as new, with fresh drop probabilities.
    fn repair(&mut self, b: usize) {
        let faults = self.scenario.degradation.faults;
        let body = &mut self.bodies[b];
        body.coefficients = Coefficients::healthy(self.levels);
        body.probabilities = probabilities_for(&faults, body.afflicted, &mut body.rng);
        body.state = BodyState::Active;
        body.detected = 0;
        body.maintenance = false;
        body.stranded = false;
        body.motor_failed_tick = None;
        body.sensor_failed_tick = None;
        body.reset = true;
        self.resolution.repairs += 1;
    }

    /// `T_R`: the body stops for good; a new one for the same slot waits for room.
    fn shut_down_and_replace(&mut self, slot: usize, b: usize) {
        let body = &mut self.bodies[b];
        body.carrying = false; // its resource is lost either way
        body.slot = None;
        body.maintenance = false;
        if self.arena.in_base(&body.pos) {
            body.state = BodyState::Removed;
            self.resolution.removals += 1;
        } else {
            body.state = BodyState::Hulk;
            self.resolution.shutdowns += 1;
        }
        let index = self.bodies.len();
        let rng = ChaCha8Rng::seed_from_u64(stream_seed(self.seed, "world.degradation", index as u64));
        let afflicted = self.bodies[b].afflicted;
        let mut fresh = Body::new(slot as RobotId, NOWHERE, 0.0, afflicted, &self.scenario, rng);
        fresh.state = BodyState::Waiting;
        self.bodies.push(fresh);
        self.slot_body[slot] = index;
        self.resolution.replacements += 1;
        self.try_place(index);
    }

    /// Puts a waiting replacement on a free spot of the base, if there is one: the
    /// first clear point of a grid over the base, starting at a random one.
    fn try_place(&mut self, b: usize) {
        let r = self.radius;
        let cell = 2.0 * r + 2.0 * SPAWN_MARGIN;
        let cols = ((self.arena.width - 2.0 * r) / cell).floor().max(1.0) as usize;
        let rows = ((self.arena.base_height - 2.0 * r) / cell).floor().max(1.0) as usize;
        let solid: Vec<Point2<f64>> =
            self.bodies.iter().map(|o| if o.solid() { o.pos } else { NOWHERE }).collect();
        let start = self.spawn_rng.random_range(0..cols * rows);
        let spot = (0..cols * rows).map(|i| (start + i) % (cols * rows)).find_map(|i| {
            let p = Point2::new(r + cell * ((i % cols) as f64 + 0.5), r + cell * ((i / cols) as f64 + 0.5));
            collision::is_clear(&self.arena, &solid, b, r + SPAWN_MARGIN, &p).then_some(p)
        });
        if let Some(p) = spot {
            let theta = self.spawn_rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let body = &mut self.bodies[b];
            body.pos = p;
            body.theta = theta;
            body.state = BodyState::Active;
            body.stuck.anchor = p;
            body.stuck.since_tick = self.tick;
            body.reset = true;
        }
    }
}
