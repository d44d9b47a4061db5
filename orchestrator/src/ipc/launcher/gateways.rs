//! The launcher's side of a run split over domains: each domain's gateway process
//! (`__gateway D`), its failure, and the gateways' end.

use std::io::Write;
use std::time::{Duration, Instant};

use super::super::children::{Exit, Proc};
use super::super::control::STOP_BYTE;
use super::super::entry::GATEWAY_ARG;
use super::super::error::IpcError;
use super::super::figures::GatewayReport;
use super::Supervisor;

impl Supervisor<'_> {
    /// The hand-off of robot `robot`'s agent, its domain's; `None` if its domain is on
    /// another host (its gateway there starts it).
    pub(super) fn handoff_of(&self, robot: usize) -> Option<&super::Handoff> {
        match &self.handoffs[0].split {
            Some(s) => {
                Some(&self.handoffs[s.domains.of(robot as u32) as usize]).filter(|h| s.is_here(&h.run_id))
            }
            None => Some(&self.handoffs[0]),
        }
    }

    /// Starts the gateway of every domain, the world's first.
    pub(super) fn start_gateways(&mut self, exe: &std::path::Path) -> Result<(), IpcError> {
        let Some(split) = &self.handoffs[0].split else { return Ok(()) };
        for (d, h) in self.handoffs.iter().enumerate().filter(|(_, h)| split.is_here(&h.run_id)) {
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
        // the world's gateway waits up to 3 s for the reports of other hosts' domains
        let deadline = Instant::now() + Duration::from_millis(4000);
        while self.gateways.iter_mut().any(|g| !g.poll()) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        Proc::kill_all(self.gateways.iter_mut());
        self.gateways.iter_mut().filter_map(Proc::report).collect()
    }
}
