//! The in-process transport: the same world and agent state machines as the
//! multi-process runtime, called in one thread in the tick protocol's order.

use swarm_agent::Agent;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Scenario};
use swarm_world::{World, WorldError};

/// Runs a whole trial in this thread and returns the world at its end.
///
/// One tick: every agent, in robot-id order, reads its observation of `t` and the
/// beacons (and behavioural windows) of `t - 1`, and answers with its command, beacon
/// and, when due, window of `t`; the world then applies all commands and steps.
/// `on_tick` sees the world and the agents after every step.
pub fn run(
    scenario: &Scenario,
    seed: u64,
    mut on_tick: impl FnMut(&World, &[Agent]),
) -> Result<World, WorldError> {
    let mut world = World::new(scenario, seed)?;
    let n = scenario.trial.robots;
    let mut agents: Vec<Agent> = (0..n).map(|id| Agent::new(id, scenario, seed)).collect();
    let mut beacons_prev: Vec<Beacon> = Vec::with_capacity(n as usize);
    let mut beacons_next: Vec<Beacon> = Vec::with_capacity(n as usize);
    let mut windows_prev: Vec<BehaviouralWindow> = Vec::new();
    let mut windows_next: Vec<BehaviouralWindow> = Vec::new();
    let mut commands: Vec<Command> = Vec::with_capacity(n as usize);
    for _ in 0..scenario.ticks() {
        commands.clear();
        beacons_next.clear();
        windows_next.clear();
        for (agent, obs) in agents.iter_mut().zip(world.observations()) {
            let out = agent.step(obs, &beacons_prev, &windows_prev);
            commands.push(out.command);
            beacons_next.push(out.beacon);
            if out.publishes_window {
                windows_next.extend(agent.window().copied());
            }
        }
        std::mem::swap(&mut beacons_prev, &mut beacons_next);
        std::mem::swap(&mut windows_prev, &mut windows_next);
        world.step(&commands);
        on_tick(&world, &agents);
    }
    Ok(world)
}
