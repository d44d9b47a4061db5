//! What a robot's controller is to the runtime: observation and the messages it heard
//! in, command and messages out, once per tick.
//!
//! The runtime is written against [`Controller`], not against `swarm_agent::Agent`, so
//! that a researcher's own controller runs under both transports unchanged; the paper's
//! controller with its AAPD fault detector is one implementation.

use swarm_agent::Agent;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation};

/// What a controller sends after one tick. The beacon and the window, when there is one,
/// are lent by the controller (it keeps them anyway): the reply copies neither.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reply<'a> {
    /// To the world: how to move and what to do this tick.
    pub command: Command,
    /// To every robot within radio range: this robot's beacon of the tick.
    pub beacon: &'a Beacon,
    /// To every robot within radio range, on the ticks the fault detector publishes one:
    /// this robot's behavioural window.
    pub window: Option<&'a BehaviouralWindow>,
}

/// One robot's controller, stepped once per tick by the runtime.
///
/// At tick `t` it reads its observation of `t` and the beacons and behavioural windows of
/// `t - 1` that reached it (already filtered by its radio of `t - 1`, in robot-id order,
/// its own included), and answers for tick `t`. The windows are lent, not copied: over
/// ipc they lie in the senders' shared memory. Of another robot's beacon it may read the
/// fields and the link to its own robot only ([`Beacon::addressed_to`]): over ipc that is
/// all it is handed. A controller must be a pure function of
/// what it was handed and its own state (seeded from the trial's seed) for the results
/// to be the same in-process and over ipc. In-process, the controllers of a large swarm
/// are stepped in parallel (each on its own robot), hence `Send`.
pub trait Controller: Send {
    /// Answers one tick.
    fn step(&mut self, obs: &Observation, beacons: &[Beacon], windows: &[&BehaviouralWindow]) -> Reply<'_>;
}

impl Controller for Agent {
    fn step(&mut self, obs: &Observation, beacons: &[Beacon], windows: &[&BehaviouralWindow]) -> Reply<'_> {
        let out = Agent::step(self, obs, beacons, windows);
        let window = if out.publishes_window { self.window() } else { None };
        Reply { command: out.command, beacon: self.beacon(), window }
    }
}
