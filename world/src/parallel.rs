//! When a tick's per-robot work is split over threads, and into how many pieces.
//!
//! Sensing and the agents' steps are pure per robot: each reads the tick's shared state
//! and writes only its own robot's slot (its observation, its noise stream, its command),
//! so any split, over any number of threads, gives the same results bit for bit. Splitting
//! pays only in large swarms: a small swarm's tick is shorter than waking a thread.
//!
//! The threads are those of the rayon pool the caller runs in: all cores by default, one
//! inside `rayon::ThreadPoolBuilder::new().num_threads(1).build()?.install(..)`.

/// The fewest robots for which a tick's work is split.
pub const PARALLEL_FROM: usize = 256;

/// The length of the pieces the work of `n` robots is cut into over the current rayon
/// pool's threads (a few per thread, so that a thread that finishes early takes another),
/// or `None` to run it in this thread.
///
/// ```
/// use swarm_world::parallel::chunk_len;
/// assert_eq!(chunk_len(10), None);
/// let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
/// assert_eq!(one.install(|| chunk_len(5000)), None);
/// let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
/// assert_eq!(two.install(|| chunk_len(5000)), Some(625));
/// ```
pub fn chunk_len(n: usize) -> Option<usize> {
    let threads = rayon::current_num_threads();
    (threads > 1 && n >= PARALLEL_FROM).then(|| n.div_ceil(4 * threads))
}

/// The pieces the work of `n` robots is cut into: their length, and how many there are
/// (one piece of all `n` when the work runs in this thread, none when `n` is 0). Robot `i`
/// is in piece `i / len`.
///
/// ```
/// use swarm_world::parallel::pieces;
/// assert_eq!(pieces(10), (10, 1));
/// assert_eq!(pieces(0).1, 0);
/// let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
/// assert_eq!(two.install(|| pieces(5000)), (625, 8));
/// ```
pub fn pieces(n: usize) -> (usize, usize) {
    let len = chunk_len(n).unwrap_or(n).max(1);
    (len, n.div_ceil(len))
}
