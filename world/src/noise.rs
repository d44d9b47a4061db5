//! Sensing and odometry noise (`[noise]`): zero-mean Gaussian errors on the readings an
//! agent sees, drawn from one seeded stream per robot slot.
//!
//! The world applies it to each observation after sensing, so the ipc and inproc
//! transports carry the same noisy bytes. Per slot and tick the draws come in a fixed
//! order: `v`, `omega`, power, every obstacle distance (nearest first), every robot
//! distance (nearest first), each a [`standard_normal`] deviate; a component whose sigma is 0 draws nothing, so with every
//! sigma 0 no stream is even created and a trial is exactly the noiseless one.
//!
//! ```
//! use swarm_protocol::scenario::NoiseConfig;
//! use swarm_protocol::Observation;
//! use swarm_world::noise::SensorNoise;
//! assert!(SensorNoise::new(NoiseConfig::NONE, 7, 3).is_none());
//! let mut noise = SensorNoise::new(NoiseConfig::TURTLEBOT3, 7, 3).unwrap();
//! let mut obs = Observation::empty(0, 1);
//! obs.odometry = [0.2, 0.0];
//! noise.apply(1, &mut obs);
//! assert_ne!(obs.odometry[0], 0.2);
//! ```

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarm_protocol::scenario::NoiseConfig;
use swarm_protocol::seed::{stream_seed, NOISE};
use swarm_protocol::Observation;

/// A standard normal deviate by Marsaglia's polar method (Box-Muller without the
/// cosine): a point `(u, v)` uniform in the unit disc gives `u sqrt(-2 ln s / s)`,
/// `s = u^2 + v^2`.
///
/// Only IEEE-754 basic operations, `sqrt` and our own [`ln`] enter it, so no platform
/// libm decides a noisy trajectory. Each attempt takes two `u64`s; a point outside the
/// disc (a share of `1 - pi/4`) is drawn again.
pub fn standard_normal(rng: &mut impl RngCore) -> f64 {
    const UNIT: f64 = 1.0 / (1u64 << 53) as f64;
    loop {
        let u = 2.0 * ((rng.next_u64() >> 11) as f64 * UNIT) - 1.0;
        let v = 2.0 * ((rng.next_u64() >> 11) as f64 * UNIT) - 1.0;
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            return u * (-2.0 * ln(s) / s).sqrt();
        }
    }
}

/// The natural logarithm of a positive, finite, normal `x`, in IEEE-754 basic
/// operations only: `x = m 2^e` with `m` in `[sqrt(1/2), sqrt(2)]`, then
/// `ln m = 2 atanh(t)`, `t = (m - 1) / (m + 1)`, by its odd series to `t^23`
/// (`|t| < 0.172`: the first term left out is below `1e-19`).
///
/// ```
/// use swarm_world::noise::ln;
/// assert_eq!(ln(1.0), 0.0);
/// assert!((ln(0.5) + std::f64::consts::LN_2).abs() < 1e-16);
/// ```
pub fn ln(x: f64) -> f64 {
    debug_assert!(x.is_normal() && x > 0.0, "ln of {x}");
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let mut p = 1.0 / 23.0;
    for d in [21.0, 19.0, 17.0, 15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0] {
        p = p * t2 + 1.0 / d;
    }
    e as f64 * std::f64::consts::LN_2 + 2.0 * t * p
}

/// The noise of one trial: its sigmas and one random stream per robot slot.
#[derive(Clone, Debug)]
pub struct SensorNoise {
    config: NoiseConfig,
    streams: Vec<ChaCha8Rng>,
}

impl SensorNoise {
    /// The noise of `robots` slots in the run seeded `seed`, or `None` if every sigma
    /// is 0.
    pub fn new(config: NoiseConfig, seed: u64, robots: u32) -> Option<Self> {
        if config.is_off() {
            return None;
        }
        let streams =
            (0..robots).map(|i| ChaCha8Rng::seed_from_u64(stream_seed(seed, NOISE, i as u64))).collect();
        Some(SensorNoise { config, streams })
    }

    /// Makes the readings of `obs`, the observation of `slot`, noisy.
    pub fn apply(&mut self, slot: usize, obs: &mut Observation) {
        apply(self.config, &mut self.streams[slot], obs);
    }

    /// The sigmas and every slot's stream, in slot order: to split over threads.
    pub(crate) fn streams_mut(&mut self) -> (NoiseConfig, &mut [ChaCha8Rng]) {
        (self.config, &mut self.streams)
    }
}

/// Makes the readings of `obs` noisy with `c`'s sigmas, drawing from its slot's `rng`.
pub(crate) fn apply(c: NoiseConfig, rng: &mut ChaCha8Rng, obs: &mut Observation) {
    if c.odometry_v > 0.0 {
        obs.odometry[0] += c.odometry_v * standard_normal(rng);
    }
    if c.odometry_omega > 0.0 {
        obs.odometry[1] += c.odometry_omega * standard_normal(rng);
    }
    if c.power > 0.0 {
        obs.power = (obs.power * (1.0 + c.power * standard_normal(rng))).max(0.0);
    }
    if c.range > 0.0 {
        let obstacles = &mut obs.obstacles[..obs.obstacle_count as usize];
        for o in obstacles.iter_mut() {
            o.distance = (o.distance + c.range * standard_normal(rng)).max(0.0);
        }
        sort_by_distance(obstacles, |o| o.distance);
        let robots = &mut obs.robots[..obs.robot_count as usize];
        for r in robots.iter_mut() {
            r.distance = (r.distance + c.range * standard_normal(rng)).max(0.0);
        }
        sort_by_distance(robots, |r| r.distance);
    }
}

/// Restores "nearest first" after noise (a stable insertion sort: the lists are short
/// and nearly sorted).
fn sort_by_distance<T: Copy>(items: &mut [T], key: impl Fn(&T) -> f64) {
    for i in 1..items.len() {
        let item = items[i];
        let mut j = i;
        while j > 0 && key(&items[j - 1]) > key(&item) {
            items[j] = items[j - 1];
            j -= 1;
        }
        items[j] = item;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::message::{ObstacleReading, RobotReading};

    fn moments(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    }

    #[test]
    fn ln_agrees_with_the_platforms() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for i in 0..100_000 {
            let x = if i < 50_000 {
                (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 + 1e-300
            } else {
                f64::from_bits(rng.next_u64() >> 2 | 0x0010_0000_0000_0000)
            };
            let (ours, std) = (ln(x), x.ln());
            assert!(
                (ours - std).abs() <= 4.0 * f64::EPSILON * std.abs().max(1.0),
                "ln({x}): {ours} against {std}"
            );
        }
    }

    #[test]
    fn standard_normal_has_mean_0_and_std_1() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let xs: Vec<f64> = (0..200_000).map(|_| standard_normal(&mut rng)).collect();
        let (mean, std) = moments(&xs);
        // Standard errors: 1/sqrt(n) = 0.0022 for the mean, about 0.0016 for the std.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((std - 1.0).abs() < 0.01, "std {std}");
        // Tails of a Gaussian: about 4.55 % beyond 2 sigma.
        let beyond = xs.iter().filter(|x| x.abs() > 2.0).count() as f64 / xs.len() as f64;
        assert!((beyond - 0.0455).abs() < 0.003, "{beyond}");
    }

    #[test]
    fn each_reading_gets_noise_of_its_sigma() {
        let config = NoiseConfig { odometry_v: 0.01, odometry_omega: 0.05, power: 0.02, range: 0.03 };
        let mut noise = SensorNoise::new(config, 9, 2).unwrap();
        let (mut v, mut omega, mut power, mut range) = (vec![], vec![], vec![], vec![]);
        for _ in 0..50_000 {
            let mut obs = Observation::empty(0, 1);
            obs.odometry = [0.1, -0.5];
            obs.power = 0.004;
            obs.obstacle_count = 1;
            obs.obstacles[0] = ObstacleReading { distance: 1.0, direction: [1.0, 0.0] };
            noise.apply(1, &mut obs);
            v.push(obs.odometry[0] - 0.1);
            omega.push(obs.odometry[1] + 0.5);
            power.push(obs.power / 0.004 - 1.0);
            range.push(obs.obstacles[0].distance - 1.0);
        }
        for (name, xs, sigma) in
            [("v", &v, 0.01), ("omega", &omega, 0.05), ("power", &power, 0.02), ("range", &range, 0.03)]
        {
            let (mean, std) = moments(xs);
            assert!(mean.abs() < 0.02 * sigma, "{name}: mean {mean}");
            assert!((std / sigma - 1.0).abs() < 0.02, "{name}: std {std} against {sigma}");
        }
    }

    #[test]
    fn ranges_stay_non_negative_and_nearest_first() {
        let config = NoiseConfig { range: 0.5, ..NoiseConfig::NONE };
        let mut noise = SensorNoise::new(config, 3, 1).unwrap();
        for _ in 0..1000 {
            let mut obs = Observation::empty(0, 0);
            obs.obstacle_count = 3;
            obs.robot_count = 2;
            for (i, d) in [0.0, 0.1, 0.2].into_iter().enumerate() {
                obs.obstacles[i] = ObstacleReading { distance: d, direction: [1.0, 0.0] };
            }
            for (i, d) in [0.3, 0.4].into_iter().enumerate() {
                obs.robots[i] =
                    RobotReading { id: i as u32 + 1, _pad: 0, distance: d, direction: [0.0, 1.0] };
            }
            noise.apply(0, &mut obs);
            let o: Vec<f64> = obs.obstacles().iter().map(|o| o.distance).collect();
            assert!(o.iter().all(|d| *d >= 0.0) && o.windows(2).all(|w| w[0] <= w[1]), "{o:?}");
            let r: Vec<f64> = obs.robots().iter().map(|r| r.distance).collect();
            assert!(r.iter().all(|d| *d >= 0.0) && r.windows(2).all(|w| w[0] <= w[1]), "{r:?}");
        }
    }

    #[test]
    fn slots_have_their_own_streams_and_a_seed_fixes_them() {
        let config = NoiseConfig { odometry_v: 0.01, ..NoiseConfig::NONE };
        let draw = |seed: u64, slot: usize| {
            let mut noise = SensorNoise::new(config, seed, 2).unwrap();
            let mut obs = Observation::empty(0, slot as u32);
            noise.apply(slot, &mut obs);
            obs.odometry[0]
        };
        assert_eq!(draw(5, 0), draw(5, 0));
        assert_ne!(draw(5, 0), draw(5, 1));
        assert_ne!(draw(5, 0), draw(6, 0));
    }
}
