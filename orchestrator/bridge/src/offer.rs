//! The world's side of domains on other hosts: it hands each joining domain its
//! hand-off (on `swarm/handoff/D`, once the joiner's token `swarm/join/D` appears: the
//! joiner declares its receiver before it) and collects the reports of every domain on
//! another host (see [`crate::remote`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use swarm_orchestrator::ipc::control::{read_frame, Handoff};
use swarm_orchestrator::ipc::domain::Domains;
use swarm_orchestrator::ipc::figures::GatewayReport;

use crate::error::GatewayError;
use crate::link::{Link, Liveness, Receiver, Sender};
use crate::wire::{framed, handoff_key, join_key};

/// The world's gateway's offer of a run to the domains on other hosts.
pub struct Offer {
    quit: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    reports: Receiver,
    remote: Vec<u32>,
}

impl Offer {
    /// Starts handing off run `h`'s remote domains as their gateways join.
    pub fn start(link: &Link, h: &Handoff) -> Result<Self, GatewayError> {
        let split = h.split.clone().ok_or_else(|| GatewayError::Usage("no split".into()))?;
        let reports = link.receiver(&format!("swarm/{}/reports/*", split.run_id))?;
        let watch = link.watch("swarm/join/*")?;
        let mut offers: Vec<(u32, Sender, Vec<u8>)> = Vec::new();
        for &d in &split.remote {
            let hd = Handoff { run_id: Domains::run_id_of(&split.run_id, d), ..h.clone() };
            offers.push((d, link.sender(&handoff_key(d))?, framed(&hd)?));
        }
        let quit = Arc::new(AtomicBool::new(false));
        let q = quit.clone();
        let thread = std::thread::spawn(move || {
            while !q.load(Ordering::SeqCst) {
                let Some(Liveness::Alive(key)) = watch.next_timeout(Duration::from_millis(50)) else {
                    continue;
                };
                for (d, sender, bytes) in &offers {
                    if key == join_key(*d) {
                        let _ = sender.send(bytes);
                    }
                }
            }
        });
        Ok(Self { quit, thread: Some(thread), reports, remote: split.remote })
    }

    /// The reports of the remote domains' gateways (with their agents'), waiting up to
    /// `wait` for them all.
    pub fn reports(mut self, wait: Duration) -> Vec<GatewayReport> {
        self.quit.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        let deadline = Instant::now() + wait;
        let mut out: Vec<GatewayReport> = Vec::new();
        while out.len() < self.remote.len() && Instant::now() < deadline {
            if let Ok(Some(bytes)) = self.reports.recv_timeout(Duration::from_millis(50)) {
                if let Ok(r) = read_frame::<GatewayReport>(&mut bytes.as_slice()) {
                    out.push(r);
                }
            }
        }
        out
    }
}
