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
/// One tick `t`: the world applies the commands of `t` and steps to `t + 1`; as it makes
/// the observations of `t + 1` (in pieces of consecutive robots over the rayon pool's
/// threads for a large swarm, each piece in robot-id order), every controller reads its
/// own, with the beacons (and behavioural windows) of `t` that reached it, through its
/// [`RobotHost`], and answers with its command, beacon and, when due, window of `t + 1`.
/// A controller thus reads its observation while the world has just written it, not a
/// whole swarm's observations later. Between ticks the world is at a tick and every
/// controller has answered that tick's observations (the last tick's are not answered:
/// the trial ends there); [`Simulation::new`] answers tick 0's.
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
    /// The commands of the current tick, which the next step applies.
    commands: Vec<Command>,
    /// Where the commands of the next tick are answered while the world steps.
    commands_next: Vec<Command>,
    /// The windows each piece of the robots published.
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
    /// at tick 0, its observations answered.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Self, WorldError> {
        Self::with_controllers(scenario, seed, Agent::new)
    }
}

impl<C: Controller> Simulation<C> {
    /// The trial of `scenario` seeded `seed` with robot `id`'s controller made by
    /// `factory(id, scenario, seed)`, at tick 0, its observations answered. The world is
    /// built first: a scenario it refuses makes no controller.
    pub fn with_controllers(
        scenario: &Scenario,
        seed: u64,
        mut factory: impl FnMut(RobotId, &Scenario, u64) -> C,
    ) -> Result<Self, WorldError> {
        let start = Instant::now();
        let mut world = World::new(scenario, seed)?;
        world.keep_observations(false);
        let n = scenario.trial.robots;
        let hosts = (0..n).map(|id| RobotHost::new(id, factory(id, scenario, seed))).collect();
        let updates = (scenario.detector.kind == DetectorKind::Aapd).then(|| {
            (scenario.ticks_in(scenario.detector.update_every_s).max(1), scenario.detector.window_len as u64)
        });
        let mut sim = Self {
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
            commands_next: Vec::with_capacity(n as usize),
            pieces: Vec::new(),
            updates,
            others_heard: Vec::with_capacity(scenario.ticks() as usize),
            update_steps: 0,
            update_step_ns: 0,
            wall_s: 0.0,
        };
        if !sim.is_done() {
            sim.answer(Answering::Made);
            sim.wall_s += start.elapsed().as_secs_f64();
        }
        Ok(sim)
    }

    /// Runs one tick; once the trial is over ([`Self::is_done`]), does nothing.
    pub fn step(&mut self) {
        if self.is_done() {
            return;
        }
        let start = Instant::now();
        if self.tick + 1 < self.ticks {
            self.answer(Answering::AsMade);
        } else {
            self.world.step(&self.commands);
        }
        self.tick += 1;
        self.wall_s += start.elapsed().as_secs_f64();
    }

    /// The controllers answer the observations of the tick after the last one answered:
    /// those the world has made, or those it makes as it steps with the commands answered
    /// last.
    fn answer(&mut self, observations: Answering) {
        let t = self.world.tick() + u64::from(observations == Answering::AsMade);
        let n = self.hosts.len();
        self.commands_next.resize(n, Command::idle(0, 0));
        self.beacons_next.resize(n, Beacon::empty(0, 0));
        let (len, count) = swarm_world::parallel::pieces(n);
        self.pieces.resize_with(count, Vec::new);
        // the ticks the detector updates at: a whole period and a full window behind
        let timed = self.updates.is_some_and(|(every, len)| t > 0 && t.is_multiple_of(every) && t >= len);
        // lent to the controllers, as over ipc
        let windows: Vec<&BehaviouralWindow> = self.windows_prev.iter().collect();
        let heard = Heard { beacons: &self.beacons_prev, windows: &windows, timed };
        let outputs = self.commands_next.chunks_mut(len).zip(self.beacons_next.chunks_mut(len));
        let mut pieces: Vec<Piece<'_, C>> = (self.hosts.chunks_mut(len).zip(outputs).zip(&mut self.pieces))
            .enumerate()
            .map(|(k, ((hosts, (commands, beacons)), windows))| {
                windows.clear();
                Piece {
                    first: k * len,
                    hosts,
                    out: Outputs { commands, beacons },
                    windows,
                    counts: Counts::default(),
                }
            })
            .collect();
        let then =
            |piece: &mut Piece<'_, C>, first: usize, obs: &[Observation]| piece.answer(first, obs, &heard);
        match observations {
            Answering::AsMade => {
                self.world.step_then(&self.commands, &mut pieces, then);
            }
            Answering::Made => {
                let made = self.world.observations();
                for piece in &mut pieces {
                    let first = piece.first;
                    then(piece, first, &made[first..first + piece.hosts.len()]);
                }
            }
        }
        let counts = pieces.iter().fold(Counts::default(), |c, p| c.add(p.counts));
        self.windows_next.clear();
        // in robot-id order: the pieces are in it, and so is each piece
        for piece in &self.pieces {
            self.windows_next.extend_from_slice(piece);
        }
        self.others_heard.push(counts.others_heard);
        self.update_steps += counts.update_steps;
        self.update_step_ns += counts.update_step_ns;
        std::mem::swap(&mut self.beacons_prev, &mut self.beacons_next);
        std::mem::swap(&mut self.windows_prev, &mut self.windows_next);
        std::mem::swap(&mut self.commands, &mut self.commands_next);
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

/// Which observations the controllers answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Answering {
    /// The world's current ones (tick 0's).
    Made,
    /// The next tick's, as the world steps and makes them.
    AsMade,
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

    /// The world, after the last tick run. Its observations are handed to the
    /// controllers as they are made and not kept, unless asked for
    /// ([`Simulation::keep_observations`]).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Whether the world keeps the observations of each tick from now on, so that
    /// `world().observations()` reads them (see [`World::keep_observations`]): off by
    /// default, which spares a large swarm's memory traffic.
    pub fn keep_observations(&mut self, keep: bool) {
        self.world.keep_observations(keep);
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
    windows: &'a [&'a BehaviouralWindow],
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

/// One piece of consecutive robots answering a tick: their hosts, the slots of their
/// replies, the windows they publish and what stepping them counted.
struct Piece<'a, C> {
    /// The first robot's id.
    first: usize,
    hosts: &'a mut [RobotHost<C>],
    out: Outputs<'a>,
    windows: &'a mut Vec<BehaviouralWindow>,
    counts: Counts,
}

impl<C: Controller> Piece<'_, C> {
    /// Robots `first..first + obs.len()` of this piece answer their observations `obs`.
    fn answer(&mut self, first: usize, obs: &[Observation], heard: &Heard<'_>) {
        let (from, to) = (first - self.first, first - self.first + obs.len());
        let out =
            Outputs { commands: &mut self.out.commands[from..to], beacons: &mut self.out.beacons[from..to] };
        let counts = step_hosts(&mut self.hosts[from..to], obs, heard, out, self.windows);
        self.counts = self.counts.add(counts);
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
    use crate::controller::Reply;
    use swarm_protocol::message::SensedLink;

    /// Remembers the ticks and poses of the observations it answered and the beacons it heard.
    struct Witness {
        beacon: Beacon,
        answered: Vec<(u64, [f64; 3], usize)>,
    }

    impl Controller for Witness {
        fn step(&mut self, obs: &Observation, beacons: &[Beacon], _: &[&BehaviouralWindow]) -> Reply<'_> {
            assert!(beacons.iter().all(|b| b.tick + 1 == obs.tick), "the beacons heard are of t - 1");
            self.answered.push((obs.tick, obs.pose, beacons.len()));
            self.beacon = Beacon::empty(obs.tick, obs.robot);
            let command = Command { v: 0.2, omega: 0.3, ..Command::idle(obs.tick, obs.robot) };
            Reply { command, beacon: &self.beacon, window: None }
        }
    }

    /// Between steps every controller has answered the observations of the world's tick,
    /// each tick's once, with the beacons of the tick before; the last tick's are not
    /// answered. Over two threads the swarm is stepped in pieces.
    #[test]
    fn between_steps_the_controllers_have_answered_the_worlds_tick() {
        let mut s = Scenario::default();
        (s.trial.robots, s.arena.scale, s.trial.duration_s) = (300, 6.0, 2.0);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        pool.install(|| {
            assert!(swarm_world::parallel::pieces(300).1 > 1);
            let witness =
                |robot, _: &Scenario, _| Witness { beacon: Beacon::empty(0, robot), answered: Vec::new() };
            let mut sim = Simulation::with_controllers(&s, 5, witness).unwrap();
            loop {
                let (world, t) = (sim.world(), sim.tick());
                for (slot, w) in sim.controllers().enumerate() {
                    let answered: Vec<u64> = w.answered.iter().map(|a| a.0).collect();
                    let want: Vec<u64> = (0..(t + 1).min(sim.ticks)).collect();
                    assert_eq!(answered, want, "robot {slot} at tick {t}");
                    if t < sim.ticks {
                        assert_eq!(w.answered.last().unwrap().1, world.pose(slot as RobotId), "robot {slot}");
                    }
                    let heard = w.answered.last().unwrap().2;
                    assert_eq!(heard, if t == 0 { 0 } else { 300 }, "every beacon of t - 1, global exchange");
                }
                if sim.is_done() {
                    break;
                }
                sim.step();
            }
            assert_eq!(sim.tick(), 12);
        });
    }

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
