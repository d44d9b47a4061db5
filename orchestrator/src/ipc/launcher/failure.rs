//! Why a run failed, as the launcher tells it: a dead world, a failed agent, and the
//! likely cause (the out-of-memory killer, a full /dev/shm).

use super::super::children::{signal_name, Proc};
use super::super::error::IpcError;
use super::super::preflight;
use super::Supervisor;

impl Supervisor<'_> {
    /// If the kernel's out-of-memory killer has killed processes since the run began,
    /// the likely cause of a SIGKILL, with its leading "; ".
    pub(super) fn oom_cause(&self) -> Option<String> {
        let killed = preflight::oom_kills()?.checked_sub(self.oom_at_start?).filter(|&k| k > 0)?;
        let room = self.mem_at_start.as_ref().map_or("?", |(_, why)| why);
        Some(format!(
            "; the kernel's out-of-memory killer killed {killed} process{} during the run (`oom_kill` of \
             its memory cgroup, or of /proc/vmstat): N = {} needs more memory than the run was allowed \
             (at the start {room}); run fewer robots",
            if killed == 1 { "" } else { "es" },
            self.n
        ))
    }

    pub(super) fn world_died(&self, world: &Proc) -> IpcError {
        use std::os::unix::process::ExitStatusExt;
        let (how, shm_likely) = match world.status {
            Some(s) => match s.signal() {
                Some(sig) => (format!("was killed by {}", signal_name(sig)), sig == libc::SIGBUS),
                None => (format!("exited with {s} (its error is above)"), true),
            },
            None => ("vanished".into(), false),
        };
        let cause = if world.status.and_then(|s| s.signal()) == Some(libc::SIGKILL) {
            self.oom_cause().unwrap_or_default()
        } else if shm_likely {
            self.shm_cause()
        } else {
            String::new()
        };
        IpcError::WorldDied {
            run_id: self.run_id.into(),
            how: how.into(),
            cause: cause.into(),
            agents: self.n,
            cleanup: Default::default(),
        }
    }

    pub(super) fn shm_cause(&self) -> String {
        preflight::shm_cause(self.n, self.min_free)
    }

    pub(super) fn agent_failed(&self, robot: usize, how: String, when: String) -> IpcError {
        let sigbus = how.contains("SIGBUS");
        let cause = match how.contains("SIGKILL") {
            true => self.oom_cause().unwrap_or_default(),
            false => self.shm_cause(),
        };
        let cause = if sigbus && cause.is_empty() {
            "; a shared-memory page could not be provided: /dev/shm ran full, or a file of the run was \
             truncated"
                .into()
        } else {
            cause
        };
        IpcError::AgentFailed {
            run_id: self.run_id.into(),
            robot: robot as u32,
            how: format!("{how} {when}").into(),
            cause: cause.into(),
            cleanup: Default::default(),
        }
    }
}
