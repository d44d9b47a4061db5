//! The gateway process (`swarm __gateway D`, or `swarm gateway` by hand): its hand-off,
//! its Zenoh ends, the side it plays (the world's domain or another), and its report.

use std::time::Instant;

use swarm_orchestrator::ipc::control::{read_frame, write_frame, Handoff};
use swarm_orchestrator::ipc::figures::{GatewayReport, ProcessFigures};
use swarm_orchestrator::ipc::supervision::{start_up_deadlines, watch_stdin, StopFlags};
use swarm_orchestrator::ipc::IpcError;
use swarm_protocol::scenario::DetectorKind;

use crate::error::GatewayError;
use crate::gateway::{Carried, Ends, Gateway, LEASE, SLICE};
use crate::link::{Link, Liveness, Role, Sender, Watch};
use crate::offer::Offer;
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
    let g = gateway_of(&h, domain)?;
    let link = open_link(&g)?;
    let offer = match domain {
        0 if !g.split.remote.is_empty() => Some(Offer::start(&link, &h)?),
        _ => None,
    };
    let mut report = bridge(&g, &link, &stop)?;
    if let Some(o) = offer {
        report.remote = o.reports(std::time::Duration::from_secs(3));
    }
    drop(link);
    if stop.orphaned() {
        return Ok(());
    }
    write_frame(&mut std::io::stdout().lock(), &report)
        .map_err(|e| IpcError::control_plane("writing the report to stdout", e).into())
}

/// The gateway of `domain` of the run `h` hands off, checked.
pub fn gateway_of(h: &Handoff, domain: u32) -> Result<Gateway, GatewayError> {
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
    Ok(Gateway {
        run_id: h.run_id.clone(),
        split,
        domain,
        n: scenario.trial.robots as usize,
        windows: scenario.detector.kind == DetectorKind::Aapd,
        ticks: scenario.ticks(),
    })
}

/// Bridges `g`'s domain over `link` until `stop` (or its peer is lost): its report.
pub fn bridge(g: &Gateway, link: &Link, stop: &StopFlags) -> Result<GatewayReport, GatewayError> {
    let ends = ends_of(g, link)?;
    let _token = link.token(&token_key(&g.split.run_id, g.domain))?;
    let Carried { sent, received, lost, round_trip } = match g.domain {
        0 => world_gateway::run(g, ends, stop)?,
        _ => domain_gateway::run(g, ends, stop)?,
    };
    Ok(GatewayReport {
        domain: g.domain,
        robots: g.split.domains.robots_in(g.domain).len() as u32,
        sent: sent.loads(),
        received: received.loads(),
        round_trip,
        lost,
        process: ProcessFigures::of_self(&format!("gateway-{}", g.domain), 0),
        ..GatewayReport::default()
    })
}

/// The session of `g`: the world's gateway listens on the run's endpoint, another
/// connects there.
fn open_link(g: &Gateway) -> Result<Link, GatewayError> {
    let role = match g.domain {
        0 => Role::Listen(vec![g.split.endpoint.clone()]),
        _ => Role::Connect(vec![g.split.endpoint.clone()]),
    };
    Ok(Link::open(&role, LEASE)?)
}

/// The ends of `g` on `link`: the world's gateway sends to every domain; another sends
/// up and waits until it sees the world's gateway (whose subscriber is declared before
/// its token).
fn ends_of(g: &Gateway, link: &Link) -> Result<Ends, GatewayError> {
    let run = &g.split.run_id;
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
    Ok(ends)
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
