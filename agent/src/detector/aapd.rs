//! One robot's AAPD detector (the paper's Algorithm 3).
//!
//! Every tick it samples itself; every `signature_every` it captures a signature `p` from
//! its latest samples and offers it to `X_M` and `X_S` (the add rule); one tick before each
//! population update it publishes its window `W_0`; at the update it scores every `p_i` of
//! both repertoires against its own window, the learned faults `Y`, and the windows `W_j`
//! that the other agents published, and reports a fault where some `x_i > 1`.
//!
//! The suppression term uses only the windows that arrived over the bus: a robot that
//! stopped publishing (shut down, crashed) drops out of the sum. How the sum is weighed
//! (the paper's `k1`, or normalised to the swarm's size or to the windows heard) is
//! `detector.suppression`.

use std::sync::Arc;

use swarm_protocol::message::detection;
use swarm_protocol::scenario::{Algorithm, DetectorConfig};
use swarm_protocol::{Beacon, BehaviouralWindow, Observation, RobotId, Scenario};

use super::behaviour::{gamma, motor_sample, SampleRing};
use super::learned::LearnedY;
use super::repertoire::Repertoire;

/// What the detector did this tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AapdOutput {
    /// [`detection`] bits: faults found at this tick's population update.
    pub detection: u32,
    /// The agent must publish [`Aapd::window`] this tick.
    pub publish_window: bool,
}

/// Sizes in ticks and the normalisers of the samples.
#[derive(Clone, Debug)]
struct Timing {
    signature_len: usize,
    signature_every: u64,
    window_len: usize,
    update_every: u64,
    v_max: f64,
    omega_max: f64,
    power_max: f64,
    r_max: f64,
}

/// The detector of one robot.
#[derive(Clone, Debug)]
pub struct Aapd {
    id: RobotId,
    timing: Timing,
    cfg: DetectorConfig,
    learned: Arc<LearnedY>,
    /// `N`, the swarm's slots (for [`Suppression::Swarm`](swarm_protocol::scenario::Suppression)).
    robots: u32,
    motor_samples: SampleRing,
    sensor_samples: SampleRing,
    x_motor: Repertoire,
    x_sensor: Repertoire,
    window: BehaviouralWindow,
    window_matches: u64,
    suppressing_windows: u64,
    updates: u64,
}

impl Aapd {
    /// The detector of robot `id`, with the learned faults `learned`.
    pub fn new(id: RobotId, scenario: &Scenario, learned: Arc<LearnedY>) -> Self {
        let d = &scenario.detector;
        let ticks = |s: f64| scenario.ticks_in(s).max(1);
        let timing = Timing {
            signature_len: d.signature_len,
            signature_every: ticks(d.signature_every_s),
            window_len: d.window_len,
            update_every: ticks(d.update_every_s),
            v_max: scenario.robot.v_max,
            omega_max: scenario.robot.omega_max,
            power_max: scenario.power.p0 / 300.0,
            r_max: scenario.robot.r_max,
        };
        Self {
            id,
            motor_samples: SampleRing::new(3, timing.window_len),
            sensor_samples: SampleRing::new(1, timing.window_len),
            timing,
            cfg: d.clone(),
            learned,
            robots: scenario.trial.robots,
            x_motor: Repertoire::new(3),
            x_sensor: Repertoire::new(1),
            window: BehaviouralWindow::empty(0, id),
            window_matches: 0,
            suppressing_windows: 0,
            updates: 0,
        }
    }

    /// Evaluations of `m(p_i, W)` against windows (its own `W_0` and the others' `W_j`)
    /// in population updates so far: the detector's compute, `|X| (1 + |W_j|)` per
    /// repertoire and update (a reset does not clear it).
    pub fn window_matches(&self) -> u64 {
        self.window_matches
    }

    /// Others' windows `W_j` used in suppression so far, summed over updates.
    pub fn suppressing_windows(&self) -> u64 {
        self.suppressing_windows
    }

    /// Population updates so far (a reset does not clear it).
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Forgets all behavioural data and both repertoires (a repaired or new robot).
    pub fn reset(&mut self) {
        self.motor_samples = SampleRing::new(3, self.timing.window_len);
        self.sensor_samples = SampleRing::new(1, self.timing.window_len);
        self.x_motor.clear();
        self.x_sensor.clear();
        self.window = BehaviouralWindow::empty(0, self.id);
    }

    /// The window last published (`W_0`).
    pub fn window(&self) -> &BehaviouralWindow {
        &self.window
    }

    /// The latest `|p|` motor and sensor samples, as signatures would capture them now
    /// (for learning `Y`); `None` until enough samples were taken.
    pub fn latest_signatures(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.timing.signature_len;
        (self.sensor_samples.len() >= n)
            .then(|| (self.motor_samples.latest(n), self.sensor_samples.latest(n)))
    }

    /// `X_M`.
    pub fn motor_repertoire(&self) -> &Repertoire {
        &self.x_motor
    }

    /// `X_S`.
    pub fn sensor_repertoire(&self) -> &Repertoire {
        &self.x_sensor
    }

    /// One tick. `beacons` and `windows` are what the other agents sent at `t - 1`;
    /// `motor_active` is false while the LPF rule suspends `X_M`.
    pub fn step(
        &mut self,
        obs: &Observation,
        beacons: &[Beacon],
        windows: &[&BehaviouralWindow],
        motor_active: bool,
    ) -> AapdOutput {
        let t = obs.tick;
        let tm = &self.timing;
        self.motor_samples.push(&motor_sample(obs, tm.v_max, tm.omega_max, tm.power_max));
        self.sensor_samples.push(&[gamma(self.id, obs, beacons, tm.r_max) / tm.r_max]);
        let mut out = AapdOutput::default();

        if (t + 1).is_multiple_of(tm.signature_every) && self.sensor_samples.len() >= tm.signature_len {
            let n = tm.signature_len;
            let c = &self.cfg;
            self.x_sensor.offer(
                self.sensor_samples.latest(n),
                c.add_rule,
                c.theta_add,
                &self.learned.sensor,
                c.sensor.learned,
            );
            if motor_active {
                self.x_motor.offer(
                    self.motor_samples.latest(n),
                    c.add_rule,
                    c.theta_add,
                    &self.learned.motor,
                    c.motor.learned,
                );
            }
        }
        if (t + 1).is_multiple_of(tm.update_every) && self.sensor_samples.len() >= tm.window_len {
            let n = tm.window_len;
            self.window.tick = t;
            self.window.len = n as u32;
            self.motor_samples.latest_into(n, &mut self.window.motor[..3 * n]);
            self.sensor_samples.latest_into(n, &mut self.window.sensor[..n]);
            out.publish_window = true;
        }
        if t > 0
            && t.is_multiple_of(tm.update_every)
            && self.window.len as usize == tm.window_len
            && self.window.tick + 1 == t
        {
            let fresh =
                |w: &&BehaviouralWindow| w.robot != self.id && w.tick + 1 == t && w.len == self.window.len;
            let others: Vec<&BehaviouralWindow> = windows.iter().copied().filter(fresh).collect();
            let sensor: Vec<&[f64]> = others.iter().map(|w| w.sensor()).collect();
            let per_member = 1 + others.len() as u64;
            let k1_factor = self.cfg.suppression.k1_factor(self.cfg.reference_n, self.robots, others.len());
            self.updates += 1;
            self.suppressing_windows += others.len() as u64;
            self.window_matches += self.x_sensor.members().len() as u64 * per_member;
            if motor_active {
                self.window_matches += self.x_motor.members().len() as u64 * per_member;
            }
            if self.x_sensor.update(self.window.sensor(), &sensor, &self.cfg.sensor, k1_factor) {
                out.detection |= detection::SENSOR;
            }
            if motor_active {
                let motor: Vec<&[f64]> = others.iter().map(|w| w.motor()).collect();
                if self.x_motor.update(self.window.motor(), &motor, &self.cfg.motor, k1_factor) {
                    out.detection |= detection::MOTOR;
                }
            }
        }
        out
    }
}

/// Whether the LPF rule lets `X_M` operate: under LPF only while this robot and, in all,
/// at least `min_free` robots (from the beacons) are free to move.
pub fn motor_repertoire_active(
    algorithm: Algorithm,
    self_free: bool,
    beacons: &[Beacon],
    me: RobotId,
    min_free: u32,
) -> bool {
    match algorithm {
        Algorithm::Gpf => true,
        Algorithm::Lpf => {
            let others = beacons.iter().filter(|b| b.robot != me && b.free_to_move != 0).count() as u32;
            self_free && 1 + others >= min_free
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lpf_rule_needs_five_free_robots() {
        let free = |id: u32, f: u32| Beacon { free_to_move: f, ..Beacon::empty(0, id) };
        let four_others: Vec<Beacon> = (1..=4).map(|i| free(i, 1)).collect();
        assert!(motor_repertoire_active(Algorithm::Lpf, true, &four_others, 0, 5));
        assert!(!motor_repertoire_active(Algorithm::Lpf, false, &four_others, 0, 5));
        assert!(!motor_repertoire_active(Algorithm::Lpf, true, &four_others[..3], 0, 5));
        let mut with_waiting = four_others.clone();
        with_waiting[0].free_to_move = 0;
        assert!(!motor_repertoire_active(Algorithm::Lpf, true, &with_waiting, 0, 5));
        assert!(motor_repertoire_active(Algorithm::Gpf, false, &[], 0, 5));
    }
}
