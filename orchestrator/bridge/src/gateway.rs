//! What both sides of a gateway share: the run as a gateway sees it, its Zenoh ends,
//! and its timings.

use std::time::Duration;

use swarm_orchestrator::ipc::domain::Split;
use swarm_orchestrator::ipc::services::run_config;
use swarm_orchestrator::ipc::IpcError;

use crate::link::{Receiver, Sender, Watch};
use crate::wire::Tally;

/// How long a gateway waits in one wait before it checks whether it must stop.
pub const SLICE: Duration = Duration::from_millis(10);

/// How long a gateway's Zenoh lease lasts: a gateway that goes silent (a lost host) is
/// noticed after it, within the default agent timeout of 2 s.
pub const LEASE: Duration = Duration::from_millis(1000);

/// What both sides of a gateway know: the run, its split, and this gateway's domain.
#[derive(Clone)]
pub struct Gateway {
    /// The domain's run id (its iceoryx2 prefix and root).
    pub run_id: String,
    /// The run's split (domain 0's run id, who is where, the world gateway's endpoint).
    pub split: Split,
    /// This gateway's domain.
    pub domain: u32,
    /// The robots of the run, N.
    pub n: usize,
    /// Boards carry windows (AAPD runs).
    pub windows: bool,
    /// The trial's ticks, T.
    pub ticks: u64,
}

impl Gateway {
    /// The domain's iceoryx2 configuration.
    pub fn cfg(&self) -> Result<iceoryx2::prelude::Config, IpcError> {
        run_config(&self.run_id)
    }
}

/// A gateway's Zenoh ends: a sender per domain it sends to (by domain; `None` where it
/// sends nothing), what it receives, and the watch on the other gateways' tokens.
pub struct Ends {
    /// By domain, where it sends to.
    pub senders: Vec<Option<Sender>>,
    /// What it receives.
    pub receiver: Receiver,
    /// The other gateways' tokens.
    pub watch: Watch,
}

/// What a gateway carried, and how it ended.
pub struct Carried {
    /// Sent, by kind.
    pub sent: Tally,
    /// Received, by kind.
    pub received: Tally,
    /// It lost its peer (the world's gateway: some domain's) during the run.
    pub lost: bool,
    /// The world's gateway: per tick and domain, from putting the observations on the
    /// link until the domain's last command of that tick came back (`None` elsewhere).
    pub round_trip: Option<swarm_orchestrator::ipc::figures::Latency>,
}
