//! `swarm bench-ipc`: the scenario of each row, the run, and its CSV.

use swarm_orchestrator::ipc::bench::BenchRow;
use swarm_protocol::Scenario;
use swarm_studies::scale::policy::{study_scenario, Policy};

use crate::args::BenchArgs;
use crate::error::CliError;

/// The columns of `swarm bench-ipc --csv`, one row per trial.
pub const BENCH_HEADER: [&str; 14] = [
    "n",
    "exchange",
    "load_1min",
    "real_time_factor",
    "tick_p50_us",
    "tick_p99_us",
    "wakeups_per_tick",
    "cpu_per_agent_s",
    "cpu_per_agent_tick_us",
    "cpu_per_agent_tick_only_us",
    "cpu_world_s",
    "peak_rss_sum_kb",
    "shm_files",
    "seed",
];

/// The scenarios of the rows, each N under each exchange policy in the order given: the
/// scaling study's base (GPF, open, AAPD on, the arena scaled by sqrt(N / D)) with the
/// detector asked for, and `local`'s radio range the default R_c.
pub fn scenarios(args: &BenchArgs) -> Vec<Scenario> {
    let density = (args.density_robots > 0).then_some(args.density_robots);
    let range_m = Scenario::default().communication.range_m;
    let mut out = Vec::new();
    for &n in &args.robots {
        for &exchange in &args.exchange {
            let mut s = study_scenario(n, args.duration, density, &Policy { exchange, range_m });
            s.detector.kind = args.detector;
            out.push(s);
        }
    }
    out
}

/// The table as CSV, from the rows of a run with `seed`.
fn csv(rows: &[BenchRow], seed: u64) -> String {
    let rows = rows.iter().map(|r| {
        vec![
            r.n.to_string(),
            r.exchange.name().to_string(),
            super::cell(r.load_1min),
            super::float(r.real_time_factor),
            super::float(r.latency.p50_us),
            super::float(r.latency.p99_us),
            super::float(r.wakeups_per_tick),
            super::float(r.cpu_per_agent_s),
            super::float(r.cpu_per_agent_tick_us),
            super::float(r.cpu_per_agent_tick_only_us),
            super::float(r.cpu_world_s),
            r.peak_rss_sum_kb.to_string(),
            r.shm_files.map_or(String::new(), |f| f.to_string()),
            seed.to_string(),
        ]
    });
    super::csv_text(&BENCH_HEADER, rows)
}

/// `swarm bench-ipc`: every row's trial over ipc, the table on standard output.
pub fn bench(args: &BenchArgs) -> Result<(), CliError> {
    if let Some(path) = &args.csv {
        super::refuse_stdout("--csv", path, "a file path (the table goes to standard output)")?;
    }
    super::check_outputs(&[("--csv", args.csv.as_deref())])?;
    let scenarios = scenarios(args);
    for s in &scenarios {
        s.validate()?;
    }
    let rows = swarm_orchestrator::ipc::bench::run(&scenarios, args.seed)?;
    if let Some(path) = &args.csv {
        super::write_output("--csv", path, csv(&rows, args.seed).as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use swarm_protocol::scenario::DetectorKind;
    use swarm_protocol::Exchange;

    fn parse(line: &[&str]) -> Result<BenchArgs, clap::Error> {
        let cli = crate::args::Cli::try_parse_from([&["swarm", "bench-ipc"], line].concat())?;
        match cli.command {
            crate::args::Command::BenchIpc(b) => Ok(b),
            other => panic!("parsed as {other:?}"),
        }
    }

    #[test]
    fn the_default_is_the_issues_scenario_global_aapd_and_ten_robots_per_paper_arena() {
        let b = parse(&[]).unwrap();
        assert_eq!(b.robots, [5, 10, 20, 50, 100]);
        assert_eq!(
            (b.exchange.as_slice(), b.detector, b.density_robots),
            (&[Exchange::Global][..], DetectorKind::Aapd, 10)
        );
        let s = scenarios(&b);
        assert_eq!(s.len(), 5);
        let s100 = &s[4];
        assert_eq!(s100.trial.robots, 100);
        assert_eq!(s100.arena.scale, 10f64.sqrt());
        assert_eq!(s100.detector.kind, DetectorKind::Aapd);
        assert_eq!(s100.communication.exchange, Exchange::Global);
        assert_eq!(s100.trial.duration_s, 60.0);
        assert!(s.iter().all(|s| s.validate().is_ok()));
    }

    #[test]
    fn each_n_runs_under_each_exchange_with_the_detector_and_density_asked_for() {
        let b = parse(&["--robots", "20,1000", "--exchange", "global,local", "--detector", "none"]).unwrap();
        let b = BenchArgs { density_robots: 0, ..b };
        let s = scenarios(&b);
        let rows: Vec<(u32, Exchange)> =
            s.iter().map(|s| (s.trial.robots, s.communication.exchange)).collect();
        let want = [
            (20, Exchange::Global),
            (20, Exchange::Local),
            (1000, Exchange::Global),
            (1000, Exchange::Local),
        ];
        assert_eq!(rows, want);
        assert!(s.iter().all(|s| s.detector.kind == DetectorKind::None && s.arena.scale == 1.0));
        assert_eq!(s[1].communication.range_m, Scenario::default().communication.range_m);
        let b = parse(&["--robots", "1000", "--density-robots", "10", "--duration", "5"]).unwrap();
        let s = scenarios(&b);
        assert_eq!((s[0].arena.scale, s[0].trial.duration_s), (10.0, 5.0));
        assert!(s[0].validate().is_ok(), "{:?}", s[0].validate());
    }

    #[test]
    fn sizes_past_what_ipc_runs_and_unknown_values_are_refused() {
        for bad in [
            &["--robots", "1001"][..],
            &["--robots", "0"],
            &["--exchange", "radio"],
            &["--detector", "oracle"],
            &["--density-robots", "-1"],
            &["--duration", "0"],
        ] {
            let e = parse(bad).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{bad:?}: {e}");
        }
        assert!(parse(&["--robots", "1001"]).unwrap_err().to_string().contains("[1, 1000]"));
    }

    #[test]
    fn the_csv_has_a_row_per_trial_and_an_empty_cell_for_what_was_not_measured() {
        let row = BenchRow {
            n: 20,
            exchange: Exchange::Local,
            load_1min: None,
            real_time_factor: 312.5,
            latency: Default::default(),
            wakeups_per_tick: 22.5,
            cpu_per_agent_s: 0.25,
            cpu_per_agent_tick_us: 69.4,
            cpu_per_agent_tick_only_us: 51.5,
            cpu_world_s: 0.125,
            peak_rss_sum_kb: 123_456,
            shm_files: None,
        };
        let text = csv(&[row.clone(), BenchRow { shm_files: Some(1202), load_1min: Some(7.5), ..row }], 3);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], BENCH_HEADER.join(","));
        assert_eq!(lines[1], "20,local,,312.5,0,0,22.5,0.25,69.4,51.5,0.125,123456,,3");
        assert_eq!(lines[2], "20,local,7.5,312.5,0,0,22.5,0.25,69.4,51.5,0.125,123456,1202,3");
        assert_eq!(lines.len(), 3);
    }
}
