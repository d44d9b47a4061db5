//! The in-process transport: the same world and controller state machines as the
//! multi-process runtime, called in one process in the tick protocol's order, one tick at
//! a time. A large swarm's sensing and controller steps run in pieces over the cores
//! ([`swarm_world::parallel`]); each robot's step reads only what it was handed, so the
//! results are those of one thread.
//!
//! [`Simulation`] is the run-one-iteration interface: [`Simulation::step`] runs one tick,
//! and between ticks the caller may read the world and the controllers (a recorder, a
//! learner, a test of invariants). Reading changes nothing, so the results are those of
//! [`crate::trial::run_trial`].

use std::time::Instant;

use rayon::prelude::*;

use swarm_agent::Agent;
use swarm_protocol::radio::Deliveries;
use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation, RobotId, Scenario, MAX_BEACON_LINKS};
use swarm_world::{World, WorldError};

use crate::controller::Controller;
use crate::host::RobotHost;
use crate::results::TrialResults;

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
    /// Wall seconds of the ticks run, summed (what the caller did between them excluded).
    pub wall_s: f64,
}

/// One trial in this process, a tick at a time.
///
/// One tick: every controller (in robot-id order, or in pieces of consecutive robots over
/// the rayon pool's threads for a large swarm) reads its observation of `t` and the
/// beacons (and behavioural windows) of `t - 1` that reached it, through its
/// [`RobotHost`], and answers with its command, beacon and, when due, window of `t`; the
/// world then applies all commands and steps.
///
/// ```
/// use swarm_orchestrator::inproc::Simulation;
/// use swarm_protocol::Scenario;
/// let mut s = Scenario::default();
/// s.trial.duration_s = 1.0;
/// let mut sim = Simulation::new(&s, 7).unwrap();
/// while !sim.is_done() {
///     sim.step();
///     assert!(sim.controllers().all(|a| a.id() < s.trial.robots));
/// }
/// assert_eq!(sim.finish().ticks, 6);
/// ```
pub struct Simulation<C> {
    scenario: Scenario,
    seed: u64,
    world: World,
    hosts: Vec<RobotHost<C>>,
    tick: u64,
    ticks: u64,
    beacons_prev: Vec<Beacon>,
    beacons_next: Vec<Beacon>,
    windows_prev: Vec<BehaviouralWindow>,
    windows_next: Vec<BehaviouralWindow>,
    commands: Vec<Command>,
    /// The windows each piece of the robots published, when they are stepped in pieces.
    pieces: Vec<Vec<BehaviouralWindow>>,
    /// The ticks the AAPD detector updates at, for the step timing: (every, window length).
    updates: Option<(u64, u64)>,
    others_heard: Vec<u64>,
    update_steps: u64,
    update_step_ns: u64,
    wall_s: f64,
}

impl Simulation<Agent> {
    /// The trial of `scenario` seeded `seed` with the paper's controller on every robot,
    /// before tick 0.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Self, WorldError> {
        Self::with_controllers(scenario, seed, Agent::new)
    }
}

impl<C: Controller> Simulation<C> {
    /// The trial of `scenario` seeded `seed` with robot `id`'s controller made by
    /// `factory(id, scenario, seed)`, before tick 0. The world is built first: a scenario
    /// it refuses makes no controller.
    pub fn with_controllers(
        scenario: &Scenario,
        seed: u64,
        mut factory: impl FnMut(RobotId, &Scenario, u64) -> C,
    ) -> Result<Self, WorldError> {
        let world = World::new(scenario, seed)?;
        let n = scenario.trial.robots;
        let hosts = (0..n).map(|id| RobotHost::new(id, factory(id, scenario, seed))).collect();
        let updates = (scenario.detector.kind == DetectorKind::Aapd).then(|| {
            (scenario.ticks_in(scenario.detector.update_every_s).max(1), scenario.detector.window_len as u64)
        });
        Ok(Self {
            scenario: scenario.clone(),
            seed,
            world,
            hosts,
            tick: 0,
            ticks: scenario.ticks(),
            beacons_prev: Vec::with_capacity(n as usize),
            beacons_next: Vec::with_capacity(n as usize),
            windows_prev: Vec::new(),
            windows_next: Vec::new(),
            commands: Vec::with_capacity(n as usize),
            pieces: Vec::new(),
            updates,
            others_heard: Vec::with_capacity(scenario.ticks() as usize),
            update_steps: 0,
            update_step_ns: 0,
            wall_s: 0.0,
        })
    }

    /// Runs one tick; once the trial is over ([`Self::is_done`]), does nothing.
    pub fn step(&mut self) {
        if self.is_done() {
            return;
        }
        let start = Instant::now();
        let t = self.tick;
        let n = self.hosts.len();
        self.commands.resize(n, Command::idle(0, 0));
        self.beacons_next.resize(n, Beacon::empty(0, 0));
        self.windows_next.clear();
        // the ticks the detector updates at: a whole period and a full window behind
        let timed = self.updates.is_some_and(|(every, len)| t > 0 && t.is_multiple_of(every) && t >= len);
        let heard = Heard { beacons: &self.beacons_prev, windows: &self.windows_prev, timed };
        let out = Outputs { commands: &mut self.commands, beacons: &mut self.beacons_next };
        let observations = self.world.observations();
        let counts = match swarm_world::parallel::chunk_len(n) {
            None => step_hosts(&mut self.hosts, observations, &heard, out, &mut self.windows_next),
            Some(len) => {
                self.pieces.resize_with(n.div_ceil(len), Vec::new);
                let counts = self
                    .hosts
                    .par_chunks_mut(len)
                    .zip(observations.par_chunks(len))
                    .zip(out.commands.par_chunks_mut(len).zip(out.beacons.par_chunks_mut(len)))
                    .zip(self.pieces.par_iter_mut())
                    .map(|(((hosts, obs), (commands, beacons)), windows)| {
                        windows.clear();
                        step_hosts(hosts, obs, &heard, Outputs { commands, beacons }, windows)
                    })
                    .reduce(Counts::default, Counts::add);
                // in robot-id order: the pieces are in it, and so is each piece
                for piece in &self.pieces {
                    self.windows_next.extend_from_slice(piece);
                }
                counts
            }
        };
        self.others_heard.push(counts.others_heard);
        self.update_steps += counts.update_steps;
        self.update_step_ns += counts.update_step_ns;
        std::mem::swap(&mut self.beacons_prev, &mut self.beacons_next);
        std::mem::swap(&mut self.windows_prev, &mut self.windows_next);
        self.world.step(&self.commands);
        self.tick += 1;
        self.wall_s += start.elapsed().as_secs_f64();
    }

    /// Runs every tick left.
    pub fn run_to_end(&mut self) {
        while !self.is_done() {
            self.step();
        }
    }

    /// Runs every tick left and returns the trial's results.
    pub fn finish(mut self) -> TrialResults {
        self.run_to_end();
        TrialResults::from_world(&self.scenario, self.seed, &self.world)
    }
}

impl<C> Simulation<C> {
    /// True once every tick of the scenario has run.
    pub fn is_done(&self) -> bool {
        self.tick >= self.ticks
    }

    /// The ticks run so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The world, after the last tick run.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Every robot's controller, in robot-id order.
    pub fn controllers(&self) -> impl ExactSizeIterator<Item = &C> + '_ {
        self.hosts.iter().map(RobotHost::controller)
    }

    /// Every robot's host, in robot-id order.
    pub fn hosts(&self) -> &[RobotHost<C>] {
        &self.hosts
    }

    /// What the run has measured so far beside the world.
    pub fn figures(&self) -> InprocFigures {
        InprocFigures {
            delivered: self.hosts.iter().fold(Deliveries::default(), |mut d, h| {
                d.add(&h.delivered());
                d
            }),
            others_heard: self.others_heard.clone(),
            update_steps: self.update_steps,
            update_step_ns: self.update_step_ns,
            wall_s: self.wall_s,
        }
    }
}

/// Runs a whole trial of the paper's controller in this thread and returns the
/// simulation at its end, its world, controllers and [`Simulation::figures`] to read.
pub fn run(scenario: &Scenario, seed: u64) -> Result<Simulation<Agent>, WorldError> {
    let mut sim = Simulation::new(scenario, seed)?;
    sim.run_to_end();
    Ok(sim)
}

/// What the robots hear at `t`: everything sent at `t - 1`, in robot-id order.
struct Heard<'a> {
    beacons: &'a [Beacon],
    windows: &'a [BehaviouralWindow],
    /// Whether this is a tick the AAPD detector updates at (its steps are timed).
    timed: bool,
}

/// Where a run of consecutive robots' replies go: their slots of the tick's commands and
/// beacons.
struct Outputs<'a> {
    commands: &'a mut [Command],
    beacons: &'a mut [Beacon],
}

/// What stepping some robots counted.
#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    others_heard: u64,
    update_steps: u64,
    update_step_ns: u64,
}

impl Counts {
    fn add(self, o: Self) -> Self {
        Self {
            others_heard: self.others_heard + o.others_heard,
            update_steps: self.update_steps + o.update_steps,
            update_step_ns: self.update_step_ns + o.update_step_ns,
        }
    }
}

/// Steps consecutive robots' hosts with their observations, writing their commands and
/// beacons in `out` and appending the windows they publish, in robot-id order.
fn step_hosts<C: Controller>(
    hosts: &mut [RobotHost<C>],
    observations: &[Observation],
    heard: &Heard<'_>,
    out: Outputs<'_>,
    windows: &mut Vec<BehaviouralWindow>,
) -> Counts {
    let mut counts = Counts::default();
    let replies = out.commands.iter_mut().zip(out.beacons.iter_mut());
    for ((host, obs), (command, beacon)) in hosts.iter_mut().zip(observations).zip(replies) {
        counts.others_heard += obs.radio.count.saturating_sub(1) as u64;
        let clock = heard.timed.then(Instant::now);
        let reply = host.tick(obs, heard.beacons, heard.windows);
        if let Some(c) = clock {
            counts.update_step_ns += c.elapsed().as_nanos() as u64;
            counts.update_steps += 1;
        }
        *command = reply.command;
        send_beacon(reply.beacon, beacon);
        if let Some(w) = reply.window {
            windows.push(*w);
        }
    }
    counts
}

/// Copies `from` into `slot`, a beacon copied there before (or empty): the links past a
/// beacon's count are zero, so only the valid links of either are copied, not a
/// kilobyte per robot per tick.
fn send_beacon(from: &Beacon, slot: &mut Beacon) {
    let valid = |b: &Beacon| (b.link_count as usize).min(MAX_BEACON_LINKS);
    let used = valid(from).max(valid(slot));
    // every field named, so that a new one is not forgotten here
    let Beacon { tick, robot, networked, link_count, free_to_move, links } = from;
    (slot.tick, slot.robot, slot.networked) = (*tick, *robot, *networked);
    (slot.link_count, slot.free_to_move) = (*link_count, *free_to_move);
    slot.links[..used].copy_from_slice(&links[..used]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::message::SensedLink;

    #[test]
    fn a_beacon_sent_into_a_used_slot_is_a_whole_copy() {
        let mut slot = Beacon::empty(0, 0);
        for (tick, count) in [3usize, 64, 0, 9, 2].into_iter().enumerate() {
            let mut b = Beacon::empty(tick as u64, 4);
            (b.networked, b.free_to_move, b.link_count) = (1, tick as u32 % 2, count as u32);
            for (k, l) in b.links.iter_mut().take(count).enumerate() {
                *l = SensedLink { id: k as u32, _pad: 0, distance: 0.25 * (k + tick + 1) as f64 };
            }
            send_beacon(&b, &mut slot);
            assert_eq!(slot, b, "tick {tick}");
            assert!(slot.links[count..].iter().all(|l| l.distance.to_bits() == 0 && l.id == 0));
        }
    }
}
