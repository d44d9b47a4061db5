//! What the gateways of a split run carry, predicted from the tick protocol, the split
//! and the world's radios, for a run in which no agent dies and no detector is reset:
//! the figures a measured run's [`GatewayReport`]s must equal.
//!
//! Per tick `t` of `T`, the world's gateway sends each other domain's robots their
//! observation, that domain its [`Frame::Exports`], and the boards of `t - 1` of its own
//! robots that domain heard; each domain's gateway sends its robots' commands (and the
//! hello before tick 0) and their boards that some robot of another domain heard, which
//! the world's gateway passes on to every third domain that heard them. The boards of
//! the last tick are never read, so never sent. A board carries a window at the ticks the
//! detectors send theirs ([`window_ticks`]).
//!
//! [`GatewayReport`]: swarm_orchestrator::ipc::figures::GatewayReport

use swarm_orchestrator::ipc::domain::Domains;
use swarm_orchestrator::ipc::figures::BridgeLoad;
use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Radio, RobotId, Scenario};

use crate::route::Routes;
use crate::wire::{frame_sizes, KINDS};

/// The ticks at which every agent sends its window `W_j`: `t` with `(t + 1) % U == 0`
/// and a full window (`t + 1 >= |W|`); none without the AAPD detector.
pub fn window_ticks(s: &Scenario) -> Vec<u64> {
    if s.detector.kind != DetectorKind::Aapd {
        return Vec::new();
    }
    let u = s.ticks_in(s.detector.update_every_s).max(1);
    let w = s.detector.window_len as u64;
    (0..s.ticks()).filter(|t| (t + 1) % u == 0 && t + 1 >= w).collect()
}

/// Frames by kind ([`KINDS`] order), summed over every gateway's sending side.
pub type Frames = [u64; 6];

/// The frames the gateways of a run of `s` split as `domains` send, summed over the
/// gateways; `radios(t)` gives every robot's radio of tick `t` (its observation's).
///
/// ```
/// use swarm_bridge::model::bridged;
/// use swarm_orchestrator::ipc::domain::Domains;
/// use swarm_protocol::{Radio, Scenario};
/// let mut s = Scenario::default();
/// s.trial.robots = 4;
/// s.trial.duration_s = 1.0; // 6 ticks
/// let all = Radio { everyone: 1, ..Radio::default() };
/// let f = bridged(&s, &Domains::round_robin(4, 2), |_| vec![all; 4]);
/// // 2 remote robots: observations 2 x 6, commands 2 x 7, stops 2, exports 6;
/// // boards of ticks 0-4: 2 each way per tick
/// assert_eq!(f, [12, 14, 20, 0, 2, 6]);
/// ```
pub fn bridged(s: &Scenario, domains: &Domains, mut radios: impl FnMut(u64) -> Vec<Radio>) -> Frames {
    let t_all = s.ticks();
    let k = domains.count;
    let remote = domains.of_robot.iter().filter(|&&d| d != 0).count() as u64;
    let windows = window_ticks(s);
    let mut f: Frames = [remote * t_all, remote * (t_all + 1), 0, 0, remote, (k as u64 - 1) * t_all];
    let mut routes = Routes::new(domains);
    for t in 0..t_all.saturating_sub(1) {
        routes.clear();
        for (r, radio) in radios(t).iter().enumerate() {
            routes.heard_by(r as RobotId, radio);
        }
        let kind = if windows.binary_search(&t).is_ok() { 3 } else { 2 };
        for j in 0..domains.of_robot.len() as RobotId {
            f[kind] += crossings(&routes, domains, j);
        }
    }
    f
}

/// The board frames robot `j`'s board of one tick makes: one to each other domain that
/// heard it from the world's domain; from another domain, one up to the world's gateway
/// if anyone outside heard it, and one on to each third domain that did.
fn crossings(routes: &Routes, domains: &Domains, j: RobotId) -> u64 {
    let home = domains.of(j);
    let heard_by = (0..domains.count).filter(|&e| e != home && routes.needs(e, j));
    match home {
        0 => heard_by.count() as u64,
        _ => {
            let third = heard_by.clone().filter(|&e| e != 0).count() as u64;
            u64::from(heard_by.count() > 0) + third
        }
    }
}

/// `frames` as loads with their bytes (every frame of a kind has one size).
pub fn loads(frames: &Frames) -> Vec<BridgeLoad> {
    let sizes = frame_sizes();
    (0..KINDS.len())
        .map(|k| BridgeLoad { kind: KINDS[k].into(), messages: frames[k], bytes: frames[k] * sizes[k] })
        .collect()
}

/// What the gateways of a measured run sent, summed, by kind.
pub fn measured(reports: &[swarm_orchestrator::ipc::figures::GatewayReport]) -> Frames {
    let mut f = [0; 6];
    for r in reports {
        for l in &r.sent {
            if let Some(k) = KINDS.iter().position(|&n| n == l.kind) {
                f[k] += l.messages;
            }
        }
    }
    f
}
