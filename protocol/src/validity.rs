//! The one rule for which [`Command`]s the world may apply.
//!
//! The world refuses and counts a command that fails it; the multi-process world uses
//! the same rule to decide whether a robot has answered its tick, so both agree on
//! what counts as an answer.

use crate::message::{Action, ControllerMode};
use crate::Command;

/// Why a command is refused. The checks run in the order of the variants and the first
/// that fails names the fault, so each refused command is counted once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommandFault {
    /// From a robot id outside `0..N`.
    UnknownRobot,
    /// For another tick than the current one.
    WrongTick,
    /// `v` or `omega` is not finite.
    NonFinite,
    /// The action or the controller-mode code is out of range.
    BadCode,
}

impl Command {
    /// What is wrong with this command at tick `tick` in a swarm of `robots` slots, or
    /// `None` if the world may apply it.
    ///
    /// ```
    /// use swarm_protocol::validity::CommandFault;
    /// use swarm_protocol::Command;
    /// assert_eq!(Command::idle(3, 1).fault(3, 2), None);
    /// assert_eq!(Command::idle(3, 2).fault(4, 2), Some(CommandFault::UnknownRobot));
    /// ```
    pub fn fault(&self, tick: u64, robots: u32) -> Option<CommandFault> {
        if self.robot >= robots {
            return Some(CommandFault::UnknownRobot);
        }
        self.fault_ignoring_robot(tick)
    }

    /// [`Command::fault`] without the robot-id check, for a caller that has already tied
    /// the command to a slot (the channel it arrived on).
    pub fn fault_ignoring_robot(&self, tick: u64) -> Option<CommandFault> {
        if self.tick != tick {
            Some(CommandFault::WrongTick)
        } else if !(self.v.is_finite() && self.omega.is_finite()) {
            Some(CommandFault::NonFinite)
        } else if Action::from_u32(self.action).is_none() || ControllerMode::from_u32(self.mode).is_none() {
            Some(CommandFault::BadCode)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_well_formed_command_for_the_current_tick_is_valid() {
        let c = Command { v: 0.2, omega: -1.0, action: Action::Deposit as u32, ..Command::idle(7, 4) };
        assert_eq!(c.fault(7, 5), None);
        assert_eq!(c.fault_ignoring_robot(7), None);
    }

    #[test]
    fn each_fault_is_named() {
        let ok = Command::idle(7, 4);
        assert_eq!(ok.fault(7, 4), Some(CommandFault::UnknownRobot));
        assert_eq!(ok.fault(8, 5), Some(CommandFault::WrongTick));
        for (v, omega) in [(f64::NAN, 0.0), (0.0, f64::INFINITY), (f64::NEG_INFINITY, f64::NAN)] {
            assert_eq!(Command { v, omega, ..ok }.fault(7, 5), Some(CommandFault::NonFinite));
        }
        assert_eq!(Command { action: 3, ..ok }.fault(7, 5), Some(CommandFault::BadCode));
        assert_eq!(Command { mode: 6, ..ok }.fault(7, 5), Some(CommandFault::BadCode));
    }

    #[test]
    fn the_first_failing_check_wins_in_order() {
        let all_wrong =
            Command { tick: 8, robot: 9, v: f64::NAN, action: 99, mode: 99, ..Command::idle(0, 0) };
        assert_eq!(all_wrong.fault(7, 5), Some(CommandFault::UnknownRobot));
        assert_eq!(all_wrong.fault(7, 10), Some(CommandFault::WrongTick));
        assert_eq!(Command { tick: 7, ..all_wrong }.fault(7, 10), Some(CommandFault::NonFinite));
        assert_eq!(Command { tick: 7, v: 0.0, ..all_wrong }.fault(7, 10), Some(CommandFault::BadCode));
    }

    #[test]
    fn ignoring_the_robot_skips_only_the_robot_check() {
        let c = Command::idle(7, u32::MAX);
        assert_eq!(c.fault(7, 5), Some(CommandFault::UnknownRobot));
        assert_eq!(c.fault_ignoring_robot(7), None);
        assert_eq!(c.fault_ignoring_robot(6), Some(CommandFault::WrongTick));
    }
}
