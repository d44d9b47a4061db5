//! `swarm gateway`: runs one domain of a swarm whose world is on another host.

use std::time::Duration;

use swarm_orchestrator::ipc::supervision::StopFlags;

use crate::args::GatewayArgs;
use crate::error::CliError;

/// `swarm gateway --connect ENDPOINT --domain D`.
pub fn gateway(args: &GatewayArgs, quiet: bool) -> Result<(), CliError> {
    let exe = std::env::current_exe().map_err(|e| CliError::Run(format!("finding this executable: {e}")))?;
    let stop = StopFlags::default();
    let interrupted = swarm_orchestrator::ipc::launcher::stop_on_ctrl_c(&stop);
    if !quiet {
        eprintln!("gateway: waiting at {} for a run to hand over domain {}", args.connect, args.domain);
    }
    let wait = Duration::from_secs_f64(args.wait);
    let report = swarm_bridge::remote::join_and_serve(&args.connect, args.domain, wait, &exe, &stop)
        .map_err(|e| match e {
            swarm_bridge::GatewayError::Usage(m) => CliError::Input(m),
            e => CliError::Run(format!("gateway of domain {}: {e}", args.domain)),
        })?;
    if interrupted() {
        return Err(CliError::InterruptedEarly(format!("gateway of domain {}: interrupted", args.domain)));
    }
    let bridged = |l: &[swarm_orchestrator::ipc::figures::BridgeLoad]| -> (u64, u64) {
        l.iter().fold((0, 0), |a, x| (a.0 + x.messages, a.1 + x.bytes))
    };
    let (sm, sb) = bridged(&report.sent);
    let (rm, rb) = bridged(&report.received);
    println!(
        "gateway of domain {}: {} robots; sent {sm} messages ({:.1} MB), received {rm} ({:.1} MB)",
        report.domain,
        report.robots,
        sb as f64 / 1e6,
        rb as f64 / 1e6,
    );
    if report.lost {
        return Err(CliError::Run(format!(
            "the world's gateway at {} was lost during the run (the link dropped, or its host or process \
             died): the world records this domain's robots as \"domain lost\"",
            args.connect
        )));
    }
    Ok(())
}
