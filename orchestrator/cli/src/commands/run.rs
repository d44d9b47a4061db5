//! `swarm run`: one trial, its summary, its report and its recording.

use std::time::Instant;

use swarm_orchestrator::ipc::domain::Domains;
use swarm_orchestrator::progress::Progress;
use swarm_orchestrator::results::TrialResults;
use swarm_orchestrator::{run_trial, RunOptions, RunReport, Simulation, Transport};
use swarm_viz::record::Recorder;

use crate::args::{is_stdout, Globals, RunArgs};
use crate::error::CliError;
use crate::scenario::{run_seed, scenario_from_args};
use crate::summary::summary;

/// The columns of `swarm run --csv`, one row per robot (slot).
pub const ROBOTS_HEADER: [&str; 17] = [
    "seed",
    "slot",
    "resources",
    "afflicted",
    "d_l",
    "d_r",
    "d_s",
    "p_d_l",
    "p_d_r",
    "p_d_s",
    "energy_used",
    "seconds_stuck",
    "longest_in_place_s",
    "motor_failed_at_s",
    "sensor_failed_at_s",
    "carrying_at_end",
    "detections",
];

/// `swarm run --csv`: one row per robot, in slot order.
pub fn robots_csv(r: &TrialResults) -> String {
    let rows = r.robots.iter().map(|x| {
        let [d_l, d_r, d_s] = x.coefficients;
        let [p_l, p_r, p_s] = x.probabilities;
        let detections = r.detections.iter().filter(|d| d.robot == x.slot).count();
        vec![
            r.seed.to_string(),
            x.slot.to_string(),
            x.resources.to_string(),
            x.afflicted.to_string(),
            super::float(d_l),
            super::float(d_r),
            super::float(d_s),
            super::float(p_l),
            super::float(p_r),
            super::float(p_s),
            super::float(x.energy_used),
            super::float(x.seconds_stuck),
            super::float(x.longest_in_place_s),
            super::cell(x.motor_failed_at_s),
            super::cell(x.sensor_failed_at_s),
            x.carrying.to_string(),
            detections.to_string(),
        ]
    });
    super::csv_text(&ROBOTS_HEADER, rows)
}

/// `swarm run`: one trial.
pub fn run(args: &RunArgs, g: Globals) -> Result<(), CliError> {
    let scenario = scenario_from_args(args)?;
    if let Some(p) = &args.record {
        super::refuse_stdout("--record", p, "a file path (the recording is written as the run goes)")?;
    }
    let seed = run_seed(args, &scenario);
    // --max-speed is checked as it is parsed (args::num::max_speed): 0 or [0.01, 1e6].
    if !(10..=3_600_000).contains(&args.agent_timeout_ms) {
        return Err(CliError::Input(format!(
            "invalid value for --agent-timeout-ms: got {}; accepted: an integer in [10, 3600000]",
            args.agent_timeout_ms
        )));
    }
    // Human text goes to stderr when an output takes standard output.
    let to_stdout = [&args.out, &args.csv].into_iter().flatten().any(|p| is_stdout(p));
    let say = |text: &str| {
        if to_stdout {
            eprint!("{text}");
        } else {
            print!("{text}");
        }
    };
    let transport = transport_of(args, g, scenario.trial.robots)?;
    let options = RunOptions { transport, ipc: ipc_options_of(args, g, transport, scenario.trial.robots)? };
    super::check_outputs(&[
        ("--out", args.out.as_deref()),
        ("--csv", args.csv.as_deref()),
        ("--record", args.record.as_deref()),
    ])?;
    let started = Instant::now();
    let report = match transport {
        Transport::Ipc => run_trial(&scenario, seed, &options).map_err(CliError::from)?,
        Transport::Inproc => {
            in_threads(args.threads, || run_inproc(&scenario, seed, args.record.as_deref(), g))?
        }
    };
    let wall = started.elapsed().as_secs_f64();
    say(&summary(&report.results, wall, g.quiet));
    let interrupted = report.communication.as_ref().is_some_and(|c| c.interrupted);
    if let Some(c) = &report.communication {
        if !g.quiet || interrupted || !c.deaths.is_empty() {
            say(&c.summary());
        }
    }
    let outputs = [
        ("--out", &args.out, "results", report.to_json()),
        (
            "--csv",
            &args.csv,
            "per-robot table",
            args.csv.as_ref().map(|_| robots_csv(&report.results)).unwrap_or_default(),
        ),
    ];
    for (flag, path, what, text) in outputs {
        if let Some(path) = path {
            super::write_output(flag, path, text.as_bytes())?;
            if !g.quiet && !is_stdout(path) {
                say(&format!("{what} written to {}\n", path.display()));
            }
        }
    }
    if let (Some(path), false) = (&args.record, g.quiet) {
        say(&format!("recording written to {}\n", path.display()));
    }
    if interrupted {
        return Err(CliError::Interrupted);
    }
    Ok(())
}

/// The transport of a run of `robots`: `--transport`, else ipc; a recording reads the
/// world every tick, which lives in this process only in-process, so `--record` runs
/// inproc (saying so) and refuses an explicit ipc. A transport refuses more robots than
/// it runs ([`Transport::max_robots`]).
fn transport_of(args: &RunArgs, g: Globals, robots: u32) -> Result<Transport, CliError> {
    let transport = match (args.transport, &args.record) {
        (Some(Transport::Ipc), Some(_)) => return Err(CliError::Input(
            "--record needs --transport inproc: the recorder reads the world every tick, in this process \
                 (the results are the same as over ipc)"
                .into(),
        )),
        (Some(t), _) => t,
        (None, Some(_)) => {
            if !g.quiet {
                eprintln!("--record: running inproc (the recorder reads the world in this process; the results are those of ipc)");
            }
            Transport::Inproc
        }
        (None, None) => Transport::Ipc,
    };
    if robots > transport.max_robots() {
        return Err(CliError::Input(super::too_many_robots("`trial.robots` (--robots)", robots, transport)));
    }
    Ok(transport)
}

/// The run's split over domains (`--domains`, `--domain-of`), `None` for one domain.
fn domains_of(args: &RunArgs, transport: Transport, robots: u32) -> Result<Option<Domains>, CliError> {
    let count = args.domain_of.as_ref().map_or(args.domains, |r| r.len() as u32);
    if args.domain_of.is_some() && args.domains != 1 && args.domains != count {
        return Err(CliError::Input(format!(
            "--domains {} and --domain-of with {count} ranges disagree; give one of them",
            args.domains
        )));
    }
    let split = |r: &[(u32, u32)]| {
        Domains::from_ranges(robots as usize, r)
            .map_err(|e| CliError::Input(format!("invalid value for --domain-of: {e}")))
    };
    if count <= 1 {
        // one range is one domain, and must still cover the trial
        if let Some(r) = &args.domain_of {
            split(r)?;
        }
        return Ok(None);
    }
    if transport != Transport::Ipc {
        return Err(CliError::Input(format!(
            "--domains {count} needs --transport ipc: domains split the processes of an ipc run"
        )));
    }
    if count > robots {
        return Err(CliError::Input(format!(
            "--domains {count}: at most one domain per robot, and the trial has {robots} (`trial.robots`)"
        )));
    }
    match &args.domain_of {
        None => Ok(Some(Domains::round_robin(robots as usize, count))),
        Some(r) => split(r).map(Some),
    }
}

/// The ipc options the flags give, the split over domains checked.
fn ipc_options_of(
    args: &RunArgs,
    g: Globals,
    transport: Transport,
    robots: u32,
) -> Result<swarm_orchestrator::ipc::IpcOptions, CliError> {
    let domains = domains_of(args, transport, robots)?;
    let remote_domains = remote_domains_of(args, domains.as_ref())?;
    Ok(swarm_orchestrator::ipc::IpcOptions {
        agent_timeout_ms: args.agent_timeout_ms,
        max_speed: args.max_speed,
        inject_bad_at_tick: args.inject_bad_at_tick,
        exe: None,
        progress: g.progress,
        domains,
        listen: args.listen.clone(),
        remote_domains,
    })
}

/// `--remote-domains`, checked against the split.
fn remote_domains_of(args: &RunArgs, domains: Option<&Domains>) -> Result<Vec<u32>, CliError> {
    let k = domains.map_or(1, |d| d.count);
    if let Some(bad) = args.remote_domains.iter().find(|&&d| d >= k) {
        return Err(CliError::Input(format!(
            "invalid value for --remote-domains: got {bad}; accepted: domains in [1, {}] of the --domains {k} split",
            k.saturating_sub(1)
        )));
    }
    if !args.remote_domains.is_empty() && args.listen.is_none() {
        return Err(CliError::Input(
            "--remote-domains needs --listen ENDPOINT (e.g. tcp/0.0.0.0:7447): the other hosts' gateways connect there"
                .into(),
        ));
    }
    Ok(args.remote_domains.clone())
}

/// Runs `f` on a worker of a pool of `threads` (`--threads`; by default every core, or
/// `RAYON_NUM_THREADS`), given a main thread's stack. On a worker, the tick's sequential
/// part runs on one of the pool's threads: a parallel part then wakes one thread, not
/// every worker and then this one again.
fn in_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> Result<T, CliError> + Send,
) -> Result<T, CliError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).stack_size(8 << 20).build();
    let what = threads.map_or("the default threads".to_string(), |k| format!("{k} threads"));
    pool.map_err(|e| CliError::Run(format!("starting {what}: {e}")))?.install(f)
}

/// An in-process run, stepped here so that a recording reads the world after every tick
/// and progress (ticks, with an ETA) shows on stderr.
fn run_inproc(
    scenario: &swarm_protocol::Scenario,
    seed: u64,
    record: Option<&std::path::Path>,
    g: Globals,
) -> Result<RunReport, CliError> {
    let mut recorder =
        record.map(|p| Recorder::create(p, scenario, seed)).transpose().map_err(record_error)?;
    let ticks = (scenario.trial.duration_s / scenario.dt()).ceil() as u64;
    let results = Simulation::new(scenario, seed).map(|mut sim| {
        let mut progress = Progress::new(g.progress, ticks, "ticks");
        while !sim.is_done() {
            sim.step();
            if let Some(r) = &mut recorder {
                r.on_tick(sim.world());
                r.on_detectors(sim.world(), sim.controllers());
            }
            progress.inc(1);
        }
        progress.finish();
        sim.finish()
    });
    if let Some(r) = recorder {
        r.finish().map_err(record_error)?;
    }
    let results = results.map_err(|e| CliError::from(swarm_orchestrator::TrialError::World(e)))?;
    Ok(RunReport::of(results))
}

/// A recording that could not be made: a refused path is bad input (exit 2), a failed
/// write (a full disk) is not (exit 1).
fn record_error(e: swarm_viz::record::RecordError) -> CliError {
    match e {
        swarm_viz::record::RecordError::Output(e) => super::output("--record")(e),
        e => CliError::Run(e.to_string()),
    }
}
