//! A domain on another host: its gateway is started there by hand (`swarm gateway
//! --connect ENDPOINT --domain D`), joins the run the world's gateway offers, starts
//! its domain's agents, bridges, and sends the agents' reports back at the end.
//!
//! The world's side is [`crate::offer`].

use std::time::{Duration, Instant};

use swarm_orchestrator::ipc::children::Proc;
use swarm_orchestrator::ipc::control::{read_frame, Handoff};
use swarm_orchestrator::ipc::entry::AGENT_ARG;
use swarm_orchestrator::ipc::figures::GatewayReport;
use swarm_orchestrator::ipc::first_heard::first_heard;
use swarm_orchestrator::ipc::launcher::{prepare, raise_fd_limit};
use swarm_orchestrator::ipc::services::clean_up_reaped_run;
use swarm_orchestrator::ipc::supervision::StopFlags;
use swarm_orchestrator::ipc::IpcError;

use crate::error::GatewayError;
use crate::gateway::LEASE;
use crate::link::{Link, Role};
use crate::run::{bridge, gateway_of};
use crate::wire::{framed, handoff_key, join_key, reports_key};

/// `swarm gateway --connect ENDPOINT --domain D`: joins the run the world's gateway at
/// `endpoint` offers as domain `domain`, waiting up to `wait` for it; runs the domain's
/// agents (the executable `exe`) and bridges until the run ends; returns its report.
pub fn join_and_serve(
    endpoint: &str,
    domain: u32,
    wait: Duration,
    exe: &std::path::Path,
    stop: &StopFlags,
) -> Result<GatewayReport, GatewayError> {
    let link = Link::open(&Role::Connect(vec![endpoint.to_string()]), LEASE)?;
    let h = await_handoff(&link, endpoint, domain, wait, stop)?;
    let g = gateway_of(&h, domain)?;
    if g.split.is_here(&h.run_id) {
        return Err(GatewayError::Usage(format!(
            "domain {domain} of the run at {endpoint} is not one to be started by hand (its `--remote-domains`)"
        )));
    }
    raise_fd_limit();
    prepare(&h.run_id)?;
    let out = serve(&g, &link, &h, exe, stop);
    let left = clean_up_reaped_run(&h.run_id);
    let mut report = out?;
    if !left.is_empty() {
        return Err(
            IpcError::LeftBehind { run_id: h.run_id.clone(), files: left, failure: String::new() }.into()
        );
    }
    let _ = link.sender(&reports_key(&g.split.run_id, domain))?.send(&framed(&report)?);
    report.agents.clear();
    Ok(report)
}

fn await_handoff(
    link: &Link,
    endpoint: &str,
    domain: u32,
    wait: Duration,
    stop: &StopFlags,
) -> Result<Handoff, GatewayError> {
    let offers = link.receiver(&handoff_key(domain))?;
    let _asking = link.token(&join_key(domain))?;
    let deadline = Instant::now() + wait;
    while Instant::now() < deadline && !stop.stop() {
        if let Some(bytes) = offers.recv_timeout(Duration::from_millis(100))? {
            return read_frame(&mut bytes.as_slice()).map_err(|e| GatewayError::Wire(e.to_string()));
        }
    }
    Err(GatewayError::Unreachable(format!(
        "no run was offered at {endpoint} for domain {domain} within {:.0} s: start `swarm run --domains K \
         --remote-domains {domain} --listen ENDPOINT` on the world's host, and check that this host reaches \
         ENDPOINT",
        wait.as_secs_f64()
    )))
}

/// Starts the domain's agents, bridges while they run, and gathers their reports.
fn serve(
    g: &crate::gateway::Gateway,
    link: &Link,
    h: &Handoff,
    exe: &std::path::Path,
    stop: &StopFlags,
) -> Result<GatewayReport, GatewayError> {
    let robots = g.split.domains.robots_in(g.domain);
    let heard = first_heard(&h.scenario()?, h.seed);
    let mut agents = Vec::with_capacity(robots.len());
    std::thread::scope(|scope| {
        let bridging = scope.spawn(|| bridge(g, link, stop));
        let started = robots.iter().try_for_each(|r| {
            let h = h.for_agent(&heard, *r as usize);
            agents.push(Proc::spawn(exe, &[AGENT_ARG.into(), r.to_string()], &h)?);
            Ok::<(), IpcError>(())
        });
        // the agents end when the world asks them to (or when the bridge ends and they
        // see their stdin close)
        while started.is_ok()
            && !stop.stop()
            && agents.iter_mut().any(|a| !a.poll())
            && !bridging.is_finished()
        {
            std::thread::sleep(Duration::from_millis(20));
        }
        let deadline = Instant::now() + Duration::from_millis(1500);
        while agents.iter_mut().any(|a| !a.poll()) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        stop.request_stop();
        Proc::kill_all(agents.iter_mut());
        let mut report = bridging.join().map_err(|_| GatewayError::Usage("the bridge panicked".into()))??;
        started?;
        report.agents = agents.iter_mut().filter_map(Proc::report).collect();
        Ok(report)
    })
}
