//! Degradation coefficients `d_l`, `d_r`, `d_S` and the process that wears them down.
//!
//! A coefficient is stored as a whole number of levels (`1 / step` of them, 100 for the
//! paper's 0.01), so a coefficient is always exactly `levels_left / levels` and
//! comparisons against thresholds such as `d0 = 0.63` never suffer from drift.

use rand::Rng;

/// Index of the left motor's coefficient `d_l`.
pub const LEFT: usize = 0;
/// Index of the right motor's coefficient `d_r`.
pub const RIGHT: usize = 1;
/// Index of the sensor's coefficient `d_S`.
pub const SENSOR: usize = 2;

/// The three degradation coefficients of one robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Coefficients {
    levels_left: [u32; 3],
    levels: u32,
}

impl Coefficients {
    /// A healthy robot: every coefficient at 1.
    pub fn healthy(levels: u32) -> Self {
        Self { levels_left: [levels; 3], levels }
    }

    /// Coefficient `i` ([`LEFT`], [`RIGHT`], [`SENSOR`]) as a number in [0, 1].
    pub fn get(&self, i: usize) -> f64 {
        self.levels_left[i] as f64 / self.levels as f64
    }

    /// The levels coefficient `i` has left, `d_i` times [`Coefficients::levels`].
    pub fn level(&self, i: usize) -> u32 {
        self.levels_left[i]
    }

    /// The levels of a healthy coefficient (`1 / step`).
    pub fn levels(&self) -> u32 {
        self.levels
    }

    /// `[d_l, d_r, d_S]`.
    pub fn all(&self) -> [f64; 3] {
        [self.get(LEFT), self.get(RIGHT), self.get(SENSOR)]
    }

    /// True once coefficient `i` has reached 0 (the paper's failure).
    pub fn failed(&self, i: usize) -> bool {
        self.levels_left[i] == 0
    }

    /// Drops coefficient `i` by one level (clamped at 0); true if it dropped.
    pub fn drop_one(&mut self, i: usize) -> bool {
        if self.levels_left[i] > 0 {
            self.levels_left[i] -= 1;
            true
        } else {
            false
        }
    }

    /// Sets coefficient `i` to `levels_left / levels` (for tests and scripted scenes).
    pub fn set_levels(&mut self, i: usize, levels_left: u32) {
        self.levels_left[i] = levels_left.min(self.levels);
    }
}

/// One degradation period: each coefficient drops one level with its own probability.
/// Draws exactly three numbers from `rng`, whatever the probabilities, so the stream of
/// one robot never depends on another's state.
pub fn degrade_once<R: Rng>(c: &mut Coefficients, probabilities: &[f64; 3], rng: &mut R) {
    for (i, p) in probabilities.iter().enumerate() {
        let u: f64 = rng.random();
        if u < *p {
            c.drop_one(i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn levels_are_exact_hundredths() {
        let mut c = Coefficients::healthy(100);
        for _ in 0..37 {
            c.drop_one(LEFT);
        }
        assert_eq!(c.get(LEFT), 0.63);
        assert_eq!(c.get(RIGHT), 1.0);
        for _ in 0..200 {
            c.drop_one(SENSOR);
        }
        assert_eq!(c.get(SENSOR), 0.0);
        assert!(c.failed(SENSOR));
    }

    #[test]
    fn drop_rate_follows_the_probability() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut c = Coefficients::healthy(100_000);
        for _ in 0..30_000 {
            degrade_once(&mut c, &[0.33, 0.0, 1.0], &mut rng);
        }
        let dropped = 100_000 - (c.get(LEFT) * 100_000.0).round() as u32;
        assert!((dropped as f64 / 30_000.0 - 0.33).abs() < 0.01, "{dropped}");
        assert_eq!(c.get(RIGHT), 1.0);
        assert!((c.get(SENSOR) - 0.7).abs() < 1e-12);
    }
}
