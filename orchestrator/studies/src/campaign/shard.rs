//! `--shard K/N`: the K-th of N disjoint slices of a campaign's canonical job list, so
//! the slices of N machines add up to the whole campaign exactly once.

use super::experiments::Job;

/// Shard `index` (1-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, in 1..=N.
    pub index: u32,
    /// N.
    pub count: u32,
}

impl Shard {
    /// Job `i` of the canonical list belongs to shard `i mod N + 1`, so slices are
    /// disjoint, cover everything and are balanced across experiments.
    pub fn select(&self, jobs: Vec<Job>) -> Vec<Job> {
        jobs.into_iter()
            .enumerate()
            .filter(|(i, _)| (*i as u64 % self.count as u64) as u32 + 1 == self.index)
            .map(|(_, j)| j)
            .collect()
    }
}

/// A `--shard` that is not `K/N` with 1 <= K <= N.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}`: expected K/N with 1 <= K <= N, e.g. 2/8")]
pub struct ShardError(pub String);

/// Parses `K/N` with 1 <= K <= N.
pub fn parse_shard(s: &str) -> Result<Shard, ShardError> {
    let bad = || ShardError(s.to_string());
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (index, count): (u32, u32) = match (k.trim().parse(), n.trim().parse()) {
        (Ok(k), Ok(n)) => (k, n),
        _ => return Err(bad()),
    };
    if index == 0 || index > count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

#[cfg(test)]
mod tests {
    use super::super::experiments::{jobs, Experiment};
    use super::*;

    #[test]
    fn shards_are_disjoint_and_cover_the_campaign() {
        let all = jobs(&[Experiment::TableBases], 3, None);
        let mut seen: Vec<(String, u64)> = (1..=4)
            .flat_map(|k| Shard { index: k, count: 4 }.select(all.clone()))
            .map(|j| (j.key, j.seed))
            .collect();
        seen.sort();
        let mut want: Vec<(String, u64)> = all.into_iter().map(|j| (j.key, j.seed)).collect();
        want.sort();
        assert_eq!(seen, want);
        assert_eq!(parse_shard("2/8"), Ok(Shard { index: 2, count: 8 }));
        assert!(parse_shard("0/8").is_err() && parse_shard("9/8").is_err() && parse_shard("x").is_err());
    }
}
