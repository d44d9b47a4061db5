//! Growth exponents: the slope `b` of `y = a N^b` fitted by least squares in log-log.

/// The exponent `b` of `y ~ N^b` over the points `(n, y)` with `y > 0`; `None` with fewer
/// than two distinct `n`.
///
/// ```
/// use swarm_studies::scale::fit::growth_exponent;
/// let quadratic: Vec<(f64, f64)> = [5.0, 10.0, 20.0].iter().map(|&n| (n, 3.0 * n * n)).collect();
/// assert!((growth_exponent(&quadratic).unwrap() - 2.0).abs() < 1e-12);
/// assert_eq!(growth_exponent(&[(5.0, 1.0)]), None);
/// ```
pub fn growth_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> =
        points.iter().filter(|(n, y)| *n > 0.0 && *y > 0.0).map(|(n, y)| (n.ln(), y.ln())).collect();
    let k = logs.len() as f64;
    if logs.len() < 2 {
        return None;
    }
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / k;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / k;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx == 0.0 {
        return None;
    }
    Some(logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx)
}

pub use crate::campaign::stats::median_f64;
