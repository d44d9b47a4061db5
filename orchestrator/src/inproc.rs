//! The in-process transport: the same world and agent state machines as the
//! multi-process runtime, called in one thread in the tick protocol's order.

use std::time::Instant;

use swarm_agent::Agent;
use swarm_protocol::radio::{heard, Deliveries};
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Radio, Scenario};
use swarm_world::{World, WorldError};

/// What an in-process run measured beside the world: the medium's deliveries and the
/// cost of the agents' steps on detector-update ticks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InprocFigures {
    /// Beacons and windows handed to agents (see [`Deliveries`]).
    pub delivered: Deliveries,
    /// Per tick `t`, the others each robot's radio reached at `t`, summed over robots
    /// (what the messages sent at `t` are delivered to).
    pub others_heard: Vec<u64>,
    /// Agent steps on ticks where the AAPD detector updates its populations (0 without it).
    pub update_steps: u64,
    /// Wall nanoseconds of those steps, summed.
    pub update_step_ns: u64,
    /// Wall seconds of the whole tick loop.
    pub wall_s: f64,
}

/// Runs a whole trial in this thread and returns the world at its end.
///
/// One tick: every agent, in robot-id order, reads its observation of `t` and the
/// beacons (and behavioural windows) of `t - 1` that reached it ([`heard`], with its
/// radio of `t - 1`), and answers
/// with its command, beacon and, when due, window of `t`; the world then applies all
/// commands and steps. `on_tick` sees the world and the agents after every step.
pub fn run(
    scenario: &Scenario,
    seed: u64,
    on_tick: impl FnMut(&World, &[Agent]),
) -> Result<World, WorldError> {
    run_measured(scenario, seed, on_tick).map(|(w, _)| w)
}

/// [`run`], also returning what it measured.
pub fn run_measured(
    scenario: &Scenario,
    seed: u64,
    mut on_tick: impl FnMut(&World, &[Agent]),
) -> Result<(World, InprocFigures), WorldError> {
    let mut world = World::new(scenario, seed)?;
    let n = scenario.trial.robots;
    let mut agents: Vec<Agent> = (0..n).map(|id| Agent::new(id, scenario, seed)).collect();
    let mut beacons_prev: Vec<Beacon> = Vec::with_capacity(n as usize);
    let mut beacons_next: Vec<Beacon> = Vec::with_capacity(n as usize);
    let mut windows_prev: Vec<BehaviouralWindow> = Vec::new();
    let mut windows_next: Vec<BehaviouralWindow> = Vec::new();
    let (mut beacons_heard, mut windows_heard) = (Vec::new(), Vec::new());
    let mut commands: Vec<Command> = Vec::with_capacity(n as usize);
    let mut figures = InprocFigures::default();
    // each agent's radio when the messages it reads now were sent
    let mut radio_prev = vec![Radio::default(); n as usize];
    let aapd = scenario.detector.kind == swarm_protocol::scenario::DetectorKind::Aapd;
    let update_every = scenario.ticks_in(scenario.detector.update_every_s).max(1);
    let window_len = scenario.detector.window_len as u64;
    let start = Instant::now();
    for t in 0..scenario.ticks() {
        commands.clear();
        beacons_next.clear();
        windows_next.clear();
        // the ticks the detector updates at: a whole period and a full window behind
        let timed = aapd && t > 0 && t % update_every == 0 && t >= window_len;
        figures
            .others_heard
            .push(world.observations().iter().map(|o| o.radio.count.saturating_sub(1) as u64).sum());
        for ((agent, obs), radio) in agents.iter_mut().zip(world.observations()).zip(radio_prev.iter_mut()) {
            let bs = heard(radio, &beacons_prev, &mut beacons_heard);
            let ws = heard(radio, &windows_prev, &mut windows_heard);
            figures.delivered.count(obs.robot, bs, ws);
            *radio = obs.radio;
            let clock = timed.then(Instant::now);
            let out = agent.step(obs, bs, ws);
            if let Some(c) = clock {
                figures.update_step_ns += c.elapsed().as_nanos() as u64;
                figures.update_steps += 1;
            }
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
    figures.wall_s = start.elapsed().as_secs_f64();
    Ok((world, figures))
}
