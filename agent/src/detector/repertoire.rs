//! A repertoire `X` of behavioural signatures `p_i` with population scores `x_i`
//! (equation `ok` of the paper).

use swarm_protocol::scenario::{MatchConfig, PopulationConfig};

use super::matching::phased::PhasedWindow;
use super::matching::{matching_specificity, MatchParams, Sequence};

/// Converts the scenario's `(s, g, k)` into the kernel's parameters.
pub fn params(m: MatchConfig) -> MatchParams {
    MatchParams { s: m.s, g: m.g, k: m.k }
}

/// One signature and its population score.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// The signature `p_i`, dimension-major.
    pub signature: Vec<f64>,
    /// Its population score `x_i` (new signatures start at 0).
    pub x: f64,
    /// `max_y m(p_i, y)` over the learned repertoire `Y`, computed once (both are fixed).
    pub learned_match: f64,
}

/// A repertoire (`X_M` or `X_S`).
#[derive(Clone, Debug)]
pub struct Repertoire {
    dims: usize,
    members: Vec<Member>,
    /// Kept between updates, so that an update allocates nothing: the rows of the window
    /// being scored, and each member's suppression sum so far.
    scratch: Vec<f64>,
    suppression: Vec<f64>,
}

impl Repertoire {
    /// An empty repertoire of `dims`-dimensional signatures.
    pub fn new(dims: usize) -> Self {
        Self { dims, members: Vec::new(), scratch: Vec::new(), suppression: Vec::new() }
    }

    /// The members.
    pub fn members(&self) -> &[Member] {
        &self.members
    }

    /// Forgets everything (a repaired or replaced robot starts afresh).
    pub fn clear(&mut self) {
        self.members.clear();
    }

    /// The add rule: `p` joins unless some `p_j` already matches it with
    /// `m(p, p_j) >= theta_add`. Returns whether it joined.
    pub fn offer(
        &mut self,
        p: Vec<f64>,
        add_rule: MatchConfig,
        theta_add: f64,
        learned: &[Vec<f64>],
        learned_cfg: MatchConfig,
    ) -> bool {
        let seq = Sequence::new(&p, self.dims);
        let similar = self.members.iter().any(|m| {
            matching_specificity(seq, Sequence::new(&m.signature, self.dims), params(add_rule)) >= theta_add
        });
        if similar {
            return false;
        }
        let learned_match = learned
            .iter()
            .map(|y| matching_specificity(seq, Sequence::new(y, self.dims), params(learned_cfg)))
            .fold(0.0, f64::max);
        self.members.push(Member { signature: p, x: 0.0, learned_match });
        true
    }

    /// One population update,
    /// `dx_i = m(p_i, W_0) (1 + k3 max_y m(p_i, y)) - c k1 sum_j m(p_i, W_j) - k2`,
    /// where `c` is `k1_factor` (1 for the paper's sum, see
    /// [`Suppression::k1_factor`](swarm_protocol::scenario::Suppression::k1_factor));
    /// members with `x_i < 0` are removed. Returns true if some `x_i > 1` (a fault).
    pub fn update(&mut self, own: &[f64], others: &[&[f64]], cfg: &PopulationConfig, k1_factor: f64) -> bool {
        let w = params(cfg.window);
        let k1 = cfg.k1 * k1_factor;
        let dims = self.dims;
        if self.members.is_empty() {
            return false;
        }
        // Window by window, each split once for every member (`PhasedWindow`); each
        // member's sum still adds the windows in their order.
        self.suppression.clear();
        self.suppression.resize(self.members.len(), 0.0);
        for wj in others {
            let wj = PhasedWindow::split(Sequence::new(wj, dims), w.g, &mut self.scratch);
            for (m, sum) in self.members.iter().zip(&mut self.suppression) {
                *sum += wj.specificity(Sequence::new(&m.signature, dims), w);
            }
        }
        let own = PhasedWindow::split(Sequence::new(own, dims), w.g, &mut self.scratch);
        for (m, suppression) in self.members.iter_mut().zip(&self.suppression) {
            let p = Sequence::new(&m.signature, dims);
            let stimulation = own.specificity(p, w) * (1.0 + cfg.k3 * m.learned_match);
            m.x += stimulation - k1 * suppression - cfg.k2;
        }
        self.members.retain(|m| m.x >= 0.0);
        self.members.iter().any(|m| m.x > 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> PopulationConfig {
        PopulationConfig {
            window: MatchConfig { s: 4.0, g: 5, k: 0 },
            learned: MatchConfig { s: 1.5, g: 1, k: 10 },
            k1: 0.24,
            k2: 0.3,
            k3: 1.2,
        }
    }

    const ADD: MatchConfig = MatchConfig { s: 1.5, g: 1, k: 10 };

    fn constant(v: f64, len: usize) -> Vec<f64> {
        vec![v; 3 * len]
    }

    #[test]
    fn the_add_rule_refuses_a_near_copy() {
        let mut x = Repertoire::new(3);
        assert!(x.offer(constant(0.5, 30), ADD, 1.2, &[], cfg().learned));
        assert!(!x.offer(constant(0.5001, 30), ADD, 1.2, &[], cfg().learned));
        assert!(x.offer(constant(0.9, 30), ADD, 1.2, &[], cfg().learned));
        assert_eq!(x.members().len(), 2);
    }

    #[test]
    fn behaviour_no_other_robot_shares_is_detected() {
        let mut x = Repertoire::new(3);
        x.offer(constant(0.3, 30), ADD, 1.2, &[], cfg().learned);
        let own = constant(0.3, 300);
        let others: Vec<Vec<f64>> = (0..9).map(|_| constant(0.9, 300)).collect();
        let others: Vec<&[f64]> = others.iter().map(Vec::as_slice).collect();
        // dx = 4 * 1 - 0 - 0.3 = 3.7 > 1 at the first update.
        assert!(x.update(&own, &others, &cfg(), 1.0));
        assert!((x.members()[0].x - 3.7).abs() < 1e-12);
    }

    #[test]
    fn behaviour_the_whole_swarm_shows_is_suppressed() {
        let mut x = Repertoire::new(3);
        x.offer(constant(0.3, 30), ADD, 1.2, &[], cfg().learned);
        let own = constant(0.3, 300);
        let others: Vec<Vec<f64>> = (0..9).map(|_| constant(0.3, 300)).collect();
        let others: Vec<&[f64]> = others.iter().map(Vec::as_slice).collect();
        // dx = 4 - 0.24 * 9 * 4 - 0.3 < 0: removed, never detected.
        assert!(!x.update(&own, &others, &cfg(), 1.0));
        assert!(x.members().is_empty());
    }

    #[test]
    fn a_learned_fault_stimulates() {
        let faulty = constant(0.3, 30);
        let mut x = Repertoire::new(3);
        x.offer(constant(0.3, 30), ADD, 1.2, std::slice::from_ref(&faulty), cfg().learned);
        assert_eq!(x.members()[0].learned_match, 1.5);
        let own = constant(0.3, 300);
        let others: Vec<Vec<f64>> = (0..3).map(|_| constant(0.3, 300)).collect();
        let others: Vec<&[f64]> = others.iter().map(Vec::as_slice).collect();
        // dx = 4 * (1 + 1.2 * 1.5) - 0.24 * 3 * 4 - 0.3 = 11.2 - 2.88 - 0.3 = 8.02
        assert!(x.update(&own, &others, &cfg(), 1.0));
        assert!((x.members()[0].x - 8.02).abs() < 1e-9);
    }

    /// The paper's sensor dynamics at N = 5: a healthy robot whose `gamma` is `r_max`
    /// throughout, as are its 4 neighbours', matches all five windows with `m = s = 5`.
    #[test]
    fn the_papers_sum_flags_a_healthy_robot_of_five_and_the_normalised_weight_does_not() {
        let sensor = PopulationConfig {
            window: MatchConfig { s: 5.0, g: 5, k: 0 },
            learned: MatchConfig { s: 3.3, g: 1, k: 10 },
            k1: 0.18,
            k2: 0.3,
            k3: 1.2,
        };
        let healthy = vec![1.0; 30];
        let own = vec![1.0; 300];
        let others: Vec<Vec<f64>> = (0..4).map(|_| vec![1.0; 300]).collect();
        let others: Vec<&[f64]> = others.iter().map(Vec::as_slice).collect();
        let mut paper = Repertoire::new(1);
        paper.offer(healthy.clone(), ADD, 1.2, &[], sensor.learned);
        // dx = 5 - 0.18 * 4 * 5 - 0.3 = 1.1 > 1: flagged at the first update.
        assert!(paper.update(&own, &others, &sensor, 1.0));
        assert!((paper.members()[0].x - 1.1).abs() < 1e-12);
        let mut normalised = Repertoire::new(1);
        normalised.offer(healthy, ADD, 1.2, &[], sensor.learned);
        // Weighed as at N_ref = 10: dx = 5 - 0.18 * 9 * 5 - 0.3 < 0, removed.
        assert!(!normalised.update(&own, &others, &sensor, 9.0 / 4.0));
        assert!(normalised.members().is_empty());
    }

    #[test]
    fn the_k1_factor_scales_suppression_only() {
        let mut x = Repertoire::new(3);
        x.offer(constant(0.3, 30), ADD, 1.2, &[], cfg().learned);
        let own = constant(0.3, 300);
        let others: Vec<Vec<f64>> = (0..4).map(|_| constant(0.3, 300)).collect();
        let others: Vec<&[f64]> = others.iter().map(Vec::as_slice).collect();
        // The paper's sum over 4 windows: dx = 4 - 0.24 * 4 * 4 - 0.3 = -0.14, removed.
        let mut paper = x.clone();
        assert!(!paper.update(&own, &others, &cfg(), 1.0));
        assert!(paper.members().is_empty());
        // Weighed as 9 windows (N_ref = 10 heard through 4): dx = 4 - 0.24 * 9 * 4 - 0.3.
        x.update(&own, &others, &cfg(), 9.0 / 4.0);
        assert!(x.members().is_empty());
        let mut y = Repertoire::new(3);
        y.offer(constant(0.3, 30), ADD, 1.2, &[], cfg().learned);
        // Half the weight: dx = 4 - 0.12 * 4 * 4 - 0.3 = 1.78, a detection.
        assert!(y.update(&own, &others, &cfg(), 0.5));
        assert!((y.members()[0].x - 1.78).abs() < 1e-12);
    }
}
