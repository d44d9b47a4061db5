//! `swarm scale`.

use swarm_protocol::Exchange;

use crate::args::{Globals, ScaleArgs};
use crate::error::CliError;

fn scale_study(args: &ScaleArgs, g: Globals) -> Result<swarm_studies::scale::ScaleStudy, CliError> {
    super::refuse_stdout("--out", &args.out, "a folder (the study is many files)")?;
    if let Some(doc) = &args.doc {
        super::refuse_stdout("--doc", doc, "a file path (written with the study's other files)")?;
    }
    use swarm_studies::scale::policy::{Policy, PolicyStudy};
    let bad = |flag: &str, accepted: &str, got: String| {
        CliError::Input(format!("invalid value for `{flag}`: got {got}; accepted: {accepted}"))
    };
    for (flag, list) in [("--robots", &args.robots), ("--trade-off-robots", &args.trade_off_robots)] {
        if list.is_empty() && flag == "--robots" {
            return Err(bad(flag, "at least one swarm size", "none".into()));
        }
        if let Some(n) = list.iter().find(|n| !(1..=1000).contains(*n)) {
            return Err(bad(flag, "swarm sizes in [1, 1000]", n.to_string()));
        }
    }
    if let Some(r) = args.ranges.iter().find(|r| !(r.is_finite() && **r > 0.0 && **r <= 100_000.0)) {
        return Err(bad("--range", "radio ranges in (0, 100000] metres", r.to_string()));
    }
    for (flag, v) in [("--duration", args.duration), ("--trade-off-duration", args.trade_off_duration)] {
        if !(v.is_finite() && v > 0.0 && v <= 86_400.0) {
            return Err(bad(flag, "simulated seconds in (0, 86400]", v.to_string()));
        }
    }
    for (flag, v) in [("--seeds", args.seeds), ("--trade-off-seeds", args.trade_off_seeds)] {
        if v == 0 {
            return Err(bad(flag, "at least 1 seed", "0".into()));
        }
    }
    if args.transport.is_empty() || args.exchange.is_empty() {
        return Err(bad("--transport / --exchange", "at least one value each", "none".into()));
    }
    let mut policies = Vec::new();
    for e in &args.exchange {
        match e {
            Exchange::Global => policies.push(Policy { exchange: Exchange::Global, range_m: 0.0 }),
            Exchange::Local => {
                policies.extend(args.ranges.iter().map(|&r| Policy { exchange: Exchange::Local, range_m: r }))
            }
        }
    }
    let mut seen = std::collections::HashSet::new();
    policies.retain(|p| seen.insert(p.label()));
    let density = (args.density_robots > 0).then_some(args.density_robots);
    let trade_off = (!args.no_trade_off && !args.trade_off_robots.is_empty()).then(|| PolicyStudy {
        policies: policies.clone(),
        suppressions: args.trade_off_suppression.clone(),
        robots: args.trade_off_robots.clone(),
        seeds: args.trade_off_seeds,
        duration_s: args.trade_off_duration,
        density_robots: density,
    });
    // as typed, but with paths under the working directory relative to it (a committed
    // report must not name this machine's folders)
    let cwd = std::env::current_dir().ok().map(|d| format!("{}/", d.display()));
    let command = std::env::args()
        .enumerate()
        .map(|(i, a)| match (i, &cwd) {
            (0, _) => "swarm".to_string(),
            (_, Some(c)) => a.strip_prefix(c.as_str()).map_or(a.clone(), str::to_string),
            _ => a,
        })
        .collect::<Vec<_>>()
        .join(" ");
    Ok(swarm_studies::scale::ScaleStudy {
        robots: args.robots.clone(),
        transports: args.transport.clone(),
        policies,
        seeds: args.seeds,
        duration_s: args.duration,
        density_robots: density,
        trade_off,
        out: args.out.clone(),
        doc: args.doc.clone().unwrap_or_else(|| args.out.join("COMMUNICATION.md")),
        command,
        agent_timeout_ms: args.agent_timeout_ms,
        progress: g.progress,
    })
}

/// `swarm scale`: the scaling study.
pub fn scale(args: &ScaleArgs, g: Globals) -> Result<(), CliError> {
    let study = scale_study(args, g)?;
    // every scenario of the grid must be valid before the first trial runs
    for &n in &study.robots {
        for p in &study.policies {
            let s = swarm_studies::scale::grid_scenario(&study, n, p);
            s.validate().map_err(|e| CliError::Input(format!("N = {n}: {e}")))?;
            swarm_world::World::new(&s, 1).map_err(|e| CliError::Input(format!("N = {n}: {e}")))?;
        }
    }
    swarm_studies::scale::report::check_outputs(&study).map_err(super::output("--out / --doc"))?;
    let o = swarm_studies::scale::run(&study).map_err(|e| CliError::Run(e.to_string()))?;
    let exact = o.points.iter().filter(|p| p.model_exact).count();
    println!(
        "{} grid points ({exact} with the model's counts exact), {} trade-off cells",
        o.points.len(),
        o.trade_off.len()
    );
    for f in &o.written {
        println!("wrote {}", f.display());
    }
    if o.interrupted {
        eprintln!("the outputs hold the runs that finished; run the same command again to go on");
        return Err(CliError::Interrupted);
    }
    if o.failures.is_empty() {
        Ok(())
    } else {
        Err(CliError::Run(format!("{} runs failed: {}", o.failures.len(), o.failures.join("; "))))
    }
}
