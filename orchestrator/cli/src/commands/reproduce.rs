//! `swarm reproduce`.

use swarm_orchestrator::RunOptions;
use swarm_protocol::Scenario;

use crate::args::{ExperimentArg, Globals, ReproduceArgs};
use crate::error::CliError;

/// `swarm reproduce`: the paper's experiments.
pub fn reproduce(args: &ReproduceArgs, g: Globals) -> Result<(), CliError> {
    super::refuse_stdout("--out", &args.out, "a folder (a campaign is many files)")?;
    use swarm_studies::campaign::experiments::Experiment;
    let replicates = args.seeds.or(args.replicates).unwrap_or(if args.quick { 2 } else { 10 });
    if !(1..=1000).contains(&replicates) {
        return Err(CliError::Input(format!(
            "invalid value for `--replicates`: got {replicates}; accepted: an integer in [1, 1000] (seeds above 1000 are for learning)"
        )));
    }
    let jobs = args.jobs.unwrap_or_else(swarm_studies::campaign::runner::default_jobs);
    if jobs == 0 {
        return Err(CliError::Input("invalid value for `--jobs`: got 0; accepted: an integer >= 1".into()));
    }
    let mut experiments = Vec::new();
    for w in &args.what {
        match w {
            ExperimentArg::TableBases => experiments.push(Experiment::TableBases),
            ExperimentArg::D0Sweep => experiments.push(Experiment::D0Sweep),
            ExperimentArg::AapdDeltas => experiments.push(Experiment::AapdDeltas),
            ExperimentArg::AapdCompare => experiments.push(Experiment::AapdCompare),
            ExperimentArg::AapdSizes => experiments.push(Experiment::AapdSizes),
            ExperimentArg::All => experiments.extend(Experiment::ALL),
        }
    }
    let campaign = swarm_studies::campaign::Campaign {
        experiments,
        replicates,
        duration_s: args.duration.unwrap_or(Scenario::default().trial.duration_s),
        jobs,
        out: args.out.clone(),
        shard: args.shard,
        run: RunOptions { transport: args.transport, ..RunOptions::default() },
        progress: g.progress,
    };
    swarm_studies::campaign::check_outputs(&args.out).map_err(super::output("--out"))?;
    let outcome = swarm_studies::campaign::reproduce(&campaign)?;
    let run = &outcome.run;
    println!(
        "{} trials run, {} already on record, {} failed, in {:.1} s ({:.1} trials/s) on {jobs} threads",
        run.ran,
        run.skipped,
        run.failures.len(),
        run.wall_s,
        run.ran as f64 / run.wall_s.max(1e-9)
    );
    if outcome.outputs {
        println!("report: {}", args.out.join("REPORT.md").display());
    } else {
        println!(
            "shard written to {}; combine the shards with `swarm merge DIR... --out DIR`",
            args.out.display()
        );
    }
    if !run.failures.is_empty() {
        let list: Vec<String> =
            run.failures.iter().map(|f| format!("{} seed {}: {}", f.key, f.seed, f.error)).collect();
        return Err(CliError::Run(format!(
            "{} trials failed (rerun with the same --out to retry them):\n  {}",
            list.len(),
            list.join("\n  ")
        )));
    }
    Ok(())
}

/// `swarm merge`: combines the shards of one campaign into one folder.
pub fn merge(args: &crate::args::MergeArgs) -> Result<(), CliError> {
    super::refuse_stdout("--out", &args.out, "a folder (a campaign is many files)")?;
    swarm_studies::campaign::check_outputs(&args.out).map_err(super::output("--out"))?;
    let merged = swarm_studies::campaign::merge(&args.dirs, &args.out, args.allow_partial)?;
    if merged.missing > 0 {
        eprintln!(
            "warning: {} of {} trials of the campaign are missing (--allow-partial); the report says so in its first line",
            merged.missing, merged.total
        );
    }
    println!(
        "merged {} trials from {} folders into {}; report: {}",
        merged.trials,
        args.dirs.len(),
        args.out.display(),
        args.out.join("REPORT.md").display()
    );
    Ok(())
}
