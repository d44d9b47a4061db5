//! `swarm run`: one trial, its summary, its report and its recording.

use std::time::Instant;

use swarm_orchestrator::files::write_atomically;
use swarm_orchestrator::{run_trial, RunOptions, RunReport, Simulation, Transport};
use swarm_viz::record::Recorder;

use crate::args::RunArgs;
use crate::error::CliError;
use crate::scenario::{run_seed, scenario_from_args};
use crate::summary::summary;

/// `swarm run`: one trial.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let scenario = scenario_from_args(args)?;
    let seed = run_seed(args, &scenario);
    // --max-speed is checked as it is parsed (args::num::max_speed): 0 or [0.01, 1e6].
    if !(10..=3_600_000).contains(&args.agent_timeout_ms) {
        return Err(CliError::Input(format!(
            "invalid value for --agent-timeout-ms: got {}; accepted: an integer in [10, 3600000]",
            args.agent_timeout_ms
        )));
    }
    // A recording reads the world every tick, which lives in this process only in-process.
    let transport = match (args.transport, &args.record) {
        (Some(Transport::Ipc), Some(_)) => return Err(CliError::Input(
            "--record needs --transport inproc: the recorder reads the world every tick, in this process \
                 (the results are the same as over ipc)"
                .into(),
        )),
        (Some(t), _) => t,
        (None, Some(_)) => Transport::Inproc,
        (None, None) => Transport::Ipc,
    };
    let options = RunOptions {
        transport,
        ipc: swarm_orchestrator::ipc::IpcOptions {
            agent_timeout_ms: args.agent_timeout_ms,
            max_speed: args.max_speed,
            inject_bad_at_tick: args.inject_bad_at_tick,
            exe: None,
        },
    };
    super::check_outputs(&[("--out", args.out.as_deref()), ("--record", args.record.as_deref())])?;
    let started = Instant::now();
    let report = match &args.record {
        None => run_trial(&scenario, seed, &options),
        Some(path) => {
            let mut recorder = Recorder::create(path, &scenario, seed).map_err(record_error)?;
            let results = Simulation::new(&scenario, seed).map(|mut sim| {
                while !sim.is_done() {
                    sim.step();
                    recorder.on_tick(sim.world());
                }
                sim.finish()
            });
            recorder.finish().map_err(record_error)?;
            results.map(RunReport::of).map_err(swarm_orchestrator::TrialError::World)
        }
    }
    .map_err(CliError::from)?;
    let wall = started.elapsed().as_secs_f64();
    print!("{}", summary(&report.results, wall, args.quiet));
    let interrupted = report.communication.as_ref().is_some_and(|c| c.interrupted);
    if let Some(c) = &report.communication {
        if !args.quiet || interrupted || !c.deaths.is_empty() {
            print!("{}", c.summary());
        }
    }
    if let Some(path) = &args.out {
        write_atomically(path, report.to_json().as_bytes()).map_err(super::output("--out"))?;
        if !args.quiet {
            println!("results written to {}", path.display());
        }
    }
    if let (Some(path), false) = (&args.record, args.quiet) {
        println!("recording written to {}", path.display());
    }
    if interrupted {
        return Err(CliError::Interrupted);
    }
    Ok(())
}

/// A recording that could not be made: a refused path is bad input (exit 2), a failed
/// write (a full disk) is not (exit 1).
fn record_error(e: swarm_viz::record::RecordError) -> CliError {
    match e {
        swarm_viz::record::RecordError::Output(e) => super::output("--record")(e),
        e => CliError::Run(e.to_string()),
    }
}
