//! The `communication` section of an ipc run's results, put together from the world's
//! and the agents' reports.

use swarm_protocol::radio::Deliveries;

use super::board::PeerRejections;
use super::figures::{AgentReport, Communication, ProcessFigures, ServiceLoad, Wakeups, WorldReport};
use super::names;
use crate::transport::Transport;

/// What each service carried: per robot the observations (and their wake-ups) and the
/// commands on its channel, per kind the beacons and windows written on the peer boards, and the
/// world's wake-ups.
fn service_loads(n: usize, w: &WorldReport, agents: &[AgentReport]) -> Vec<ServiceLoad> {
    use std::mem::size_of;
    use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation};
    let mut services = Vec::with_capacity(2 * n + 3);
    for robot in 0..n {
        let name = names::observation_service(robot as u32);
        let sent = w.observations_sent[robot];
        services.push(ServiceLoad {
            service: name.clone(),
            pattern: names::CHANNEL_PATTERN.into(),
            messages: sent,
            bytes: sent * size_of::<Observation>() as u64,
        });
        // writing an observation rings its agent's doorbell once
        services.push(ServiceLoad {
            service: name,
            pattern: names::DOORBELL_PATTERN.into(),
            messages: sent,
            bytes: 0,
        });
    }
    for a in agents {
        services.push(ServiceLoad {
            service: names::command_service(a.robot),
            pattern: names::CHANNEL_PATTERN.into(),
            messages: a.commands_sent,
            bytes: a.commands_sent * size_of::<Command>() as u64,
        });
    }
    // every robot's board carries both kinds: one row per kind, over all boards
    let kinds = [
        (names::BEACON_KIND, agents.iter().map(|a| a.beacons_sent).sum::<u64>(), size_of::<Beacon>()),
        (names::WINDOW_KIND, agents.iter().map(|a| a.windows_sent).sum(), size_of::<BehaviouralWindow>()),
    ];
    for (kind, messages, size) in kinds.into_iter().filter(|k| k.1 > 0) {
        services.push(ServiceLoad {
            service: names::peer_board_load(kind),
            pattern: names::BOARD_PATTERN.into(),
            messages,
            bytes: messages * size as u64,
        });
    }
    services.push(ServiceLoad {
        service: names::COMMAND_EVENT.into(),
        pattern: names::DOORBELL_PATTERN.into(),
        messages: agents.iter().map(|a| a.command_notifies).sum(),
        bytes: 0,
    });
    services
}

/// The `communication` section of run `run_id` of `n` robots from the reports of the
/// world and of the agents that reported.
pub fn communication(
    run_id: &str,
    n: usize,
    w: &WorldReport,
    agents: &[AgentReport],
    dt: f64,
) -> Communication {
    let services = service_loads(n, w, agents);
    let mut rejected = PeerRejections::default();
    agents.iter().for_each(|a| {
        rejected.add(&a.beacons_rejected);
        rejected.add(&a.windows_rejected);
    });
    let agent_wakeups: u64 = agents.iter().map(|a| a.process.wakeups).sum();
    let mut processes = vec![ProcessFigures::of_self("orchestrator", 0), w.process.clone()];
    processes.extend(agents.iter().map(|a| a.process.clone()));
    Communication {
        transport: Transport::Ipc,
        run_id: run_id.into(),
        interrupted: w.interrupted,
        ticks: w.ticks,
        wall_s: w.wall_s,
        real_time_factor: if w.wall_s > 0.0 { w.ticks as f64 * dt / w.wall_s } else { 0.0 },
        tick_latency: w.latency,
        wakeups: Wakeups {
            world: w.process.wakeups,
            agents: agent_wakeups,
            per_tick: (w.process.wakeups + agent_wakeups) as f64 / w.ticks.max(1) as f64,
        },
        services,
        processes,
        deaths: w.deaths.clone(),
        rejected_peer_messages: rejected,
        commands_from_dead_agents: w.commands_from_dead,
        delivered: agents.iter().fold(Deliveries::default(), |mut d, a| {
            d.add(&a.delivered);
            d
        }),
        shared_memory: w.shared_memory,
        stop_notifications: w.stop_notifies,
        board_opens: agents.iter().map(|a| a.board_opens).sum(),
        board_opens_at_start_up: agents.iter().map(|a| a.board_opens_at_start_up).sum(),
        gateways: Vec::new(),
    }
}
