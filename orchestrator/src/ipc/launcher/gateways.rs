//! The launcher's side of a run split over domains: each domain's gateway process
//! (`__gateway D`), its failure, and the gateways' end.

use std::io::{Read, Write};
use std::time::{Duration, Instant};

use super::super::children::{Exit, Proc};
use super::super::control::{read_frame, STOP_BYTE};
use super::super::entry::GATEWAY_ARG;
use super::super::error::IpcError;
use super::super::figures::GatewayReport;
use super::Supervisor;

impl Supervisor<'_> {
    /// The hand-off of robot `robot`'s agent: its domain's.
    pub(super) fn handoff_of(&self, robot: usize) -> &super::Handoff {
        match &self.handoffs[0].split {
            Some(s) => &self.handoffs[s.domains.of(robot as u32) as usize],
            None => &self.handoffs[0],
        }
    }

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
