//! A POSIX shared-memory segment of one fixed `#[repr(C)]` layout, what the peer boards
//! ([`super::board_segment`]) and the robots' channels ([`super::channel_segment`]) lie
//! in: its creation (0600, under the run's prefix, removed when its creator drops it),
//! its mappings (read-write, or read-only for a reader that must not write), the header
//! that makes a mapping refuse a segment of another layout or robot, and the slot with a
//! sequence number (a seqlock) a value of one writer and many readers lies in.
//!
//! Why segments of our own and not iceoryx2 services: an iceoryx2 node keeps a tag file
//! for every service it opens and every port it makes, so a port per pair of processes
//! costs files in /dev/shm and about 100 us to open. A mapping costs no file and no
//! descriptor once made, opens in tens of microseconds
//! (`cargo bench -p swarm-orchestrator --bench board`), and a read writes nothing.
//!
//! ```
//! use swarm_orchestrator::ipc::shm::Slot;
//! let slot = Slot::new(7u64);
//! assert_eq!(slot.load(), Some(7));
//! ```

use std::cell::UnsafeCell;
use std::ffi::CString;
use std::marker::PhantomData;
use std::mem::MaybeUninit;
use std::ptr::NonNull;
use std::sync::atomic::{fence, AtomicU64, Ordering};

use swarm_protocol::RobotId;

use super::error::IpcError;

/// The tick of a slot never written, in every layout whose values carry a tick.
pub const NEVER: u64 = u64::MAX;

/// How many times a read retries a slot its writer is writing: under lockstep a slot
/// is never written while it is read, so only a misbehaving or killed writer gets here.
const READ_TRIES: u32 = 64;

/// One value and its sequence number: odd while its writer writes it. Aligned to a cache
/// line, so a slot being written and one being read share none.
#[repr(C, align(64))]
pub struct Slot<T> {
    seq: AtomicU64,
    value: UnsafeCell<T>,
}

impl<T: Copy> Slot<T> {
    /// A slot holding `v`, in this process's memory (segments initialise theirs by
    /// `Slot::store`).
    pub fn new(v: T) -> Self {
        Self { seq: AtomicU64::new(0), value: UnsafeCell::new(v) }
    }

    /// The value, as its writer last wrote it whole; `None` if its writer was still
    /// writing it after `READ_TRIES` tries (a writer killed mid-write).
    pub fn load(&self) -> Option<T> {
        let mut v = MaybeUninit::<T>::uninit();
        // SAFETY: the copy wrote the whole value when `read_with` returns true.
        self.read_with(|src| unsafe { std::ptr::copy_nonoverlapping(src, v.as_mut_ptr(), 1) })
            .then(|| unsafe { v.assume_init() })
    }

    /// The `u64` at byte `offset` of the value (a field's `offset_of!`), as its writer
    /// last wrote the value whole: a reader that decides by one field (a tick) whether it
    /// wants a large value copies that field alone first. `None` if the writer was still
    /// writing.
    ///
    /// # Panics
    /// If the field does not lie within the value, aligned.
    pub fn load_u64_at(&self, offset: usize) -> Option<u64> {
        assert!(offset.is_multiple_of(8) && offset + 8 <= size_of::<T>(), "no u64 at byte {offset}");
        assert!(align_of::<T>() >= 8, "a value aligned to fewer than 8 bytes");
        let mut v = 0;
        // SAFETY: an aligned u64 lies at `offset` within the value (asserted above).
        self.read_with(|src| v = unsafe { src.cast::<u8>().add(offset).cast::<u64>().read() }).then_some(v)
    }

    /// [`Self::load`] into `out`, with no copy between: what a reader of large values
    /// (windows) uses. False, and `out` unspecified, if the writer was still writing.
    pub fn load_into(&self, out: &mut T) -> bool {
        // SAFETY: `out` is valid for one `T`.
        self.read_with(|src| unsafe { std::ptr::copy_nonoverlapping(src, out, 1) })
    }

    /// The value in place, and the sequence number it is lent under, if its writer is not
    /// writing it: for a value too large to copy that, by the protocol, its writer does
    /// not write while it is read (a window, under lockstep). [`Self::unchanged`] tells
    /// after the use whether that held; a writer that broke it may have torn what the
    /// reference showed.
    pub(super) fn lend(&self) -> Option<(&T, u64)> {
        let seq = self.seq.load(Ordering::Acquire);
        // SAFETY: the slot lies in a mapping of the right size and holds plain data; the
        // protocol keeps its writer off it while it is lent, and `unchanged` checks that.
        (seq & 1 == 0).then(|| (unsafe { &*self.value.get() }, seq))
    }

    /// True if no write began since the value was lent under sequence number `seq`.
    pub(super) fn unchanged(&self, seq: u64) -> bool {
        fence(Ordering::Acquire);
        self.seq.load(Ordering::Relaxed) == seq
    }

    /// Runs `copy` on the value's address until it ran while no write did; false if the
    /// writer was still writing after [`READ_TRIES`] tries. `copy` must only copy out:
    /// what it reads may be torn, and is discarded then.
    fn read_with(&self, mut copy: impl FnMut(*const T)) -> bool {
        for _ in 0..READ_TRIES {
            let before = self.seq.load(Ordering::Acquire);
            if before & 1 == 0 {
                // The slot lies in a mapping of the right size (checked when mapped);
                // every bit pattern is a value of the plain-data types segments hold. A
                // copy torn by a concurrent write (another process's, which the compiler
                // cannot see) is discarded below.
                copy(self.value.get());
                fence(Ordering::Acquire);
                if self.seq.load(Ordering::Relaxed) == before {
                    return true;
                }
            }
            std::hint::spin_loop();
        }
        false
    }

    /// Writes `v`: by the slot's one writer, through a writable mapping
    /// ([`Mapping::writable`]).
    pub(super) fn store(&self, v: &T) {
        // SAFETY: `dst` is the slot's value, valid for one `T`.
        self.write_with(|dst| unsafe { std::ptr::write_volatile(dst, *v) });
    }

    /// Runs `write` on the value's address with the sequence number odd, so that no
    /// reader keeps what it reads meanwhile: by the slot's one writer.
    fn write_with(&self, write: impl FnOnce(*mut T)) {
        let s = self.seq.load(Ordering::Relaxed);
        self.seq.store(s.wrapping_add(1), Ordering::Relaxed);
        fence(Ordering::Release);
        // the one writer of this slot; readers check the sequence number
        write(self.value.get());
        self.seq.store(s.wrapping_add(2), Ordering::Release);
    }
}

impl<E: Copy, const K: usize> Slot<[E; K]> {
    /// The first `out.len()` elements (at most `K`) into `out`, as their writer last
    /// wrote them whole: a reader of a long array partly used copies only what is.
    /// False, and `out` unspecified, if the writer was still writing.
    pub fn load_prefix_into(&self, out: &mut [E]) -> bool {
        let n = out.len().min(K);
        // SAFETY: `n` elements lie at the slot's value and fit in `out`.
        self.read_with(|src| unsafe { std::ptr::copy_nonoverlapping(src.cast::<E>(), out.as_mut_ptr(), n) })
    }

    /// The first of the first `n` elements (at most `K`) that `pick` takes, as their
    /// writer last wrote them whole, copying out that one alone: `Some(None)` if none is
    /// taken, `None` if the writer was still writing. `pick` may see a torn element,
    /// whose answer is discarded.
    pub fn load_first(&self, n: usize, pick: impl Fn(&E) -> bool) -> Option<Option<E>> {
        let n = n.min(K);
        let mut found = None;
        let whole = self.read_with(|src| {
            // SAFETY: `n` elements lie at the slot's value; each is read by value.
            found = (0..n).map(|i| unsafe { src.cast::<E>().add(i).read() }).find(|e| pick(e));
        });
        whole.then_some(found)
    }

    /// Writes `v` over the first `v.len()` elements (at most `K`), leaving the others as
    /// they were: a writer of a long array partly used writes only what is. By the slot's
    /// one writer, as [`Self::store`].
    pub(super) fn store_prefix(&self, v: &[E]) {
        let n = v.len().min(K);
        self.write_with(|dst| {
            for (i, e) in v[..n].iter().enumerate() {
                // SAFETY: `n` elements fit in the slot's value.
                unsafe { std::ptr::write_volatile(dst.cast::<E>().add(i), *e) };
            }
        });
    }
}

/// What a segment says of itself, first in every layout: a mapping refuses one of
/// another layout, robot or flags.
#[repr(C, align(64))]
pub struct Header {
    magic: AtomicU64,
    robot: AtomicU64,
    flags: AtomicU64,
    /// 1 once the creator has initialised every slot.
    ready: AtomicU64,
}

/// A layout a segment holds.
pub trait Layout: Sized {
    /// What one is, for errors: `peer board`, `channel`.
    const KIND: &'static str;
    /// What the header's flags say, for errors: `windows`.
    const FLAGS: &'static str;
    /// The layout's version and size: a build of another layout refuses the segment.
    const MAGIC: u64;
    /// The header, first in the layout.
    fn header(&self) -> &Header;
    /// What the segment of robot `robot` is, for errors.
    fn describe(robot: RobotId) -> String {
        format!("the {} of robot {robot}", Self::KIND)
    }
}

/// The name of a segment in /dev/shm for `shm_open`.
fn c_name(name: &str) -> Result<CString, IpcError> {
    CString::new(format!("/{name}")).map_err(|e| IpcError::shared_memory("a segment's name", e))
}

/// One mapping of a segment: its creator's (which removes it when dropped), or another
/// process's, read-write or read-only.
pub struct Mapping<L: Layout> {
    layout: NonNull<L>,
    /// Mapped read-write.
    writable: bool,
    /// The name to unlink when dropped: the creator's alone.
    owned: Option<CString>,
    _layout: PhantomData<L>,
}

// SAFETY: the mapping is process-wide memory; every access goes through atomics or the
// sequence numbers of its slots.
unsafe impl<L: Layout> Send for Mapping<L> {}

impl<L: Layout> Mapping<L> {
    /// Creates segment `name` of robot `robot` (absent before: a segment is created
    /// once), lets `init` write its first values through the creator's mapping, then
    /// marks it ready for others to map.
    pub fn create(
        name: &str,
        robot: RobotId,
        flags: u64,
        init: impl FnOnce(&Self),
    ) -> Result<Self, IpcError> {
        let cname = c_name(name)?;
        // SAFETY: plain system calls on a name of ours; the descriptor is closed below.
        let fd = unsafe {
            libc::shm_open(cname.as_ptr(), libc::O_CREAT | libc::O_EXCL | libc::O_RDWR, 0o600 as libc::mode_t)
        };
        if fd < 0 {
            return Err(os_error::<L>("creating it", robot));
        }
        let sized = unsafe { libc::ftruncate(fd, size_of::<L>() as libc::off_t) } == 0;
        let mapped = sized.then(|| map::<L>(fd, true));
        unsafe { libc::close(fd) };
        let Some(Ok(layout)) = mapped else {
            let e = os_error::<L>("sizing and mapping it", robot);
            unsafe { libc::shm_unlink(cname.as_ptr()) };
            return Err(e);
        };
        // A fresh segment is zeroed, a valid value of every layout's plain data.
        let s = Self { layout, writable: true, owned: Some(cname), _layout: PhantomData };
        let h = s.get().header();
        h.magic.store(L::MAGIC, Ordering::Relaxed);
        h.robot.store(u64::from(robot), Ordering::Relaxed);
        h.flags.store(flags, Ordering::Relaxed);
        init(&s);
        h.ready.store(1, Ordering::Release);
        Ok(s)
    }

    /// Maps segment `name` of robot `robot`, to write or to read; refused if it is not
    /// there yet, not ready, or of another layout, robot or flags.
    pub fn open(name: &str, robot: RobotId, flags: u64, write: bool) -> Result<Self, IpcError> {
        let s = Self::map_ready(name, robot, write)?;
        let h = s.get().header();
        let [magic, of, f] = [&h.magic, &h.robot, &h.flags].map(|v| v.load(Ordering::Relaxed));
        if magic != L::MAGIC || of != u64::from(robot) || f != flags {
            return Err(IpcError::shared_memory(
                &L::describe(robot),
                format!(
                    "made by another build or run (magic {:#x}, robot {}, {} {})",
                    magic,
                    of,
                    L::FLAGS,
                    f
                ),
            ));
        }
        Ok(s)
    }

    /// True if segment `name` of robot `robot` exists and is ready.
    pub fn is_ready(name: &str, robot: RobotId) -> bool {
        Self::map_ready(name, robot, false).is_ok()
    }

    /// Maps segment `name` once its creator has made it ready, its header not yet
    /// checked.
    fn map_ready(name: &str, robot: RobotId, write: bool) -> Result<Self, IpcError> {
        let cname = c_name(name)?;
        let flags = if write { libc::O_RDWR } else { libc::O_RDONLY };
        // SAFETY: plain system calls; the descriptor is closed below.
        let fd = unsafe { libc::shm_open(cname.as_ptr(), flags, 0) };
        if fd < 0 {
            return Err(os_error::<L>("opening it", robot));
        }
        let mut st: libc::stat = unsafe { std::mem::zeroed() };
        let size_ok = unsafe { libc::fstat(fd, &mut st) } == 0 && st.st_size as usize == size_of::<L>();
        let mapped = size_ok.then(|| map::<L>(fd, write));
        unsafe { libc::close(fd) };
        let layout = match mapped {
            Some(Ok(l)) => l,
            Some(Err(e)) => return Err(e),
            None => {
                return Err(IpcError::shared_memory(
                    &L::describe(robot),
                    format!("its size is {} bytes, not {}", st.st_size, size_of::<L>()),
                ))
            }
        };
        let s = Self { layout, writable: write, owned: None, _layout: PhantomData };
        if s.get().header().ready.load(Ordering::Acquire) != 1 {
            return Err(IpcError::shared_memory(&L::describe(robot), "not ready yet"));
        }
        Ok(s)
    }

    /// The layout, to read.
    pub fn get(&self) -> &L {
        // SAFETY: mapped whole (its size checked) for as long as `self` lives.
        unsafe { self.layout.as_ref() }
    }

    /// The layout, to write: panics on a read-only mapping, which would fault.
    pub fn writable(&self) -> &L {
        assert!(self.writable, "a {} mapped read-only is written", L::KIND);
        self.get()
    }
}

fn os_error<L: Layout>(what: &str, robot: RobotId) -> IpcError {
    IpcError::shared_memory(&format!("{} ({what})", L::describe(robot)), std::io::Error::last_os_error())
}

fn map<L>(fd: libc::c_int, write: bool) -> Result<NonNull<L>, IpcError> {
    let prot = if write { libc::PROT_READ | libc::PROT_WRITE } else { libc::PROT_READ };
    // SAFETY: a shared mapping of the whole segment, unmapped when its `Mapping` drops.
    let p = unsafe { libc::mmap(std::ptr::null_mut(), size_of::<L>(), prot, libc::MAP_SHARED, fd, 0) };
    if p == libc::MAP_FAILED {
        return Err(IpcError::shared_memory("a segment's mapping", std::io::Error::last_os_error()));
    }
    NonNull::new(p.cast()).ok_or_else(|| IpcError::shared_memory("a segment's mapping", "null"))
}

impl<L: Layout> Drop for Mapping<L> {
    fn drop(&mut self) {
        // SAFETY: the mapping made in `map`, of this size; no reference outlives `self`.
        unsafe { libc::munmap(self.layout.as_ptr().cast(), size_of::<L>()) };
        if let Some(name) = &self.owned {
            unsafe { libc::shm_unlink(name.as_ptr()) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slot_being_written_is_not_read_and_the_last_whole_write_is() {
        let slot = Slot::new([1u64; 4]);
        slot.store(&[2; 4]);
        assert_eq!(slot.load(), Some([2; 4]));
        let mut out = [0; 4];
        assert!(slot.load_into(&mut out) && out == [2; 4]);
        // a writer stopped mid-write (odd sequence number): its readers give up
        let seq = slot.seq.load(Ordering::Relaxed);
        slot.seq.store(seq + 1, Ordering::Relaxed);
        assert_eq!(slot.load(), None);
        slot.seq.store(seq + 2, Ordering::Relaxed);
        assert_eq!(slot.load(), Some([2; 4]));
        // lent in place: whole until a write begins
        let (value, lent) = slot.lend().unwrap();
        assert_eq!(*value, [2; 4]);
        assert!(slot.unchanged(lent));
        slot.store(&[3; 4]);
        assert!(!slot.unchanged(lent), "a write since the lend is seen");
        slot.seq.store(slot.seq.load(Ordering::Relaxed) + 1, Ordering::Relaxed);
        assert!(slot.lend().is_none(), "a slot being written is not lent");
    }

    #[test]
    fn a_prefix_of_an_array_is_read_alone() {
        let slot = Slot::new([0u64; 4]);
        slot.store(&[5, 6, 7, 8]);
        let mut out = [9; 3];
        assert!(slot.load_prefix_into(&mut out[..2]));
        assert_eq!(out, [5, 6, 9]);
        slot.store_prefix(&[1, 7]);
        assert_eq!(slot.load(), Some([1, 7, 7, 8]), "the elements past the prefix stay");
        assert_eq!(slot.load_first(4, |&e| e == 7), Some(Some(7)));
        assert_eq!(slot.load_first(4, |&e| e > 7), Some(Some(8)));
        assert_eq!(slot.load_first(3, |&e| e > 7), Some(None), "only the first n are looked at");
        let seq = slot.seq.load(Ordering::Relaxed);
        slot.seq.store(seq + 1, Ordering::Relaxed);
        assert_eq!(slot.load_first(4, |_| true), None, "a slot being written is not read");
    }

    #[test]
    fn one_field_is_read_alone_by_its_offset() {
        #[derive(Clone, Copy)]
        #[repr(C)]
        struct Ticked {
            flags: u32,
            tick: u64,
            rest: [u8; 100],
        }
        let slot = Slot::new(Ticked { flags: 1, tick: 0, rest: [0; 100] });
        slot.store(&Ticked { flags: 2, tick: 41, rest: [7; 100] });
        assert_eq!(slot.load_u64_at(std::mem::offset_of!(Ticked, tick)), Some(41));
        let seq = slot.seq.load(Ordering::Relaxed);
        slot.seq.store(seq + 1, Ordering::Relaxed);
        assert_eq!(slot.load_u64_at(8), None, "a slot being written is not read");
        let past = std::panic::catch_unwind(|| Slot::new([0u64; 2]).load_u64_at(16));
        assert!(past.is_err(), "no field past the value");
    }
}
