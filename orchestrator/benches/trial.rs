//! Whole-trial benchmark: one 900 s trial, no detector, in-process, on one core.
//!
//! `cargo bench -p swarm-orchestrator --bench trial` prints a Markdown table: the median
//! (and fastest) wall time of several runs of each scenario and the real-time factor.
//! Set `SWARM_BENCH_RUNS` to change the number of runs (default 9). Targets: N = 20, GPF,
//! open, 900 s in at most 100 ms (9,000 x real time or better); the same with the AAPD
//! detector on every robot (`--degrade-all 0.01:0.15`, T_P) in at most 1 s.

use std::time::Instant;

use swarm_orchestrator::{run_trial, RunOptions};
use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel, ResolutionPolicy};
use swarm_protocol::Scenario;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs each bench once, quickly.
    let quick = !std::env::args().any(|a| a == "--bench");
    let runs: usize = if quick {
        1
    } else {
        std::env::var("SWARM_BENCH_RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(9)
    };
    println!(
        "| algorithm | arena | N | detector | median wall (ms) | fastest (ms) | real-time factor (median) |"
    );
    println!("|---|---|---:|---|---:|---:|---:|");
    let mut cases = Vec::new();
    for alg in [Algorithm::Gpf, Algorithm::Lpf] {
        for arena in [ArenaKind::Open, ArenaKind::Constrained] {
            for n in [5u32, 10, 20] {
                cases.push((alg, arena, n, DetectorKind::None));
            }
        }
    }
    cases.push((Algorithm::Gpf, ArenaKind::Open, 20, DetectorKind::Aapd));
    {
        for (alg, arena, n, detector) in cases {
            {
                let mut s = Scenario::default();
                s.trial.robots = n;
                s.trial.algorithm = alg;
                s.trial.arena = arena;
                if detector == DetectorKind::Aapd {
                    s.detector.kind = detector;
                    s.degradation.faults = FaultModel::All { p_min: 0.01, p_max: 0.15 };
                    s.resolution.policy = ResolutionPolicy::Predictive;
                }
                if quick {
                    s.trial.duration_s = 10.0;
                }
                let mut times: Vec<f64> = (0..runs)
                    .map(|i| {
                        let t = Instant::now();
                        let r = run_trial(&s, 1 + i as u64, &RunOptions::inproc()).unwrap();
                        std::hint::black_box(r.results.total_resources);
                        t.elapsed().as_secs_f64()
                    })
                    .collect();
                times.sort_by(f64::total_cmp);
                let median = times[times.len() / 2];
                println!(
                    "| {alg:?} | {arena:?} | {n} | {detector:?} | {:.1} | {:.1} | {:.0} |",
                    median * 1e3,
                    times[0] * 1e3,
                    s.trial.duration_s / median
                );
            }
        }
    }
}
