//! `swarm scale`.

use swarm_orchestrator::ipc::domain::MAX_DOMAINS;
use swarm_orchestrator::Transport;
use swarm_protocol::scenario::MAX_ROBOTS;
use swarm_protocol::{ConfigError, Exchange, Scenario};

use crate::args::{Globals, ScaleArgs};
use crate::error::CliError;

/// The flags' values, each against its range (clap parses most; this holds for values
/// it lets through, such as an empty list), and every size against the transports.
fn check_flags(args: &ScaleArgs) -> Result<(), CliError> {
    let bad = |flag: &str, accepted: &str, got: String| {
        CliError::Input(format!("invalid value for `{flag}`: got {got}; accepted: {accepted}"))
    };
    for (flag, list) in [("--robots", &args.robots), ("--trade-off-robots", &args.trade_off_robots)] {
        if list.is_empty() && flag == "--robots" {
            return Err(bad(flag, "at least one swarm size", "none".into()));
        }
        if let Some(n) = list.iter().find(|n| !(1..=MAX_ROBOTS).contains(*n)) {
            return Err(bad(flag, &format!("swarm sizes in [1, {MAX_ROBOTS}]"), n.to_string()));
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
    // every size runs over every transport: a grid with ipc points missing past 1000 would
    // compare the transports on sizes that differ
    for &t in &args.transport {
        if let Some(&n) = args.robots.iter().find(|&&n| n > t.max_robots()) {
            return Err(CliError::Input(format!(
                "{}; every size of the grid runs over every transport of --transport (default ipc,inproc): run the sizes past {} with --transport inproc",
                super::too_many_robots("`--robots`", n, t),
                t.max_robots()
            )));
        }
    }
    check_domains(args)
}

/// `--domains` against its range, the transports and the grid's sizes: a split needs ipc
/// among the transports, and at most one domain per robot of the smallest swarm.
fn check_domains(args: &ScaleArgs) -> Result<(), CliError> {
    if let Some(k) = args.domains.iter().find(|k| !(1..=MAX_DOMAINS).contains(*k)) {
        return Err(CliError::Input(format!(
            "invalid value for `--domains`: got {k}; accepted: integers in [1, {MAX_DOMAINS}]"
        )));
    }
    let Some(&k) = args.domains.iter().filter(|&&k| k > 1).max() else { return Ok(()) };
    if !args.transport.contains(&Transport::Ipc) {
        return Err(CliError::Input(format!(
            "--domains {k} needs ipc among --transport: domains split the processes of an ipc run"
        )));
    }
    match args.robots.iter().find(|&&n| n < k) {
        Some(&n) => Err(CliError::Input(format!(
            "invalid value for `--domains`: got {k}; accepted: at most N = {n} of --robots (at most one domain per robot, and every size of the grid is split)"
        ))),
        None => Ok(()),
    }
}

fn scale_study(args: &ScaleArgs, g: Globals) -> Result<swarm_studies::scale::ScaleStudy, CliError> {
    super::refuse_stdout("--out", &args.out, "a folder (the study is many files)")?;
    if let Some(doc) = &args.doc {
        super::refuse_stdout("--doc", doc, "a file path (written with the study's other files)")?;
    }
    check_flags(args)?;
    use swarm_studies::scale::policy::{Policy, PolicyStudy};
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
        domains: {
            let mut d: Vec<u32> = args.domains.iter().copied().filter(|&k| k > 1).collect();
            d.sort_unstable();
            d.dedup();
            d
        },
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

/// Every scenario of the grid and of the trade-off study must be valid, and its robots
/// fit in its arena, before the first trial runs. A size past what a policy exchanges
/// (local: [`swarm_protocol::Radio::CAPACITY`]) is refused as `swarm run` refuses it, naming
/// the flag that set it.
fn check_scenarios(study: &swarm_studies::scale::ScaleStudy) -> Result<(), CliError> {
    let check = |flag: &str, s: &Scenario| -> Result<(), CliError> {
        let n = s.trial.robots;
        s.validate().map_err(|e| scenario_error(flag, s, e))?;
        swarm_world::World::new(s, 1).map_err(|e| CliError::Input(format!("N = {n}: {e}")))?;
        Ok(())
    };
    for &n in &study.robots {
        for p in &study.policies {
            check("--robots", &swarm_studies::scale::grid_scenario(study, n, p))?;
        }
    }
    if let Some(po) = &study.trade_off {
        let mut seen = std::collections::HashSet::new();
        for job in swarm_studies::scale::policy::jobs(po).iter().filter(|j| seen.insert(j.key.clone())) {
            check("--trade-off-robots", &job.scenario)?;
        }
    }
    Ok(())
}

/// A scenario of the study refused: its size as `swarm run` words it, naming `flag` (and
/// where the size is refused under a policy of `--exchange`, that it runs under each),
/// anything else with its `N`.
fn scenario_error(flag: &str, s: &Scenario, e: ConfigError) -> CliError {
    let n = s.trial.robots;
    if e.field != "trial.robots" {
        return CliError::Input(format!("N = {n}: {e}"));
    }
    let local = s.communication.exchange == Exchange::Local && n > swarm_protocol::Radio::CAPACITY;
    CliError::Input(format!(
        "invalid value for `trial.robots` ({flag}): got {}; accepted: {}{}",
        e.got,
        e.accepted,
        if local {
            "; every size runs under every policy of --exchange (default global,local): run the larger sizes with --exchange global"
        } else {
            ""
        }
    ))
}

/// `swarm scale`: the scaling study.
pub fn scale(args: &ScaleArgs, g: Globals) -> Result<(), CliError> {
    let study = scale_study(args, g)?;
    check_scenarios(&study)?;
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
