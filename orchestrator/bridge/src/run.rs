//! The gateway process (`swarm __gateway D`, or `swarm gateway` by hand): its hand-off,
//! its Zenoh ends, the side it plays (the world's domain or another), and its report.

use std::time::Instant;

use swarm_orchestrator::ipc::control::{read_frame, write_frame, Handoff};
use swarm_orchestrator::ipc::figures::{GatewayReport, ProcessFigures};
use swarm_orchestrator::ipc::supervision::{start_up_deadlines, watch_stdin};
use swarm_orchestrator::ipc::IpcError;
use swarm_protocol::scenario::DetectorKind;

use crate::error::GatewayError;
use crate::gateway::{Ends, Gateway, LEASE, SLICE};
use crate::link::{Link, Liveness, Role, Sender, Watch};
use crate::wire::{down_key, token_key, up_key, up_keys};
use crate::{domain_gateway, world_gateway};

/// Entry point of `swarm __gateway DOMAIN`.
pub fn gateway_main(domain: u32) -> std::process::ExitCode {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    match main(domain) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: gateway of domain {domain}: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Runs the gateway of `domain`: hand-off from stdin, report to stdout.
pub fn main(domain: u32) -> Result<(), GatewayError> {
    let mut stdin = std::io::stdin();
    let h: Handoff =
        read_frame(&mut stdin).map_err(|e| IpcError::control_plane("reading the hand-off from stdin", e))?;
    let stop = watch_stdin(stdin);
    let Some(split) = h.split.clone() else {
        return Err(GatewayError::Usage("the hand-off is of a run in one domain: no gateway needed".into()));
    };
    if domain >= split.domains.count {
        return Err(GatewayError::Usage(format!(
            "domain {domain} is not of this run, which has domains 0-{}",
            split.domains.count - 1
        )));
    }
    let scenario = h.scenario()?;
    let g = Gateway {
        run_id: h.run_id.clone(),
        split,
        domain,
        n: scenario.trial.robots as usize,
        windows: scenario.detector.kind == DetectorKind::Aapd,
        ticks: scenario.ticks(),
    };
    let (link, ends) = open_ends(&g)?;
    let _token = link.token(&token_key(&g.split.run_id, domain))?;
    let (sent, received, lost) = match domain {
        0 => world_gateway::run(&g, ends, &stop)?,
        _ => domain_gateway::run(&g, ends, &stop)?,
    };
    let report = GatewayReport {
        domain,
        robots: g.split.domains.robots_in(domain).len() as u32,
        sent: sent.loads(),
        received: received.loads(),
        round_trip: None,
        lost,
        process: ProcessFigures::of_self(&format!("gateway-{domain}"), 0),
        ..GatewayReport::default()
    };
    drop(link);
    if stop.orphaned() {
        return Ok(());
    }
    write_frame(&mut std::io::stdout().lock(), &report)
        .map_err(|e| IpcError::control_plane("writing the report to stdout", e).into())
}

/// Opens the session of `g` and its ends: the world's listens on the run's endpoint and
/// sends to every domain; another connects there, sends up and waits until it sees the
/// world's gateway (whose subscriber is declared before its token).
fn open_ends(g: &Gateway) -> Result<(Link, Ends), GatewayError> {
    let run = &g.split.run_id;
    let role = match g.domain {
        0 => Role::Listen(vec![g.split.endpoint.clone()]),
        _ => Role::Connect(vec![g.split.endpoint.clone()]),
    };
    let link = Link::open(&role, LEASE)?;
    let watch = link.watch(&format!("swarm/{run}/gateway/*"))?;
    let ends = match g.domain {
        0 => Ends {
            senders: (0..g.split.domains.count)
                .map(|d| (d > 0).then(|| link.sender(&down_key(run, d))).transpose())
                .collect::<Result<_, _>>()?,
            receiver: link.receiver(&up_keys(run))?,
            watch,
        },
        d => {
            let receiver = link.receiver(&down_key(run, d))?;
            let mut senders: Vec<Option<Sender>> = (0..g.split.domains.count).map(|_| None).collect();
            senders[0] = Some(link.sender(&up_key(run, d))?);
            await_world_gateway(g, &watch)?;
            Ends { senders, receiver, watch }
        }
    };
    Ok((link, ends))
}

/// Waits until the world's gateway's token is seen, within the start-up deadline.
fn await_world_gateway(g: &Gateway, watch: &Watch) -> Result<(), GatewayError> {
    let (_, timeout) = start_up_deadlines(g.n);
    let world = token_key(&g.split.run_id, 0);
    let deadline = Instant::now() + timeout;
    while Instant::now() < deadline {
        if let Some(Liveness::Alive(k)) = watch.next_timeout(SLICE * 10) {
            if k == world {
                return Ok(());
            }
        }
    }
    Err(GatewayError::Unreachable(format!(
        "the world's gateway at {} did not appear within {:.0} s: is it running, and is the port reachable from here?",
        g.split.endpoint,
        timeout.as_secs_f64()
    )))
}
