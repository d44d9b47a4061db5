//! The world's start: the hello phase (every agent's ports exist before tick 0) and
//! what makes a start fail. An agent that never says hello, or dies before its first
//! command, is no robot's death in the trial but a failed start
//! ([`IpcError::StartFailed`]), which the world reports and exits on.

use std::time::Instant;

use super::{WorldProcess, HELLO_STALL, SLICE};
use crate::ipc::domain::Split;
use crate::ipc::error::IpcError;
use crate::ipc::names::HELLO_TICK;
use crate::ipc::services::sweep_nodes;
use crate::ipc::supervision::start_up_deadlines;

impl WorldProcess<'_> {
    /// Hello: every agent's ports exist before tick 0. An agent that dies before its hello, or says
    /// none within the start-up deadlines ([`start_up_deadlines`]), fails the run. Asked
    /// to stop, it records the agents that have not started and returns.
    pub(super) fn hello(&mut self) -> Result<(), IpcError> {
        let n = self.n;
        let mut said = vec![false; n];
        let mut left = n;
        let (mut stall, mut total) = start_up_deadlines(n);
        if self.remote_domains {
            // started by hand on other hosts: their hellos come when someone starts them
            (stall, total) = (total + Split::REMOTE_WAIT, total + Split::REMOTE_WAIT);
        }
        let begun = Instant::now();
        let (mut last_hello, mut last_sweep) = (begun, begun);
        while left > 0 {
            if self.stop.stop() {
                return self.note_unstarted(&said);
            }
            let seen = self.ports.bell.bell().rung();
            for (robot, channel) in self.ports.channels.iter().enumerate() {
                while let Some(s) = channel.take() {
                    self.commands_received += 1;
                    if s.tick == HELLO_TICK && s.robot as usize == robot && !said[robot] {
                        said[robot] = true;
                        left -= 1;
                        last_hello = Instant::now();
                    }
                }
            }
            if left == 0 {
                break;
            }
            self.ports.bell.bell().wait(seen, SLICE);
            self.wakeups += 1;
            if last_hello.elapsed() >= HELLO_STALL && last_sweep.elapsed() >= HELLO_STALL {
                // An agent that died before its hello must not hold the run up to the
                // deadline. Only when hellos stall: a sweep reads every node's details
                // (about 1 ms per 10 nodes), and start-up is busy enough.
                last_sweep = Instant::now();
                let (_, dead) = sweep_nodes(self.cfg)?;
                let died: Vec<u32> =
                    (0..n).filter(|&r| !said[r] && self.is_agent_node(&dead, r)).map(|r| r as u32).collect();
                if !died.is_empty() {
                    return Err(self.did_not_start("died before saying hello".into(), died));
                }
            }
            // before the first hello only the total deadline: a thousand agents opening
            // their services at once on two cores may all take long, and end together
            // and on a loaded machine, where the hellos so far came slowly, twice as long
            // as they took
            let stalled = left < n && last_hello.elapsed() >= stall.max(2 * (last_hello - begun));
            if stalled || begun.elapsed() >= total {
                let what = match stalled {
                    true => format!(
                        "never said hello (none came for {:.1} s after the last)",
                        stall.as_secs_f64()
                    ),
                    false => format!(
                        "never said hello within the start-up deadline of {:.0} s",
                        total.as_secs_f64()
                    ),
                };
                return Err(self.did_not_start(what, (0..n as u32).filter(|&r| !said[r as usize]).collect()));
            }
        }
        Ok(())
    }

    fn did_not_start(&self, what: String, failed: Vec<u32>) -> IpcError {
        IpcError::StartFailed { what, robots: self.n, failed }
    }

    /// Stopped during the hello: the partial results list every agent that has not said
    /// hello, as `exited` if its node died and `never started` otherwise.
    fn note_unstarted(&mut self, said: &[bool]) -> Result<(), IpcError> {
        let (_, dead) = sweep_nodes(self.cfg)?;
        for robot in (0..self.n).filter(|&r| !said[r]) {
            let cause = if self.is_agent_node(&dead, robot) { "exited" } else { "never started" };
            self.give_up(robot, 0, cause);
        }
        Ok(())
    }

    /// Agents given up on at tick 0 never took part: not deaths of robots but a failed
    /// start.
    pub(super) fn first_tick_failure(&mut self) -> IpcError {
        let timeout = self.timeout.at(0).as_secs_f64();
        let mut failed: Vec<u32> = self.deaths.iter().map(|d| d.robot).collect();
        failed.sort_unstable();
        let what = if self.deaths.iter().all(|d| d.cause == "exited") {
            "died before their first command (tick 0)".to_string()
        } else {
            format!("died or did not answer their first observation (tick 0) within {timeout:.1} s")
        };
        self.did_not_start(what, failed)
    }
}
