//! The in-process transport: the same world and controller state machines as the
//! multi-process runtime, called in one thread in the tick protocol's order, one tick at
//! a time.
//!
//! [`Simulation`] is the run-one-iteration interface: [`Simulation::step`] runs one tick,
//! and between ticks the caller may read the world and the controllers (a recorder, a
//! learner, a test of invariants). Reading changes nothing, so the results are those of
//! [`crate::trial::run_trial`].

use std::time::Instant;

use swarm_agent::Agent;
use swarm_protocol::radio::Deliveries;
use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, RobotId, Scenario};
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

/// One trial in this thread, a tick at a time.
///
/// One tick: every controller, in robot-id order, reads its observation of `t` and the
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
        self.commands.clear();
        self.beacons_next.clear();
        self.windows_next.clear();
        // the ticks the detector updates at: a whole period and a full window behind
        let timed = self.updates.is_some_and(|(every, len)| t > 0 && t.is_multiple_of(every) && t >= len);
        let observations = self.world.observations();
        let mut others_heard = 0;
        for (host, obs) in self.hosts.iter_mut().zip(observations) {
            others_heard += obs.radio.count.saturating_sub(1) as u64;
            let clock = timed.then(Instant::now);
            let reply = host.tick(obs, &self.beacons_prev, &self.windows_prev);
            if let Some(c) = clock {
                self.update_step_ns += c.elapsed().as_nanos() as u64;
                self.update_steps += 1;
            }
            self.commands.push(reply.command);
            self.beacons_next.push(reply.beacon);
            if let Some(w) = &reply.window {
                self.windows_next.push(*w);
            }
        }
        self.others_heard.push(others_heard);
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
