//! The memory of one peer board: a POSIX shared-memory segment the world creates, its
//! robot's agent maps to write and every other agent maps read-only, with each message
//! in a slot of its own guarded by a sequence number (a seqlock).
//!
//! Why a segment of our own ([`super::shm`]) and not an iceoryx2 blackboard: reading k
//! blackboards cost an agent 2 k files in /dev/shm (127,498 files at N = 1000 under
//! local exchange) and about 100 us to open one, and each read made a compare-and-swap
//! on a cache line every reader of the board shares.
//!
//! The segment lives in /dev/shm under the run's prefix (`sw_<run id>_`), so the run's
//! clean-up and its owner-only checks find it as they find iceoryx2's own; it is created
//! 0600. Readers map it `PROT_READ`: a reader cannot write another robot's board.
//!
//! ```
//! use swarm_orchestrator::ipc::board_segment::Segment;
//! use swarm_orchestrator::ipc::board_beacon::BeaconHead;
//! let prefix = format!("sw_doc{}_", std::process::id());
//! let board = Segment::create(&prefix, 3, false).unwrap();
//! let writer = Segment::open(&prefix, 3, false, true).unwrap();
//! let reader = Segment::open(&prefix, 3, false, false).unwrap();
//! assert_eq!(reader.heads()[1].load().unwrap().tick, u64::MAX, "never written");
//! writer.store_head(1, &BeaconHead::empty(7, 3));
//! assert_eq!(reader.heads()[1].load().unwrap().tick, 7);
//! assert!(Segment::is_ready(&prefix, 3));
//! drop(board);
//! assert!(!Segment::is_ready(&prefix, 3), "its creator removes it");
//! ```

use swarm_protocol::message::SensedLink;
use swarm_protocol::{BehaviouralWindow, RobotId};

use super::board_beacon::{BeaconHead, Links};
use super::error::IpcError;
use super::names;
use super::shm::{Header, Layout, Mapping};
pub use super::shm::{Slot, NEVER};

/// A board's memory: the beacon's head, its links ([`super::board_beacon`]) and the
/// window, each of even and odd ticks.
#[repr(C)]
pub struct BoardLayout {
    header: Header,
    heads: [Slot<BeaconHead>; 2],
    links: [Slot<Links>; 2],
    windows: [Slot<BehaviouralWindow>; 2],
}

impl Layout for BoardLayout {
    const KIND: &'static str = "peer board";
    const FLAGS: &'static str = "windows";
    const MAGIC: u64 = 0x5357_4244_0003_0000 ^ size_of::<BoardLayout>() as u64;
    fn header(&self) -> &Header {
        &self.header
    }
}

/// One mapping of a board: the world's (which removes it when dropped), its writer's or
/// a reader's.
pub struct Segment(Mapping<BoardLayout>);

impl Segment {
    /// Creates robot `robot`'s board in the run of `prefix` (the world, or a domain's
    /// gateway), every slot never written, and keeps it until dropped.
    pub fn create(prefix: &str, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        let m = Mapping::create(
            &names::peer_board(prefix, robot),
            robot,
            u64::from(windows),
            |m: &Mapping<BoardLayout>| {
                let l = m.writable();
                for p in 0..2 {
                    l.heads[p].store(&BeaconHead::empty(NEVER, robot));
                    if windows {
                        l.windows[p].store(&BehaviouralWindow::empty(NEVER, robot));
                    }
                }
            },
        )?;
        Ok(Self(m))
    }

    /// Maps robot `robot`'s board of the run of `prefix`, to write (its agent) or to
    /// read; refused if it is not there yet, not ready, or of another layout.
    pub fn open(prefix: &str, robot: RobotId, windows: bool, write: bool) -> Result<Self, IpcError> {
        Ok(Self(Mapping::open(&names::peer_board(prefix, robot), robot, u64::from(windows), write)?))
    }

    /// True if robot `robot`'s board of the run of `prefix` exists and is ready.
    pub fn is_ready(prefix: &str, robot: RobotId) -> bool {
        Mapping::<BoardLayout>::is_ready(&names::peer_board(prefix, robot), robot)
    }

    /// The beacon heads, of even and odd ticks.
    pub fn heads(&self) -> &[Slot<BeaconHead>; 2] {
        &self.0.get().heads
    }

    /// The beacons' links, of even and odd ticks.
    pub fn links(&self) -> &[Slot<Links>; 2] {
        &self.0.get().links
    }

    /// The windows, of even and odd ticks (never written in runs without them).
    pub fn windows(&self) -> &[Slot<BehaviouralWindow>; 2] {
        &self.0.get().windows
    }

    /// Writes the beacon head of tick parity `p`; a writable mapping only.
    pub fn store_head(&self, p: usize, v: &BeaconHead) {
        self.0.writable().heads[p].store(v);
    }

    /// Writes the beacon's links of tick parity `p`, only those it has; a writable
    /// mapping only.
    pub fn store_links(&self, p: usize, v: &[SensedLink]) {
        self.0.writable().links[p].store_prefix(v);
    }

    /// Writes the window of tick parity `p`; a writable mapping only.
    pub fn store_window(&self, p: usize, v: &BehaviouralWindow) {
        self.0.writable().windows[p].store(v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prefix(test: &str) -> String {
        format!("sw_unit{}{test}_", std::process::id())
    }

    #[test]
    fn a_window_is_read_as_written_and_a_fresh_board_never_written() {
        let p = prefix("window");
        let _board = Segment::create(&p, 0, true).unwrap();
        let (w, r) = (Segment::open(&p, 0, true, true).unwrap(), Segment::open(&p, 0, true, false).unwrap());
        assert_eq!(r.windows()[0].load().map(|w| w.tick), Some(NEVER));
        let mut window = BehaviouralWindow::empty(5, 0);
        window.len = 3;
        window.sensor[2] = 0.25;
        w.store_window(1, &window);
        let mut read = BehaviouralWindow::empty(NEVER, 9);
        assert!(r.windows()[1].load_into(&mut read));
        assert_eq!(read, window);
    }

    #[test]
    #[should_panic(expected = "mapped read-only")]
    fn a_reader_cannot_write_the_board() {
        let p = prefix("readonly");
        let _board = Segment::create(&p, 1, false).unwrap();
        Segment::open(&p, 1, false, false).unwrap().store_head(0, &BeaconHead::empty(3, 1));
    }

    #[test]
    fn a_board_of_another_robot_layout_or_none_is_refused_naming_it() {
        let p = prefix("refuse");
        let _board = Segment::create(&p, 4, false).unwrap();
        let msg = |r: Result<Segment, IpcError>| r.err().map(|e| e.to_string()).unwrap_or_default();
        let other = msg(Segment::open(&p, 4, true, false));
        assert!(other.contains("robot 4") && other.contains("windows 0"), "{other}");
        let missing = msg(Segment::open(&p, 5, false, false));
        assert!(missing.contains("robot 5") && missing.contains("opening it"), "{missing}");
        assert!(Segment::create(&p, 4, false).is_err(), "a board is created once");
        assert!(Segment::is_ready(&p, 4) && !Segment::is_ready(&p, 5));
    }
}
