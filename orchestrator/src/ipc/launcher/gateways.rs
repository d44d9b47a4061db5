//! The launcher's side of a run split over domains: the hand-off of each domain, its
//! gateway process (`__gateway D`), and the gateways' end.

use std::io::{Read, Write};
use std::time::{Duration, Instant};

use super::super::children::{Exit, Proc};
use super::super::control::{read_frame, Handoff, STOP_BYTE};
use super::super::domain::{Domains, GatewayReport, Split};
use super::super::error::IpcError;
use super::Supervisor;

/// The argument, followed by the domain, that makes a process a gateway of a split run.
pub const GATEWAY_ARG: &str = "__gateway";

/// The hand-off of every domain of a run: the run's own, with each domain's run id
/// (its iceoryx2 prefix and root). One domain: just the run's.
pub(super) fn domain_handoffs(handoff: &Handoff) -> Vec<Handoff> {
    let Some(split) = &handoff.split else { return vec![handoff.clone()] };
    (0..split.domains.count)
        .map(|d| Handoff { run_id: Domains::run_id_of(&split.run_id, d), ..handoff.clone() })
        .collect()
}

/// A run's split, if `domains` asks for more than one domain: every domain's gateway on
/// this machine, the world's listening on a free loopback port.
pub(super) fn split_of(run_id: &str, domains: Option<&Domains>) -> Result<Option<Split>, IpcError> {
    let Some(domains) = domains.filter(|d| d.count > 1) else { return Ok(None) };
    let port = super::super::domain::free_loopback_port()
        .map_err(|e| IpcError::control_plane("finding a free loopback port for the gateways", e))?;
    Ok(Some(Split {
        run_id: run_id.into(),
        domains: domains.clone(),
        endpoint: format!("tcp/127.0.0.1:{port}"),
    }))
}

impl Supervisor<'_> {
    /// Starts the gateway of every domain, the world's first.
    pub(super) fn start_gateways(&mut self, exe: &std::path::Path) -> Result<(), IpcError> {
        for (d, h) in self.handoffs.iter().enumerate().filter(|_| self.handoffs.len() > 1) {
            let g = Proc::spawn(exe, &[GATEWAY_ARG.into(), d.to_string()], h)?;
            self.gateways.push(g);
        }
        Ok(())
    }

    /// The first gateway that failed (an error exit or a crash). One killed from outside
    /// is its domain's loss, which the world records.
    pub(super) fn check_gateways(&mut self) -> Result<(), IpcError> {
        for (d, g) in self.gateways.iter_mut().enumerate() {
            g.poll();
            if let Exit::Failed(how) = g.exit() {
                return Err(IpcError::GatewayFailed {
                    run_id: self.run_id.into(),
                    domain: d as u32,
                    how: how.into(),
                    cleanup: Default::default(),
                });
            }
        }
        Ok(())
    }

    /// After the agents: asks every gateway to report, waits briefly, kills the rest,
    /// and returns the reports (a killed gateway has none).
    pub(super) fn finish_gateways(&mut self) -> Vec<GatewayReport> {
        for g in self.gateways.iter_mut() {
            if let Some(s) = g.stdin.as_mut() {
                let _ = s.write_all(&[STOP_BYTE]).and_then(|_| s.flush());
            }
        }
        let deadline = Instant::now() + Duration::from_millis(2000);
        while self.gateways.iter_mut().any(|g| !g.poll()) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        Proc::kill_all(self.gateways.iter_mut());
        let mut reports = Vec::new();
        for g in self.gateways.iter_mut() {
            g.stdin = None;
            let mut bytes = Vec::new();
            if let Some(mut out) = g.child.stdout.take() {
                let _ = out.read_to_end(&mut bytes);
            }
            if g.exit() == Exit::Clean {
                if let Ok(r) = read_frame::<GatewayReport>(&mut bytes.as_slice()) {
                    reports.push(r);
                }
            }
        }
        reports
    }
}
