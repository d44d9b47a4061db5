//! The memory of one peer board: a POSIX shared-memory segment the world creates, its
//! robot's agent maps to write and every other agent maps read-only, with each message
//! in a slot of its own guarded by a sequence number (a seqlock).
//!
//! Why a segment of our own and not an iceoryx2 blackboard: a blackboard reader is an
//! iceoryx2 port, and a node keeps a tag file for every service it opens and every port
//! it makes, so reading k boards cost an agent 2 k files in /dev/shm (127,498 files at
//! N = 1000 under local exchange) and about 100 us to open one; each read also made a
//! compare-and-swap on a cache line every reader of the board shares. A mapping costs no
//! file and no descriptor once made, opening one takes tens of microseconds
//! (`cargo bench -p swarm-orchestrator --bench board`), and a read writes nothing.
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

use std::cell::UnsafeCell;
use std::ffi::CString;
use std::mem::MaybeUninit;
use std::ptr::NonNull;
use std::sync::atomic::{fence, AtomicU64, Ordering};

use swarm_protocol::{BehaviouralWindow, RobotId};

use super::board_beacon::{BeaconHead, RestLinks};
use super::error::IpcError;
use super::names;

/// The tick of a slot never written.
pub const NEVER: u64 = u64::MAX;

/// How many times a read retries a slot its writer is writing: under lockstep a slot
/// is never written while it is read, so only a misbehaving or killed writer gets here.
const READ_TRIES: u32 = 64;

/// One message of one tick parity, and its sequence number: odd while its writer
/// writes it. Aligned to a cache line, so the slot being written and the one being read
/// share none.
#[repr(C, align(64))]
pub struct Slot<T> {
    seq: AtomicU64,
    value: UnsafeCell<T>,
}

impl<T: Copy> Slot<T> {
    /// The value, as its writer last wrote it whole; `None` if its writer was still
    /// writing it after [`READ_TRIES`] tries (a writer killed mid-write).
    pub fn load(&self) -> Option<T> {
        let mut v = MaybeUninit::<T>::uninit();
        // SAFETY: `copy_to` wrote the whole value when it returns true.
        self.copy_to(v.as_mut_ptr()).then(|| unsafe { v.assume_init() })
    }

    /// [`Self::load`] into `out`, with no copy between: what a reader of large values
    /// (windows) uses. False, and `out` unspecified, if the writer was still writing.
    pub fn load_into(&self, out: &mut T) -> bool {
        self.copy_to(out)
    }

    fn copy_to(&self, out: *mut T) -> bool {
        for _ in 0..READ_TRIES {
            let before = self.seq.load(Ordering::Acquire);
            if before & 1 == 0 {
                // SAFETY: the slot lies in a mapping of the right size (checked when
                // mapped); every bit pattern is a value of the board's plain-data types;
                // `out` is valid for one `T`. A copy torn by a concurrent write (another
                // process's, which the compiler cannot see) is discarded below.
                unsafe { std::ptr::copy_nonoverlapping(self.value.get(), out, 1) };
                fence(Ordering::Acquire);
                if self.seq.load(Ordering::Relaxed) == before {
                    return true;
                }
            }
            std::hint::spin_loop();
        }
        false
    }

    /// Writes `v`: through a writable mapping only ([`Segment::store_head`] and the
    /// others check it), by the board's one writer.
    fn store(&self, v: &T) {
        let s = self.seq.load(Ordering::Relaxed);
        self.seq.store(s.wrapping_add(1), Ordering::Relaxed);
        fence(Ordering::Release);
        // SAFETY: the one writer of this slot; readers check the sequence number.
        unsafe { std::ptr::write_volatile(self.value.get(), *v) };
        self.seq.store(s.wrapping_add(2), Ordering::Release);
    }
}

/// What a segment says of itself: readers refuse one of another layout or robot.
#[repr(C, align(64))]
struct Header {
    magic: u64,
    robot: u64,
    windows: u64,
    /// 1 once the creator has initialised every slot.
    ready: AtomicU64,
}

/// A board's memory: the beacon's head, the rest of its links
/// ([`super::board_beacon`]) and the window, each of even and odd ticks.
#[repr(C)]
struct Layout {
    header: Header,
    heads: [Slot<BeaconHead>; 2],
    rests: [Slot<RestLinks>; 2],
    windows: [Slot<BehaviouralWindow>; 2],
}

/// The layout's version and size: a build of another layout refuses the segment.
const MAGIC: u64 = 0x5357_4244_0001_0000 ^ size_of::<Layout>() as u64;

/// The segment's name for `shm_open`: in /dev/shm, under the run's prefix.
fn shm_name(prefix: &str, robot: RobotId) -> Result<CString, IpcError> {
    CString::new(format!("/{}", names::peer_board(prefix, robot)))
        .map_err(|e| IpcError::shared_memory("a peer board's name", e))
}

fn os_error(what: &str, robot: RobotId) -> IpcError {
    IpcError::shared_memory(
        &format!("the peer board of robot {robot} ({what})"),
        std::io::Error::last_os_error(),
    )
}

/// One mapping of a board: the world's (which removes it when dropped), its writer's or
/// a reader's.
pub struct Segment {
    layout: NonNull<Layout>,
    /// Mapped read-write (the creator and the board's writer).
    writable: bool,
    /// The name to unlink when dropped: the creator's alone.
    owned: Option<CString>,
}

// SAFETY: the mapping is process-wide memory; every access goes through atomics or the
// sequence numbers of its slots.
unsafe impl Send for Segment {}

impl Segment {
    /// Creates robot `robot`'s board in the run of `prefix` (the world, or a domain's
    /// gateway), every slot never written, and keeps it until dropped.
    pub fn create(prefix: &str, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        let name = shm_name(prefix, robot)?;
        // SAFETY: plain system calls on a name of ours; the descriptor is closed below.
        let fd = unsafe {
            libc::shm_open(name.as_ptr(), libc::O_CREAT | libc::O_EXCL | libc::O_RDWR, 0o600 as libc::mode_t)
        };
        if fd < 0 {
            return Err(os_error("creating it", robot));
        }
        let sized = unsafe { libc::ftruncate(fd, size_of::<Layout>() as libc::off_t) } == 0;
        let mapped = sized.then(|| map(fd, true));
        unsafe { libc::close(fd) };
        let Some(Ok(layout)) = mapped else {
            let e = os_error("sizing and mapping it", robot);
            unsafe { libc::shm_unlink(name.as_ptr()) };
            return Err(e);
        };
        // SAFETY: the creator alone has the segment until `ready` is set.
        unsafe {
            let h = &raw mut (*layout.as_ptr()).header;
            (*h).magic = MAGIC;
            (*h).robot = u64::from(robot);
            (*h).windows = u64::from(windows);
        }
        let s = Self { layout, writable: true, owned: Some(name) };
        let l = s.get();
        for p in 0..2 {
            l.heads[p].store(&BeaconHead::empty(NEVER, robot));
            if windows {
                l.windows[p].store(&BehaviouralWindow::empty(NEVER, robot));
            }
        }
        l.header.ready.store(1, Ordering::Release);
        Ok(s)
    }

    /// Maps robot `robot`'s board of the run of `prefix`, to write (its agent) or to
    /// read; refused if it is not there yet, not ready, or of another layout.
    pub fn open(prefix: &str, robot: RobotId, windows: bool, write: bool) -> Result<Self, IpcError> {
        let s = Self::map_ready(prefix, robot, write)?;
        let h = &s.get().header;
        if h.magic != MAGIC || h.robot != u64::from(robot) || h.windows != u64::from(windows) {
            return Err(IpcError::shared_memory(
                &format!("the peer board of robot {robot}"),
                format!(
                    "made by another build or run (magic {:#x}, robot {}, windows {})",
                    h.magic, h.robot, h.windows
                ),
            ));
        }
        Ok(s)
    }

    /// True if robot `robot`'s board of the run of `prefix` exists and is ready.
    pub fn is_ready(prefix: &str, robot: RobotId) -> bool {
        Self::map_ready(prefix, robot, false).is_ok()
    }

    /// Maps robot `robot`'s board of the run of `prefix` once its creator has made it
    /// ready, its layout not yet checked.
    fn map_ready(prefix: &str, robot: RobotId, write: bool) -> Result<Self, IpcError> {
        let name = shm_name(prefix, robot)?;
        let flags = if write { libc::O_RDWR } else { libc::O_RDONLY };
        // SAFETY: plain system calls; the descriptor is closed below.
        let fd = unsafe { libc::shm_open(name.as_ptr(), flags, 0) };
        if fd < 0 {
            return Err(os_error("opening it", robot));
        }
        let mut st: libc::stat = unsafe { std::mem::zeroed() };
        let size_ok = unsafe { libc::fstat(fd, &mut st) } == 0 && st.st_size as usize == size_of::<Layout>();
        let mapped = size_ok.then(|| map(fd, write));
        unsafe { libc::close(fd) };
        let layout = match mapped {
            Some(Ok(l)) => l,
            Some(Err(e)) => return Err(e),
            None => {
                return Err(IpcError::shared_memory(
                    &format!("the peer board of robot {robot}"),
                    format!("its size is {} bytes, not {}", st.st_size, size_of::<Layout>()),
                ))
            }
        };
        let s = Self { layout, writable: write, owned: None };
        if s.get().header.ready.load(Ordering::Acquire) != 1 {
            return Err(IpcError::shared_memory(
                &format!("the peer board of robot {robot}"),
                "not ready yet",
            ));
        }
        Ok(s)
    }

    fn get(&self) -> &Layout {
        // SAFETY: mapped whole (its size checked) for as long as `self` lives.
        unsafe { self.layout.as_ref() }
    }

    /// The beacon heads, of even and odd ticks.
    pub fn heads(&self) -> &[Slot<BeaconHead>; 2] {
        &self.get().heads
    }

    /// The links past the heads', of even and odd ticks.
    pub fn rests(&self) -> &[Slot<RestLinks>; 2] {
        &self.get().rests
    }

    /// The windows, of even and odd ticks (never written in runs without them).
    pub fn windows(&self) -> &[Slot<BehaviouralWindow>; 2] {
        &self.get().windows
    }

    fn writable(&self) -> &Layout {
        assert!(self.writable, "a peer board mapped read-only is written");
        self.get()
    }

    /// Writes the beacon head of tick parity `p`; a writable mapping only.
    pub fn store_head(&self, p: usize, v: &BeaconHead) {
        self.writable().heads[p].store(v);
    }

    /// Writes the rest of the beacon's links of tick parity `p`; a writable mapping only.
    pub fn store_rest(&self, p: usize, v: &RestLinks) {
        self.writable().rests[p].store(v);
    }

    /// Writes the window of tick parity `p`; a writable mapping only.
    pub fn store_window(&self, p: usize, v: &BehaviouralWindow) {
        self.writable().windows[p].store(v);
    }
}

fn map(fd: libc::c_int, write: bool) -> Result<NonNull<Layout>, IpcError> {
    let prot = if write { libc::PROT_READ | libc::PROT_WRITE } else { libc::PROT_READ };
    // SAFETY: a shared mapping of the whole segment, unmapped when its `Segment` drops.
    let p = unsafe { libc::mmap(std::ptr::null_mut(), size_of::<Layout>(), prot, libc::MAP_SHARED, fd, 0) };
    if p == libc::MAP_FAILED {
        return Err(IpcError::shared_memory("a peer board's mapping", std::io::Error::last_os_error()));
    }
    NonNull::new(p.cast()).ok_or_else(|| IpcError::shared_memory("a peer board's mapping", "null"))
}

impl Drop for Segment {
    fn drop(&mut self) {
        // SAFETY: the mapping made in `map`, of this size; no reference outlives `self`.
        unsafe { libc::munmap(self.layout.as_ptr().cast(), size_of::<Layout>()) };
        if let Some(name) = &self.owned {
            unsafe { libc::shm_unlink(name.as_ptr()) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prefix(test: &str) -> String {
        format!("sw_unit{}{test}_", std::process::id())
    }

    #[test]
    fn a_slot_being_written_is_not_read_and_the_last_whole_write_is() {
        let p = prefix("torn");
        let _board = Segment::create(&p, 0, true).unwrap();
        let (w, r) = (Segment::open(&p, 0, true, true).unwrap(), Segment::open(&p, 0, true, false).unwrap());
        let mut window = BehaviouralWindow::empty(5, 0);
        window.len = 3;
        window.sensor[2] = 0.25;
        w.store_window(1, &window);
        let mut read = BehaviouralWindow::empty(NEVER, 9);
        assert!(r.windows()[1].load_into(&mut read));
        assert_eq!(read, window);
        // a writer stopped mid-write (odd sequence number): its readers give up
        let seq = w.heads()[0].seq.load(Ordering::Relaxed);
        w.heads()[0].seq.store(seq + 1, Ordering::Relaxed);
        assert_eq!(r.heads()[0].load(), None);
        w.heads()[0].seq.store(seq + 2, Ordering::Relaxed);
        assert_eq!(r.heads()[0].load().map(|h| (h.tick, h.robot)), Some((NEVER, 0)));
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
