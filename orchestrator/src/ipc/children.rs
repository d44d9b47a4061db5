//! The orchestrator's children (the world and the agents): how they are started, and
//! what their end means for the run.

use std::process::{Child, ChildStdin, ExitStatus, Stdio};

use super::control::{write_frame, Handoff};
use super::error::IpcError;

/// A child process of the run, with its stdin (the control plane and liveness signal).
pub struct Proc {
    /// The process.
    pub child: Child,
    /// Its stdin, kept open while the run lasts.
    pub stdin: Option<ChildStdin>,
    /// How it ended, once reaped.
    pub status: Option<ExitStatus>,
    /// The orchestrator killed it (a stopped agent at the end, or the run's failure).
    pub killed_by_us: bool,
}

/// What a child adds to its out-of-memory score (of -1000 to 1000; in a memory cgroup,
/// 300 counts as 30 % of its limit on top of the child's own pages).
const OOM_SCORE_ADJ: &[u8] = b"300";

impl Proc {
    /// Starts `exe args` in its own process group with umask 077 and hands it `handoff`.
    pub fn spawn(exe: &std::path::Path, args: &[String], handoff: &Handoff) -> Result<Self, IpcError> {
        use std::os::unix::process::CommandExt;
        let mut cmd = std::process::Command::new(exe);
        cmd.args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            // Own process group: a Ctrl-C in the terminal reaches only the orchestrator,
            // which stops the run in order.
            .process_group(0);
        // SAFETY: umask, open, write and close are async-signal-safe and touch nothing of
        // the parent. Every directory iceoryx2 creates (mode 0750 or 0755 of its own)
        // comes out 0700. The child is made likelier than the orchestrator to be the
        // out-of-memory killer's choice (raising one's own score needs no privilege), so
        // a run short of memory ends with the orchestrator naming the cause.
        unsafe {
            cmd.pre_exec(|| {
                libc::umask(0o077);
                let fd = libc::open(c"/proc/self/oom_score_adj".as_ptr(), libc::O_WRONLY);
                if fd >= 0 {
                    libc::write(fd, OOM_SCORE_ADJ.as_ptr().cast(), OOM_SCORE_ADJ.len());
                    libc::close(fd);
                }
                Ok(())
            });
        }
        let mut child = cmd.spawn().map_err(|e| IpcError::Spawn {
            process: format!("{args:?}"),
            exe: exe.display().to_string(),
            detail: e.to_string(),
        })?;
        let mut stdin = child.stdin.take();
        if let Some(s) = stdin.as_mut() {
            if let Err(e) = write_frame(s, handoff) {
                let _ = child.kill();
                let _ = child.wait();
                return Err(IpcError::control_plane(&format!("handing off to {args:?}"), e));
            }
        }
        Ok(Self { child, stdin, status: None, killed_by_us: false })
    }

    /// Whether it has exited (reaping it if so).
    pub fn poll(&mut self) -> bool {
        if self.status.is_none() {
            match self.child.try_wait() {
                Ok(Some(s)) => self.status = Some(s),
                Ok(None) => {}
                // not ours to wait for any more: gone
                Err(_) => self.status = Some(std::os::unix::process::ExitStatusExt::from_raw(0)),
            }
        }
        self.status.is_some()
    }

    /// Kills every one still running, then reaps them: all signals first, so that N
    /// processes tear down in parallel rather than one after the other.
    pub fn kill_all<'p>(procs: impl IntoIterator<Item = &'p mut Proc>) {
        let mut killed: Vec<&mut Proc> = procs.into_iter().filter_map(|p| (!p.poll()).then_some(p)).collect();
        for p in killed.iter_mut() {
            let _ = p.child.kill();
            p.killed_by_us = true;
        }
        for p in killed {
            p.status = p.child.wait().ok().or(Some(std::os::unix::process::ExitStatusExt::from_raw(9)));
        }
    }

    /// Its report, once it has ended: the frame it wrote on its stdout, if it exited
    /// cleanly (its stdin is closed first, and all it wrote is read).
    pub fn report<T: serde::de::DeserializeOwned>(&mut self) -> Option<T> {
        use std::io::Read;
        self.stdin = None;
        let mut bytes = Vec::new();
        if let Some(mut out) = self.child.stdout.take() {
            let _ = out.read_to_end(&mut bytes);
        }
        match self.exit() {
            Exit::Clean => super::control::read_frame(&mut bytes.as_slice()).ok(),
            _ => None,
        }
    }

    /// What its end means, once it has ended.
    pub fn exit(&self) -> Exit {
        match self.status {
            None => Exit::Running,
            Some(_) if self.killed_by_us => Exit::Stopped,
            Some(s) => Exit::of(s),
        }
    }
}

/// What a child's end means for the run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Still running.
    Running,
    /// Exited with success.
    Clean,
    /// Killed by the orchestrator.
    Stopped,
    /// Killed from outside by SIGKILL or SIGTERM: for an agent, its robot's failure
    /// (how the fault-tolerance experiments kill a robot; the world records it).
    Killed(i32),
    /// It failed: an error exit, or a signal that means a crash (SIGBUS: a shared-memory
    /// page that could not be provided; SIGSEGV, SIGABRT, ...). The run is not valid.
    Failed(String),
}

impl Exit {
    /// The meaning of an exit status.
    pub fn of(s: ExitStatus) -> Self {
        use std::os::unix::process::ExitStatusExt;
        match (s.code(), s.signal()) {
            (Some(0), _) => Exit::Clean,
            (_, Some(sig @ (libc::SIGKILL | libc::SIGTERM))) => Exit::Killed(sig),
            (_, Some(sig)) => Exit::Failed(format!("was killed by {}", signal_name(sig))),
            (Some(code), _) => Exit::Failed(format!("exited with status {code} (its error is above)")),
            _ => Exit::Failed(format!("ended with {s}")),
        }
    }

    /// Whether it was a signal that a lack of shared memory raises.
    pub fn is_sigbus(&self) -> bool {
        matches!(self, Exit::Failed(how) if how.contains("SIGBUS"))
    }
}

/// `signal 7 (SIGBUS)`.
pub fn signal_name(sig: i32) -> String {
    let name = match sig {
        libc::SIGHUP => "SIGHUP",
        libc::SIGINT => "SIGINT",
        libc::SIGQUIT => "SIGQUIT",
        libc::SIGILL => "SIGILL",
        libc::SIGTRAP => "SIGTRAP",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGKILL => "SIGKILL",
        libc::SIGUSR1 => "SIGUSR1",
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGUSR2 => "SIGUSR2",
        libc::SIGPIPE => "SIGPIPE",
        libc::SIGALRM => "SIGALRM",
        libc::SIGTERM => "SIGTERM",
        libc::SIGXCPU => "SIGXCPU",
        libc::SIGXFSZ => "SIGXFSZ",
        libc::SIGSYS => "SIGSYS",
        _ => return format!("signal {sig}"),
    };
    format!("signal {sig} ({name})")
}
