//! How a child process learns that it must stop (the orchestrator's stop byte on its
//! stdin, or end of file there: the orchestrator is gone), and the waiting that must
//! survive signals: waits an interrupt cuts short, sleeps that stop when asked, and the
//! time the world gives an agent before it gives up on it.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::{ErrorKind, Read};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::prelude::EventId;

use super::control::STOP_BYTE;
use super::services::{clean_up_run, sweep_nodes, Svc};

/// Raised by [`watch_stdin`].
#[derive(Clone, Default)]
pub struct StopFlags {
    /// Stop: the orchestrator asked, or is gone.
    stop: Arc<AtomicBool>,
    /// The orchestrator is gone (end of file on stdin): nobody else will clean up.
    orphaned: Arc<AtomicBool>,
}

impl StopFlags {
    /// True once the process must stop.
    pub fn stop(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// True once the orchestrator is gone.
    pub fn orphaned(&self) -> bool {
        self.orphaned.load(Ordering::SeqCst)
    }

    /// Raises the stop flag from within (a process that has no orchestrator's stdin,
    /// such as a gateway started by hand, ends its own loops so).
    pub fn request_stop(&self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

/// Watches stdin on a thread: the stop byte or end-of-file (the orchestrator is gone)
/// raise the returned flags.
pub fn watch_stdin(mut stdin: impl Read + Send + 'static) -> StopFlags {
    let flags = StopFlags::default();
    let f = flags.clone();
    std::thread::spawn(move || {
        let mut b = [0u8; 1];
        loop {
            match stdin.read(&mut b) {
                Ok(1) if b[0] == STOP_BYTE => break,
                Ok(1) => continue,
                // a signal (SIGSTOP then SIGCONT, a debugger) is no end of file
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                _ => {
                    f.orphaned.store(true, Ordering::SeqCst);
                    break;
                }
            }
        }
        f.stop.store(true, Ordering::SeqCst);
    });
    flags
}

/// The orchestrator died: the agents exit on their own end of file; once they have, the
/// world cleans up the run in its place.
pub fn clean_up_in_place(cfg: &iceoryx2::config::Config, run_id: &str) {
    let deadline = Instant::now() + Duration::from_secs(2);
    while sweep_nodes(cfg).is_ok_and(|(alive, _)| !alive.is_empty()) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    clean_up_run(run_id);
}

/// Waits once on `listener`, at most `slice`, handing each event to `on_event`. A wait
/// cut short by a signal (`InterruptSignal`: EINTR, which Linux returns after SIGSTOP and
/// SIGCONT even without a handler) is no failure: the events stay pending in the
/// listener, and the caller's loop goes round again under its own deadline and stop flags.
pub fn wait_once(
    listener: &Listener<Svc>,
    mut on_event: impl FnMut(EventId),
    slice: Duration,
) -> Result<(), ListenerWaitError> {
    match listener.timed_wait(|a| on_event(a.id), slice) {
        Ok(_) | Err(ListenerWaitError::InterruptSignal) => Ok(()),
        Err(e) => Err(e),
    }
}

/// The longest single sleep of [`sleep_unless_stopped`]: how soon a paced process notices
/// a stop request or its orchestrator's death.
pub(crate) const SLEEP_SLICE: Duration = Duration::from_millis(100);

/// Sleeps `d` (any length, [`Duration::MAX`] included) in slices of at most
/// [`SLEEP_SLICE`], checking `flags` between them. True if it slept all of `d`, false if
/// it stopped early.
pub(crate) fn sleep_unless_stopped(d: Duration, flags: &StopFlags) -> bool {
    let start = Instant::now();
    loop {
        if flags.stop() {
            return false;
        }
        let left = d.saturating_sub(start.elapsed());
        if left.is_zero() {
            return true;
        }
        std::thread::sleep(left.min(SLEEP_SLICE));
    }
}

/// The shortest wall time of a tick of `dt` simulated seconds at `max_speed` times real
/// time, for any factor a process is handed: zero (no pacing) for 0, a negative factor,
/// NaN or infinity; [`Duration::MAX`] when the period does not fit a `Duration` (e.g.
/// 1e-300, which makes `Duration::from_secs_f64` panic).
pub(crate) fn tick_period(dt: f64, max_speed: f64) -> Duration {
    let secs = dt / max_speed;
    if max_speed.is_nan() || max_speed <= 0.0 || secs.is_nan() || secs <= 0.0 {
        return Duration::ZERO;
    }
    Duration::try_from_secs_f64(secs).unwrap_or(Duration::MAX)
}

/// The start-up deadlines of a run of `n` robots: (stall, total). The world's hello phase
/// fails when, once some agent has said hello, no other has for `stall` = 5 s + 20 ms x N
/// or twice as long as the hellos so far took, whichever is longer (an agent that died or
/// hangs before its hello while the others started), or at the latest `total` = 30 s +
/// 100 ms x N after it began (agents that do not start, or trickle in too slowly); an
/// agent gives up waiting for the world's services after `total`. Scaled with N: the
/// orchestrator spawns the agents one after the other, and each opens about sqrt(N)
/// services, all of them sharing the machine's cores.
pub fn start_up_deadlines(n: usize) -> (Duration, Duration) {
    let n = n as u32;
    (
        Duration::from_secs(5) + Duration::from_millis(20).saturating_mul(n),
        Duration::from_secs(30) + Duration::from_millis(100).saturating_mul(n),
    )
}

/// The time the world waits for an agent's command of one tick before it gives up on the
/// agent, adapted to the machine's load:
///
/// `max(agent timeout, TIMEOUT_TICKS x median tick latency so far)`
///
/// where a tick's latency runs from publishing its observations to having stepped (the
/// pacing sleep excluded), over the ticks that gave up on nobody. On a loaded machine
/// every tick is slow, the median with it, and a live agent late by one long time slice
/// is not taken for dead; the configured timeout stays the floor, so on an idle machine
/// a stopped or hung agent is found as before. Ticks 0 and 1 are still start-up (first
/// touches of every segment at 0; at 1 the agents first read the others' boards; when
/// they also opened there the board of every robot their radio heard at tick 0, now done
/// at start-up ([`super::first_heard`]), that tick outlasted a 2 s timeout for half the
/// agents at N = 512 and load average 60): they get at least `tick0_floor` (the hello
/// phase's stall limit).
/// So do the ticks in which the AAPD detectors read the others' windows (every
/// `heavy_every` ticks): every agent then matches its repertoire against `N - 1`
/// windows, the largest work of the run (at N = 200 over two seconds of wall time at
/// load average 60), and those ticks have a median of their own.
/// The timeout only ever grows past the configured one, so a run in which no agent
/// really dies gives the same results whatever the machine's speed.
pub(crate) struct AgentTimeout {
    floor: Duration,
    tick0_floor: Duration,
    /// Every this many ticks a heavy one (0: none).
    heavy_every: u64,
    light: Median,
    heavy: Median,
}

/// A running median: the lower half of the values so far (a max-heap) and the upper
/// half (a min-heap), sizes equal or the lower one more, so O(log n) per value.
#[derive(Default)]
struct Median {
    lower: BinaryHeap<u64>,
    upper: BinaryHeap<Reverse<u64>>,
}

impl Median {
    fn push(&mut self, ns: u64) {
        if self.lower.peek().is_none_or(|&l| ns <= l) {
            self.lower.push(ns);
        } else {
            self.upper.push(Reverse(ns));
        }
        if self.lower.len() > self.upper.len() + 1 {
            let moved = self.lower.pop().expect("not empty");
            self.upper.push(Reverse(moved));
        } else if self.upper.len() > self.lower.len() {
            let Reverse(moved) = self.upper.pop().expect("not empty");
            self.lower.push(moved);
        }
    }

    /// The lower median, if any value was pushed.
    fn get(&self) -> Option<Duration> {
        self.lower.peek().map(|&ns| Duration::from_nanos(ns))
    }
}

/// The multiple of the median tick latency the agent timeout grows to. Measured on the
/// project's 2-core machine at load average 50-70 (unpaced runs of 720 ticks): at
/// N = 20-100 the largest tick was 14-28 times the median, start-up tick included, the
/// p99 within 3 times. 50 leaves about twice the worst seen, while an agent that is
/// really stopped or hung is still given up on within 50 typical ticks. (At N = 5 the
/// largest tick was 80 times a median of 50-100 us: a few ms, far under the floor.)
pub(crate) const TIMEOUT_TICKS: u32 = 50;

impl AgentTimeout {
    /// The configured timeout `floor`; at ticks 0 and 1 and every `heavy_every` ticks (0:
    /// no heavy ticks) at least `tick0_floor`.
    pub fn new(floor: Duration, tick0_floor: Duration, heavy_every: u64) -> Self {
        Self { floor, tick0_floor, heavy_every, light: Median::default(), heavy: Median::default() }
    }

    fn is_heavy(&self, tick: u64) -> bool {
        self.heavy_every > 0 && tick > 0 && tick.is_multiple_of(self.heavy_every)
    }

    /// Counts the latency of tick `tick`, in which nobody was given up on.
    pub fn record(&mut self, tick: u64, latency: Duration) {
        let ns = u64::try_from(latency.as_nanos()).unwrap_or(u64::MAX);
        match self.is_heavy(tick) {
            true => self.heavy.push(ns),
            false => self.light.push(ns),
        }
    }

    /// The median latency of the ticks like `tick` (heavy or not) so far.
    pub fn median(&self, tick: u64) -> Option<Duration> {
        match self.is_heavy(tick) {
            true => self.heavy.get(),
            false => self.light.get(),
        }
    }

    /// The timeout for the commands of `tick`.
    pub fn at(&self, tick: u64) -> Duration {
        let adaptive = self.median(tick).map_or(Duration::ZERO, |m| m.saturating_mul(TIMEOUT_TICKS));
        let first = tick <= 1 || self.is_heavy(tick);
        let floor = if first { self.floor.max(self.tick0_floor) } else { self.floor };
        floor.max(adaptive)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tick_period_never_panics_and_saturates() {
        let dt = 1.0 / 6.0;
        assert_eq!(tick_period(dt, 0.0), Duration::ZERO);
        assert_eq!(tick_period(dt, -3.0), Duration::ZERO);
        assert_eq!(tick_period(dt, f64::NAN), Duration::ZERO);
        assert_eq!(tick_period(dt, f64::INFINITY), Duration::ZERO);
        assert_eq!(tick_period(dt, 1e-300), Duration::MAX);
        assert_eq!(tick_period(dt, f64::MIN_POSITIVE), Duration::MAX);
        assert_eq!(tick_period(dt, 1e-20), Duration::from_secs_f64(dt / 1e-20));
        assert_eq!(tick_period(dt, 60.0), Duration::from_secs_f64(dt / 60.0));
    }

    #[test]
    fn a_sleep_of_any_length_ends_on_a_stop() {
        let flags = StopFlags::default();
        assert!(sleep_unless_stopped(Duration::from_millis(5), &flags));
        let f = flags.clone();
        let t = std::thread::spawn(move || sleep_unless_stopped(Duration::MAX, &f));
        std::thread::sleep(Duration::from_millis(50));
        flags.stop.store(true, Ordering::SeqCst);
        assert!(!t.join().unwrap());
    }

    #[test]
    fn the_agent_timeout_is_the_larger_of_the_floor_and_fifty_median_ticks() {
        let ms = Duration::from_millis;
        let mut t = AgentTimeout::new(ms(2000), ms(5000), 0);
        assert_eq!((t.at(0), t.at(1), t.at(2)), (ms(5000), ms(5000), ms(2000)), "ticks 0 and 1 start up");
        for l in [1, 300, 2, 3, 250] {
            t.record(1, ms(l));
        }
        assert_eq!(t.median(1), Some(ms(3)));
        assert_eq!(t.at(7), ms(2000), "fast ticks: the floor");
        for _ in 0..10 {
            t.record(1, ms(400));
        }
        assert_eq!(t.median(1), Some(ms(400)));
        assert_eq!(t.at(7), ms(20_000), "a loaded machine: fifty median ticks");
        // the median of 1..=101 in any order is 51
        let mut t = AgentTimeout::new(ms(1), ms(1), 0);
        for i in (1..=101u64).map(|i| (i * 37) % 101 + 1) {
            t.record(1, ms(i));
        }
        assert_eq!(t.median(1), Some(ms(51)));
    }

    #[test]
    fn the_ticks_the_detectors_read_windows_in_get_the_start_up_allowance_and_their_own_median() {
        let ms = Duration::from_millis;
        let mut t = AgentTimeout::new(ms(2000), ms(9000), 300);
        assert_eq!((t.at(299), t.at(300), t.at(301), t.at(600)), (ms(2000), ms(9000), ms(2000), ms(9000)));
        for tick in 1..300 {
            t.record(tick, ms(10));
        }
        t.record(300, ms(1000));
        assert_eq!((t.median(7), t.median(600)), (Some(ms(10)), Some(ms(1000))));
        assert_eq!((t.at(601), t.at(600)), (ms(2000), ms(50_000)));
    }
}
