//! The wake-ups of a run: a word in shared memory one process sleeps on until others
//! ring it (a Linux futex). Each robot's channel has one its agent sleeps on (the world
//! rings it after the robot's observation, or to ask it to stop,
//! [`super::channel_segment`]); each domain has one its world (or gateway) sleeps on,
//! which every agent rings after its command ([`WorldBell`]).
//!
//! Why not iceoryx2 events: an event is a Unix datagram socket, so every wake-up was a
//! `sendto`, a `recvfrom` with a timeout and a few `fcntl` and `setsockopt` calls, about
//! 45 % of the samples of an N = 200 run under local exchange, and every notifier and
//! listener a port with files in /dev/shm. Ringing a bell no one sleeps on is an atomic
//! add and no system call; waking a sleeper is one `futex` call.
//!
//! A bell is rung, not queued: a sleeper reads [`Doorbell::rung`] before it looks for
//! work, and [`Doorbell::wait`] returns at once if the bell was rung since, so no ring
//! between the look and the sleep is lost.
//!
//! ```
//! use std::time::Duration;
//! use swarm_orchestrator::ipc::doorbell::Doorbell;
//! let bell = Doorbell::default();
//! let seen = bell.rung();
//! bell.ring();
//! assert!(bell.wait(seen, Duration::from_secs(1)), "rung since: no sleep");
//! assert!(!bell.wait(bell.rung(), Duration::from_millis(1)), "not rung: times out");
//! ```

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use swarm_protocol::RobotId;

use super::error::IpcError;
use super::names;
use super::shm::{Header, Layout, Mapping};

/// A word to sleep on, and how many sleep on it now (so a ring with no sleeper makes no
/// system call). On a cache line of its own.
#[repr(C, align(64))]
#[derive(Default)]
pub struct Doorbell {
    rings: AtomicU32,
    sleepers: AtomicU32,
}

impl Doorbell {
    /// How often it has been rung so far (wrapping): what a sleeper reads before it
    /// looks for work, and hands to [`Self::wait`].
    pub fn rung(&self) -> u32 {
        self.rings.load(Ordering::SeqCst)
    }

    /// Rings it: wakes its sleeper, if one sleeps.
    pub fn ring(&self) {
        self.rings.fetch_add(1, Ordering::SeqCst);
        // Sequentially consistent with `wait`: either this load sees the sleeper, or
        // the sleeper's check sees the ring above.
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            futex(&self.rings, libc::FUTEX_WAKE, i32::MAX as u32, None);
        }
    }

    /// Sleeps until the bell is rung past `seen` ([`Self::rung`]), at most `timeout`;
    /// true if it was rung. A sleep cut short by a signal (SIGSTOP and SIGCONT) returns
    /// false: the caller's loop goes round again under its own deadline and stop flags.
    pub fn wait(&self, seen: u32, timeout: Duration) -> bool {
        self.sleepers.fetch_add(1, Ordering::SeqCst);
        if self.rings.load(Ordering::SeqCst) == seen {
            // the kernel sleeps only if the word still equals `seen`
            futex(&self.rings, libc::FUTEX_WAIT, seen, Some(timeout));
        }
        self.sleepers.fetch_sub(1, Ordering::SeqCst);
        self.rung() != seen
    }
}

/// A shared (not process-private) futex operation on `word`.
fn futex(word: &AtomicU32, op: libc::c_int, val: u32, timeout: Option<Duration>) {
    let ts = timeout.map(|t| libc::timespec {
        tv_sec: t.as_secs().min(i64::MAX as u64) as libc::time_t,
        tv_nsec: t.subsec_nanos() as libc::c_long,
    });
    let ts_ptr = ts.as_ref().map_or(std::ptr::null(), |t| t as *const libc::timespec);
    // SAFETY: `word` is a live, aligned u32 (in a shared mapping or this process's
    // memory); a timed-out, interrupted or already-changed wait just returns.
    unsafe {
        libc::syscall(libc::SYS_futex, word.as_ptr(), op, val, ts_ptr, std::ptr::null::<u32>(), 0u32);
    }
}

/// The memory of a domain's [`WorldBell`].
#[repr(C)]
pub struct WorldBellLayout {
    header: Header,
    bell: Doorbell,
}

impl Layout for WorldBellLayout {
    const KIND: &'static str = "world's doorbell";
    const FLAGS: &'static str = "flags";
    const MAGIC: u64 = 0x5357_5742_0001_0000 ^ size_of::<WorldBellLayout>() as u64;
    fn header(&self) -> &Header {
        &self.header
    }
    fn describe(_: RobotId) -> String {
        "the world's doorbell".into()
    }
}

/// The doorbell the world (or a domain's gateway) sleeps on and every agent of its
/// domain rings after its command: a segment of its own, `sw_<run>_world_bell`.
pub struct WorldBell(Mapping<WorldBellLayout>);

impl WorldBell {
    /// Creates the doorbell of the run of `prefix` (the world, or a domain's gateway).
    pub fn create(prefix: &str) -> Result<Self, IpcError> {
        Ok(Self(Mapping::create(&names::world_bell(prefix), 0, 0, |_: &Mapping<WorldBellLayout>| {})?))
    }

    /// Maps the doorbell of the run of `prefix` (an agent, or the world's gateway).
    pub fn open(prefix: &str) -> Result<Self, IpcError> {
        Ok(Self(Mapping::open(&names::world_bell(prefix), 0, 0, true)?))
    }

    /// The bell.
    pub fn bell(&self) -> &Doorbell {
        &self.0.writable().bell
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use std::time::Instant;

    #[test]
    fn a_sleeper_wakes_when_rung_from_another_thread() {
        let bell = Arc::new(Doorbell::default());
        let seen = bell.rung();
        let ringer = {
            let bell = bell.clone();
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(20));
                bell.ring();
            })
        };
        let t0 = Instant::now();
        assert!(bell.wait(seen, Duration::from_secs(30)));
        assert!(t0.elapsed() < Duration::from_secs(30), "woken by the ring, not the timeout");
        ringer.join().unwrap();
    }

    #[test]
    fn the_world_bell_is_one_per_run_and_rings_across_mappings() {
        let prefix = format!("sw_bellunit{}_", std::process::id());
        let world = WorldBell::create(&prefix).unwrap();
        let agent = WorldBell::open(&prefix).unwrap();
        let seen = world.bell().rung();
        agent.bell().ring();
        assert!(world.bell().wait(seen, Duration::from_secs(1)));
        assert!(WorldBell::create(&prefix).is_err(), "created once");
        drop(world);
        let e = WorldBell::open(&prefix).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("the world's doorbell"), "{e}");
    }
}
