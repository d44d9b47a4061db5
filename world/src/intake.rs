//! Which commands of a tick the world applies, and the count of those it refuses.

use swarm_protocol::validity::CommandFault;
use swarm_protocol::Command;

use crate::body::{Body, BodyState};

/// Counts of commands the world refused (never applied), the results' `rejected_messages`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Rejections {
    /// A command for another tick than the current one.
    pub wrong_tick: u64,
    /// A command from a robot id outside `0..N`.
    pub unknown_robot: u64,
    /// A command with a non-finite velocity.
    pub non_finite: u64,
    /// A command with an action or mode code out of range.
    pub bad_code: u64,
    /// A second command from the same robot in one tick.
    pub duplicate: u64,
    /// A live robot that sent no command this tick (it stood still).
    pub missing: u64,
}

impl Rejections {
    fn count(&mut self, fault: CommandFault) {
        match fault {
            CommandFault::UnknownRobot => self.unknown_robot += 1,
            CommandFault::WrongTick => self.wrong_tick += 1,
            CommandFault::NonFinite => self.non_finite += 1,
            CommandFault::BadCode => self.bad_code += 1,
        }
    }
}

/// Takes the valid `commands` of `tick` into `accepted` (one per slot, the first valid
/// one of each robot) and counts the rest, and every slot with an agent (any body but a
/// hulk) left without one, into `rejections`.
pub(crate) fn accept(
    commands: &[Command],
    tick: u64,
    bodies: &[Body],
    slot_body: &[usize],
    accepted: &mut [Option<Command>],
    rejections: &mut Rejections,
) {
    accepted.iter_mut().for_each(|c| *c = None);
    let n = accepted.len() as u32;
    for c in commands {
        if let Some(fault) = c.fault(tick, n) {
            rejections.count(fault);
        } else if accepted[c.robot as usize].is_some() {
            rejections.duplicate += 1;
        } else {
            accepted[c.robot as usize] = Some(*c);
        }
    }
    for (slot, c) in accepted.iter().enumerate() {
        if c.is_none() && bodies[slot_body[slot]].state != BodyState::Hulk {
            rejections.missing += 1;
        }
    }
}
