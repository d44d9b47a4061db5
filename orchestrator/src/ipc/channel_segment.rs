//! A robot's channel to the world: one shared-memory segment ([`super::shm`]) per robot
//! that carries its observations down (the world writes them, its agent reads them)
//! and its commands up (its agent writes them, the world takes them).
//!
//! - Observations lie in two slots by tick parity, each with a sequence number: under
//!   lockstep the world writes the observation of `t + 1` only after the command of
//!   `t`, so a reader that has read `t` finds `t + 1` in the other slot, and the slot it
//!   is written over is one already read. A reader keeps the tick it wants next, so one
//!   wake-up may answer two ticks, and a stale wake-up answers none.
//! - Commands lie in a queue of [`COMMANDS`] with one writer and one taker (a ring with
//!   two counters): a robot sends one command per tick, plus its hello; room for more
//!   lets a misbehaving sender's extra commands arrive within their tick, so the world
//!   refuses and counts them instead of never seeing them.
//!
//! - The doorbell its agent sleeps on ([`super::doorbell`]): the world rings it after
//!   each observation, and to ask the agent to stop (a flag beside it).
//!
//! Why not iceoryx2 publish-subscribe: a service per robot and direction cost 25 files
//! in /dev/shm per robot with their ports and nodes' tags (25,000 at N = 1000), and
//! its code was about a quarter of an agent's CPU per tick at N = 200.
//!
//! Both sides map the segment read-write: an agent can write over its own
//! observations (which only misleads itself) and the queue's counters, which the taker
//! bounds; whatever comes out of the queue the world checks as it would any command.
//!
//! ```
//! use swarm_orchestrator::ipc::channel_segment::Channel;
//! use swarm_protocol::{Command, Observation};
//! let prefix = format!("sw_chdoc{}_", std::process::id());
//! let world = Channel::create(&prefix, 2).unwrap();
//! let agent = Channel::open(&prefix, 2).unwrap();
//! let mut next = 0;
//! assert!(agent.next_observation(&mut next).is_none(), "nothing written yet");
//! world.publish(&Observation::empty(0, 2));
//! assert_eq!(agent.next_observation(&mut next).map(|o| o.tick), Some(0));
//! assert_eq!(next, 1);
//! assert!(agent.send(&Command::idle(0, 2)));
//! assert_eq!(world.take().map(|c| c.tick), Some(0));
//! assert!(world.take().is_none());
//! ```

use std::cell::UnsafeCell;
use std::mem::offset_of;
use std::sync::atomic::{AtomicU64, Ordering};

use swarm_protocol::{Command, Observation, RobotId};

use super::doorbell::Doorbell;
use super::error::IpcError;
use super::names;
use super::shm::{Header, Layout, Mapping, Slot, NEVER};

/// How many commands the queue holds: one per tick in lockstep, the hello before the
/// first, and room for a sender that misbehaves.
pub const COMMANDS: usize = 8;

/// A counter on a cache line of its own: the writer's and the taker's do not share one.
#[repr(C, align(64))]
struct Counter(AtomicU64);

/// A channel's memory.
#[repr(C)]
pub struct ChannelLayout {
    header: Header,
    /// What its agent sleeps on.
    bell: Doorbell,
    /// 1 once the world has asked its agent to stop.
    stop: Counter,
    observations: [Slot<Observation>; 2],
    /// Commands written so far (the writer's).
    sent: Counter,
    /// Commands taken so far (the taker's).
    taken: Counter,
    commands: [UnsafeCell<Command>; COMMANDS],
}

impl Layout for ChannelLayout {
    const KIND: &'static str = "channel";
    const FLAGS: &'static str = "flags";
    const MAGIC: u64 = 0x5357_4348_0001_0000 ^ size_of::<ChannelLayout>() as u64;
    fn header(&self) -> &Header {
        &self.header
    }
}

/// One mapping of robot `robot`'s channel: the creator's (the world, or a domain's
/// gateway; it removes the segment when dropped), or its agent's (or the world's
/// gateway's, for a robot of another domain).
pub struct Channel(Mapping<ChannelLayout>);

impl Channel {
    /// Creates robot `robot`'s channel in the run of `prefix`, no observation written and
    /// no command queued.
    pub fn create(prefix: &str, robot: RobotId) -> Result<Self, IpcError> {
        let m = Mapping::create(&names::channel(prefix, robot), robot, 0, |m: &Mapping<ChannelLayout>| {
            for slot in &m.writable().observations {
                slot.store(&Observation::empty(NEVER, robot));
            }
        })?;
        Ok(Self(m))
    }

    /// Maps robot `robot`'s channel of the run of `prefix`; refused if it is not there
    /// yet, not ready, or of another layout or robot.
    pub fn open(prefix: &str, robot: RobotId) -> Result<Self, IpcError> {
        Ok(Self(Mapping::open(&names::channel(prefix, robot), robot, 0, true)?))
    }

    /// Writes observation `o` (the world's side), over the one of two ticks before, and
    /// rings the agent's doorbell.
    pub fn publish(&self, o: &Observation) {
        let l = self.0.writable();
        l.observations[(o.tick & 1) as usize].store(o);
        l.bell.ring();
    }

    /// Asks the agent to stop (the world's side), and rings its doorbell.
    pub fn ask_to_stop(&self) {
        let l = self.0.writable();
        l.stop.0.store(1, Ordering::SeqCst);
        l.bell.ring();
    }

    /// True once the world has asked the agent to stop.
    pub fn stop_asked(&self) -> bool {
        self.0.get().stop.0.load(Ordering::SeqCst) == 1
    }

    /// The doorbell the agent sleeps on.
    pub fn bell(&self) -> &Doorbell {
        &self.0.get().bell
    }

    /// The earliest observation of tick `*next` or later there is, and `*next` past it;
    /// `None` if there is none yet (or its writer was killed writing it).
    pub fn next_observation(&self, next: &mut u64) -> Option<Observation> {
        let slots = &self.0.get().observations;
        // An observation is 2.7 kB: its tick alone decides whether it is copied out.
        let tick_of = |s: &Slot<Observation>| s.load_u64_at(offset_of!(Observation, tick));
        let fresh = |t: &u64| *t != NEVER && *t >= *next;
        // the common case first: the tick wanted is there, the other slot is not read
        let wanted = (*next & 1) as usize;
        let mut ticks = [None; 2];
        ticks[wanted] = tick_of(&slots[wanted]);
        let earliest = if ticks[wanted] == Some(*next) {
            wanted
        } else {
            ticks[1 - wanted] = tick_of(&slots[1 - wanted]);
            match (ticks[0].filter(fresh), ticks[1].filter(fresh)) {
                (Some(a), Some(b)) => usize::from(b < a),
                (Some(_), None) => 0,
                (None, Some(_)) => 1,
                (None, None) => return None,
            }
        };
        // written since its tick was read (not under lockstep): looked for again next time
        let o = slots[earliest].load().filter(|o| fresh(&o.tick))?;
        *next = o.tick + 1;
        Some(o)
    }

    /// Queues command `c` (the agent's side, the queue's one writer); false if the queue
    /// is full: the world has not taken the last [`COMMANDS`].
    pub fn send(&self, c: &Command) -> bool {
        let l = self.0.writable();
        let sent = l.sent.0.load(Ordering::Relaxed);
        if sent.wrapping_sub(l.taken.0.load(Ordering::Acquire)) >= COMMANDS as u64 {
            return false;
        }
        // SAFETY: the queue's one writer writes a cell the taker has released (the
        // `taken` counter, acquired above, is past it) and publishes it by `sent` below.
        unsafe { std::ptr::write_volatile(l.commands[sent as usize % COMMANDS].get(), *c) };
        l.sent.0.store(sent.wrapping_add(1), Ordering::Release);
        true
    }

    /// The oldest command queued and not yet taken (the world's side, the queue's one
    /// taker). A writer's counter that claims more than the queue holds is brought back
    /// to the last [`COMMANDS`].
    pub fn take(&self) -> Option<Command> {
        let l = self.0.writable();
        let sent = l.sent.0.load(Ordering::Acquire);
        let mut taken = l.taken.0.load(Ordering::Relaxed);
        if sent == taken {
            return None;
        }
        if sent.wrapping_sub(taken) > COMMANDS as u64 {
            taken = sent.wrapping_sub(COMMANDS as u64);
        }
        // SAFETY: a cell the writer published (`sent`, acquired above, is past it) and
        // writes again only once `taken` below releases it; every bit pattern is a
        // `Command`, which the world checks whatever it holds.
        let c = unsafe { std::ptr::read_volatile(l.commands[taken as usize % COMMANDS].get()) };
        l.taken.0.store(taken.wrapping_add(1), Ordering::Release);
        Some(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prefix(test: &str) -> String {
        format!("sw_chunit{}{test}_", std::process::id())
    }

    #[test]
    fn observations_are_read_in_tick_order_one_or_two_per_wake() {
        let p = prefix("order");
        let (world, agent) = (Channel::create(&p, 1).unwrap(), Channel::open(&p, 1).unwrap());
        let mut next = 0;
        for t in 0..2 {
            world.publish(&Observation::empty(t, 1));
        }
        let got: Vec<u64> =
            std::iter::from_fn(|| agent.next_observation(&mut next)).map(|o| o.tick).collect();
        assert_eq!(got, [0, 1]);
        assert!(agent.next_observation(&mut next).is_none(), "a stale wake-up answers none");
        // a reader behind by more than the two slots takes the earliest still there
        for t in 2..5 {
            world.publish(&Observation::empty(t, 1));
        }
        assert_eq!(agent.next_observation(&mut next).map(|o| o.tick), Some(3));
        assert_eq!(agent.next_observation(&mut next).map(|o| o.tick), Some(4));
    }

    #[test]
    fn an_observation_or_a_stop_request_rings_the_agent() {
        let p = prefix("bell");
        let (world, agent) = (Channel::create(&p, 3).unwrap(), Channel::open(&p, 3).unwrap());
        let seen = agent.bell().rung();
        world.publish(&Observation::empty(0, 3));
        assert!(agent.bell().wait(seen, std::time::Duration::from_secs(1)));
        let seen = agent.bell().rung();
        assert!(!agent.stop_asked());
        world.ask_to_stop();
        assert!(agent.bell().wait(seen, std::time::Duration::from_secs(1)) && agent.stop_asked());
    }

    #[test]
    fn commands_come_out_in_order_and_a_full_queue_refuses_more() {
        let p = prefix("queue");
        let (world, agent) = (Channel::create(&p, 0).unwrap(), Channel::open(&p, 0).unwrap());
        for round in 0..3u64 {
            for t in 0..COMMANDS as u64 {
                assert!(agent.send(&Command::idle(round * 100 + t, 0)));
            }
            assert!(!agent.send(&Command::idle(99, 0)), "full");
            let ticks: Vec<u64> = std::iter::from_fn(|| world.take()).map(|c| c.tick).collect();
            assert_eq!(ticks, (0..COMMANDS as u64).map(|t| round * 100 + t).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_writer_counter_past_the_queue_is_bounded() {
        let p = prefix("bogus");
        let (world, agent) = (Channel::create(&p, 0).unwrap(), Channel::open(&p, 0).unwrap());
        agent.0.writable().sent.0.store(1 << 40, Ordering::Release);
        assert_eq!(std::iter::from_fn(|| world.take()).count(), COMMANDS);
        assert!(agent.send(&Command::idle(1, 0)), "the queue works again");
        assert_eq!(world.take().map(|c| c.tick), Some(1));
    }

    #[test]
    fn a_channel_of_another_robot_or_none_is_refused_naming_it() {
        let p = prefix("refuse");
        let _c = Channel::create(&p, 4).unwrap();
        let e = Channel::open(&p, 5).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("channel of robot 5") && e.contains("opening it"), "{e}");
        assert!(Channel::create(&p, 4).is_err(), "a channel is created once");
    }
}
