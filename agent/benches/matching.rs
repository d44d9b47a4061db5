//! Micro benchmark of the matching specificity kernel: `cargo bench -p swarm-agent --bench matching`.
//!
//! Prints the median, over several runs, of the nanoseconds per call for the two shapes
//! the detector evaluates most: a 30-point signature against a 300-point window
//! (3 dimensions, g = 5, k = 0), also with the window split by phase as the suppression
//! term scores it, and a signature against a signature (g = 1, k = 10).

use std::hint::black_box;
use std::time::Instant;

use swarm_agent::detector::matching::phased::PhasedWindow;
use swarm_agent::detector::matching::{matching_specificity, MatchParams, Sequence};

const RUNS: usize = 15;
const CALLS_PER_RUN: usize = 20_000;

/// Tiny deterministic linear congruential generator, uniform in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Median ns per call of `call`; also returns its last value so the case can be labelled.
fn median_ns(mut call: impl FnMut() -> f64) -> (f64, f64) {
    let mut runs = Vec::with_capacity(RUNS);
    let mut m = 0.0;
    for _ in 0..RUNS {
        let start = Instant::now();
        for _ in 0..CALLS_PER_RUN {
            m = black_box(call());
        }
        runs.push(start.elapsed().as_nanos() as f64 / CALLS_PER_RUN as f64);
    }
    runs.sort_by(f64::total_cmp);
    (runs[RUNS / 2], m)
}

/// Median ns per call of `m(a, b)`, and m.
fn time(a: &[f64], b: &[f64], dims: usize, p: MatchParams) -> (f64, f64) {
    let (sa, sb) = (Sequence::new(a, dims), Sequence::new(b, dims));
    median_ns(|| matching_specificity(black_box(sa), black_box(sb), black_box(p)))
}

/// Median ns per call of `m(a, b)` with `b` split by phase once ([`PhasedWindow`]), and m.
fn time_phased(a: &[f64], b: &[f64], dims: usize, p: MatchParams) -> (f64, f64) {
    let mut scratch = Vec::new();
    let w = PhasedWindow::split(Sequence::new(b, dims), p.g, &mut scratch);
    let sa = Sequence::new(a, dims);
    median_ns(|| black_box(&w).specificity(black_box(sa), black_box(p)))
}

fn main() {
    let mut rng = Lcg(42);
    let dims = 3;
    let random = |rng: &mut Lcg, len: usize| (0..len * dims).map(|_| rng.unit()).collect();
    let sig: Vec<f64> = random(&mut rng, 30);
    let win: Vec<f64> = random(&mut rng, 300);
    // Worst case for the early exit: a steady signature against a steady window, where
    // no residual ever reaches s and every point of every offset is summed.
    let steady_sig = vec![0.5; 30 * dims];
    let steady_win: Vec<f64> = (0..300 * dims).map(|_| 0.5 + 0.01 * rng.unit()).collect();
    let other_sig: Vec<f64> = random(&mut rng, 30);

    let cases: [(&str, &[f64], &[f64], MatchParams); 4] = [
        ("30 vs 300, D=3, g=5, k=0, s=4, random (early exit)", &sig, &win, MatchParams::MOTOR_WINDOW),
        (
            "30 vs 300, D=3, g=5, k=0, s=4, steady (no early exit)",
            &steady_sig,
            &steady_win,
            MatchParams::MOTOR_WINDOW,
        ),
        ("30 vs 30,  D=3, g=1, k=10, s=1.5, random", &sig, &other_sig, MatchParams::ADD_RULE),
        ("30 vs 30,  D=3, g=1, k=10, s=1.5, identical", &sig, &sig, MatchParams::ADD_RULE),
    ];
    for (name, a, b, p) in cases {
        let (ns, m) = time(a, b, dims, p);
        println!("{name:<56} {ns:>8.1} ns/call  (m = {m:.6})");
        if p.k == 0 {
            let (ns, m) = time_phased(a, b, dims, p);
            println!("{:<56} {ns:>8.1} ns/call  (m = {m:.6})", "  the same, window split by phase");
        }
    }
    let mut scratch = Vec::new();
    let (ns, _) = median_ns(|| {
        let w = PhasedWindow::split(Sequence::new(black_box(&win), dims), 5, &mut scratch);
        black_box(&w);
        0.0
    });
    println!("{:<56} {ns:>8.1} ns/call", "splitting a 300-point window, D=3, g=5");
}
