//! Domains: a run's processes split over several iceoryx2 shared-memory domains (one
//! host each in production), each with its own prefix and root, joined only by the
//! gateways of `swarm-bridge`.
//!
//! Domain 0 holds the world (and the run's own id); domain `d` holds the agents of the
//! robots assigned to it. Within a domain nothing changes: an agent opens the same
//! services under the same names, created there by its domain's gateway.
//!
//! ```
//! use swarm_orchestrator::ipc::domain::Domains;
//! let d = Domains::round_robin(5, 2);
//! assert_eq!(d.robots_in(1), vec![1, 3]);
//! assert_eq!(Domains::run_id_of("ab12", 0), "ab12");
//! assert_eq!(Domains::run_id_of("ab12", 1), "ab12d1");
//! let r = Domains::from_ranges(6, &[(0, 3), (4, 5)]).unwrap();
//! assert_eq!((r.count, r.of(3), r.of(4)), (2, 0, 1));
//! ```

use serde::{Deserialize, Serialize};
use swarm_protocol::RobotId;

/// How many domains a run spans at most (one gateway process and one Zenoh peer each).
pub const MAX_DOMAINS: u32 = 16;

/// The domain of every robot of a run.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Domains {
    /// How many domains (at least 2 for a split run).
    pub count: u32,
    /// The domain of each robot, by robot id.
    pub of_robot: Vec<u32>,
}

impl Domains {
    /// Robot `i` in domain `i mod k`.
    pub fn round_robin(n: usize, k: u32) -> Self {
        Self { count: k.max(1), of_robot: (0..n as u32).map(|i| i % k.max(1)).collect() }
    }

    /// Domain `d` holds robots `ranges[d].0 ..= ranges[d].1`; the ranges must cover
    /// `0..n` in order, without gaps or overlaps. The error says what is wrong.
    pub fn from_ranges(n: usize, ranges: &[(u32, u32)]) -> Result<Self, String> {
        let mut of_robot = Vec::with_capacity(n);
        for (d, &(lo, hi)) in ranges.iter().enumerate() {
            if lo != of_robot.len() as u32 || hi < lo {
                return Err(format!(
                    "range {} ({lo}-{hi}) must start at robot {} and not end before it starts",
                    d + 1,
                    of_robot.len()
                ));
            }
            of_robot.extend((lo..=hi).map(|_| d as u32));
        }
        if of_robot.len() != n {
            return Err(format!(
                "the ranges cover robots 0-{}, the trial has 0-{}",
                of_robot.len() as i64 - 1,
                n.saturating_sub(1)
            ));
        }
        Ok(Self { count: ranges.len() as u32, of_robot })
    }

    /// The domain of `robot`.
    pub fn of(&self, robot: RobotId) -> u32 {
        self.of_robot[robot as usize]
    }

    /// The robots of domain `d`, in id order.
    pub fn robots_in(&self, d: u32) -> Vec<RobotId> {
        (0..self.of_robot.len() as RobotId).filter(|&r| self.of(r) == d).collect()
    }

    /// The run id of domain `d` of run `run_id` (the run's own for domain 0): its
    /// iceoryx2 prefix and root, so nothing is shared between domains.
    pub fn run_id_of(run_id: &str, d: u32) -> String {
        match d {
            0 => run_id.to_string(),
            d => format!("{run_id}d{d}"),
        }
    }
}

/// What every process of a split run knows of the split: the domains and where the
/// world's gateway listens.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Split {
    /// The run's id (domain 0's).
    pub run_id: String,
    /// Who is where.
    pub domains: Domains,
    /// The Zenoh endpoint the world's gateway listens on, e.g. `tcp/127.0.0.1:7447`.
    pub endpoint: String,
    /// The domains on other hosts: their gateways are started there by hand (`swarm
    /// gateway --connect`), and start their agents.
    pub remote: Vec<u32>,
}

impl Split {
    /// The split of run `run_id` over `domains`, if it has more than one domain: the
    /// world's gateway listening on `listen` (by default a free loopback port), and the
    /// `remote` domains' gateways started by hand on other hosts, the others' here.
    pub fn of_run(
        run_id: &str,
        domains: Option<&Domains>,
        listen: Option<&str>,
        remote: &[u32],
    ) -> std::io::Result<Option<Split>> {
        let Some(domains) = domains.filter(|d| d.count > 1) else { return Ok(None) };
        let endpoint = match listen {
            Some(e) => e.to_string(),
            None => format!("tcp/127.0.0.1:{}", free_loopback_port()?),
        };
        Ok(Some(Split { run_id: run_id.into(), domains: domains.clone(), endpoint, remote: remote.to_vec() }))
    }

    /// Whether the domain of run id `domain_run_id` is on this host.
    pub fn is_here(&self, domain_run_id: &str) -> bool {
        !self.remote.iter().any(|&d| Domains::run_id_of(&self.run_id, d) == domain_run_id)
    }

    /// How long the world waits for the hellos of a run with domains on other hosts:
    /// their gateways are started by hand.
    pub const REMOTE_WAIT: std::time::Duration = std::time::Duration::from_secs(600);
}

/// The node the world's gateway holds in domain 0 for domain `d` while its gateway is
/// connected: the world reads its robots there as alive, and as lost once it is gone.
pub fn domain_node(d: u32) -> String {
    format!("domain-{d}")
}

/// A free TCP port on 127.0.0.1, for the world's gateway of a run on one machine to
/// listen on (bound and released: another program could take it in between, and the
/// gateway's listen then fails loudly).
pub fn free_loopback_port() -> std::io::Result<u16> {
    Ok(std::net::TcpListener::bind(("127.0.0.1", 0))?.local_addr()?.port())
}
