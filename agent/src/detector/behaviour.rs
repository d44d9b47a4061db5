//! Behavioural data: the samples a robot takes of itself every tick, its signatures `p`
//! (the last `|p|` = 30 samples) and its window `W` (the last `|W|` = 300).
//!
//! Motor samples are `(v / v_max, (omega / omega_max + 1) / 2, Delta P / Delta P_max)`
//! from the robot's own odometry and power meter; the sensor sample is `gamma / r_max`,
//! where `gamma` is the smallest distance at which a neighbour reports sensing this robot
//! while this robot does not sense it back (`r_max` if there is none), learned from the
//! neighbours' beacons.

use swarm_protocol::{Beacon, Observation, RobotId};

/// The last `capacity` samples of a `dims`-dimensional signal.
#[derive(Clone, Debug)]
pub struct SampleRing {
    dims: usize,
    capacity: usize,
    data: Vec<f64>,
    head: usize,
    len: usize,
}

impl SampleRing {
    /// An empty ring.
    pub fn new(dims: usize, capacity: usize) -> Self {
        Self { dims, capacity, data: vec![0.0; dims * capacity], head: 0, len: 0 }
    }

    /// Samples held (at most the capacity).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if no sample was taken yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends one sample (one value per dimension), dropping the oldest when full.
    pub fn push(&mut self, sample: &[f64]) {
        debug_assert_eq!(sample.len(), self.dims);
        for (d, v) in sample.iter().enumerate() {
            self.data[d * self.capacity + self.head] = *v;
        }
        self.head = (self.head + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Writes the latest `n` samples, oldest first, dimension-major into `out`
    /// (`out.len() == dims * n`, `n <= len`).
    pub fn latest_into(&self, n: usize, out: &mut [f64]) {
        assert!(n <= self.len && out.len() == self.dims * n);
        let start = (self.head + self.capacity - n) % self.capacity;
        for d in 0..self.dims {
            let ring = &self.data[d * self.capacity..(d + 1) * self.capacity];
            let dst = &mut out[d * n..(d + 1) * n];
            let first = (self.capacity - start).min(n);
            dst[..first].copy_from_slice(&ring[start..start + first]);
            dst[first..].copy_from_slice(&ring[..n - first]);
        }
    }

    /// The latest `n` samples as a new dimension-major vector.
    pub fn latest(&self, n: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.dims * n];
        self.latest_into(n, &mut out);
        out
    }
}

/// The motor sample of this tick, each component clamped to [0, 1].
pub fn motor_sample(obs: &Observation, v_max: f64, omega_max: f64, power_max: f64) -> [f64; 3] {
    let [v, omega] = obs.odometry;
    [
        (v / v_max).clamp(0.0, 1.0),
        ((omega / omega_max + 1.0) / 2.0).clamp(0.0, 1.0),
        (obs.power / power_max).clamp(0.0, 1.0),
    ]
}

/// `gamma` of robot `me`: the smallest distance at which a neighbour's beacon says it
/// senses `me` while `me` does not sense that neighbour; `r_max` if there is none.
///
/// ```
/// use swarm_agent::detector::behaviour::gamma;
/// use swarm_protocol::{Beacon, Observation, SensedLink};
/// let mut b = Beacon::empty(0, 1);
/// b.links[0] = SensedLink { id: 0, _pad: 0, distance: 2.5 };
/// b.link_count = 1;
/// // Robot 0 senses nobody, but robot 1 senses it at 2.5 m.
/// assert_eq!(gamma(0, &Observation::empty(1, 0), &[b], 4.0), 2.5);
/// ```
pub fn gamma(me: RobotId, obs: &Observation, beacons: &[Beacon], r_max: f64) -> f64 {
    beacons
        .iter()
        .filter(|b| b.robot != me)
        .filter_map(|b| b.senses(me).map(|d| (b.robot, d)))
        .filter(|(other, _)| !obs.robots().iter().any(|r| r.id == *other))
        .map(|(_, d)| d)
        .fold(r_max, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_keeps_the_latest_samples_in_order() {
        let mut r = SampleRing::new(2, 4);
        for i in 0..6 {
            r.push(&[i as f64, 10.0 + i as f64]);
        }
        assert_eq!(r.len(), 4);
        assert_eq!(r.latest(3), vec![3.0, 4.0, 5.0, 13.0, 14.0, 15.0]);
        assert_eq!(r.latest(4), vec![2.0, 3.0, 4.0, 5.0, 12.0, 13.0, 14.0, 15.0]);
    }
}
