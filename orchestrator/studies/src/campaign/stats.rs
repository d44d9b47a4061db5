//! The statistics of the paper's tables: medians and quartiles of pooled samples, and
//! percentage differences.

/// Quartiles of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Sample size.
    pub count: usize,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
}

/// The percentage by which `a` exceeds `b`; `None` when `b` is 0.
pub fn pct(a: f64, b: f64) -> Option<f64> {
    (b != 0.0).then(|| (a - b) / b * 100.0)
}

/// The median of `values` (`None` if empty), as [`summary`] takes it.
pub fn median_f64(values: &[f64]) -> Option<f64> {
    summary(values).map(|s| s.median)
}

/// Quartiles by linear interpolation between order statistics.
pub fn summary(values: &[f64]) -> Option<Summary> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let x = p * (v.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (x - lo as f64)
    };
    Some(Summary { count: v.len(), q1: q(0.25), median: q(0.5), q3: q(0.75) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartiles_and_percentages() {
        let s = summary(&[0.1, 0.2, 0.3, 0.4, 0.5]).unwrap();
        assert_eq!((s.q1, s.median, s.q3), (0.2, 0.3, 0.4));
        assert_eq!(pct(3.0, 2.0), Some(50.0));
        assert_eq!(pct(3.0, 0.0), None);
    }
}
