//! A repertoire `X` of behavioural signatures `p_i` with population scores `x_i`
//! (equation `ok` of the paper).

use swarm_protocol::scenario::{MatchConfig, PopulationConfig};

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
}

impl Repertoire {
    /// An empty repertoire of `dims`-dimensional signatures.
    pub fn new(dims: usize) -> Self {
        Self { dims, members: Vec::new() }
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
    /// `dx_i = m(p_i, W_0) (1 + k3 max_y m(p_i, y)) - k1 sum_j m(p_i, W_j) - k2`;
    /// members with `x_i < 0` are removed. Returns true if some `x_i > 1` (a fault).
    pub fn update(&mut self, own: &[f64], others: &[&[f64]], cfg: &PopulationConfig) -> bool {
        let w = params(cfg.window);
        let dims = self.dims;
        let own = Sequence::new(own, dims);
        for m in self.members.iter_mut() {
            let p = Sequence::new(&m.signature, dims);
            let stimulation = matching_specificity(p, own, w) * (1.0 + cfg.k3 * m.learned_match);
            let suppression: f64 =
                others.iter().map(|wj| matching_specificity(p, Sequence::new(wj, dims), w)).sum();
            m.x += stimulation - cfg.k1 * suppression - cfg.k2;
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
        assert!(x.update(&own, &others, &cfg()));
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
        assert!(!x.update(&own, &others, &cfg()));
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
        assert!(x.update(&own, &others, &cfg()));
        assert!((x.members()[0].x - 8.02).abs() < 1e-9);
    }
}
