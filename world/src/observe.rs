//! Each slot's observation of a tick: its flags, pose and odometry, and what its sensor
//! finds, made noisy. A slot's observation depends only on the tick's shared state and
//! its own noise stream, so the slots are observed in pieces, over threads for a large
//! swarm ([`crate::parallel`]), with the same result.

use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use swarm_protocol::message::obs_flags;
use swarm_protocol::scenario::NoiseConfig;
use swarm_protocol::{Observation, Radio, RobotId};

use crate::arena::Arena;
use crate::body::{Body, BodyState};
use crate::degradation::SENSOR;
use crate::grid::Grid;
use crate::nearest::Found;
use crate::noise::{self, SensorNoise};
use crate::sensing::{self, sensing_range, Seen};

/// What every slot's observation is made from: the world after the tick's moves.
pub(crate) struct Scene<'a> {
    pub(crate) arena: &'a Arena,
    pub(crate) bodies: &'a [Body],
    pub(crate) slot_body: &'a [usize],
    /// Every body as the sensor sees it, binned in `grid`.
    pub(crate) seen: &'a [Seen],
    /// Each slot's `RESET` flag.
    pub(crate) resets: &'a [bool],
    /// Every slot's radio, if they all have the same one ([`crate::radio::common`]).
    pub(crate) radio: Option<Radio>,
    /// Otherwise each slot's, marked before the observations are made
    /// ([`crate::radio::mark_heard`]).
    pub(crate) radios: &'a [Radio],
    pub(crate) grid: &'a Grid,
    pub(crate) tick: u64,
    pub(crate) radius: f64,
    pub(crate) r_max: f64,
    /// `sensing.nest_min_range`, m.
    pub(crate) nest_min_range: f64,
    pub(crate) gps: bool,
    pub(crate) finite_battery: bool,
}

/// One piece's scratch, kept from tick to tick to avoid allocating.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    /// What one body's sensor found, before the nearest are kept.
    found: Found,
    /// The observations of a run of slots, when they are handed on and not kept.
    run: Vec<Observation>,
}

/// How many slots are observed before their observations are handed on: few enough
/// (some 80 KB) that they are still in the core's cache when their agents read them.
const HANDED_EVERY: usize = 32;

/// One piece of the slots to observe: where its observations go and what it draws on.
struct Piece<'a, P> {
    first: usize,
    len: usize,
    /// Its slots of every slot's observations, if they are kept.
    kept: Option<&'a mut [Observation]>,
    /// Its slots' noise streams, if there is noise.
    rngs: Option<&'a mut [ChaCha8Rng]>,
    scratch: &'a mut Scratch,
    caller: &'a mut P,
}

/// Makes every slot's observation from `scene`, in pieces over the current pool's
/// threads when the swarm is large, and hands every run of consecutive slots' finished
/// observations to `then`, with the first slot's index and that piece's own `P`: one per
/// piece of [`crate::parallel::pieces`]. They are written in `kept` (every slot's, in
/// slot order) if it is given; otherwise each run is made in its piece's scratch, which a
/// swarm's observations would not fit in the cache. `scratch` grows to one per piece.
pub(crate) fn observe_all<P: Send>(
    scene: &Scene<'_>,
    kept: Option<&mut [Observation]>,
    noise: Option<&mut SensorNoise>,
    scratch: &mut Vec<Scratch>,
    pieces: &mut [P],
    then: &(impl Fn(&mut P, usize, &[Observation]) + Sync),
) {
    let n = scene.slot_body.len();
    let (len, count) = crate::parallel::pieces(n);
    assert_eq!(pieces.len(), count, "one piece of the caller's per piece of {len} of {n} slots");
    assert!(kept.as_ref().is_none_or(|k| k.len() == n), "an observation per slot");
    let (config, streams) = noise.map(SensorNoise::streams_mut).unzip();
    scratch.resize_with(scratch.len().max(count), Scratch::default);
    let (mut kept, mut streams) = (kept.map(|k| k.chunks_mut(len)), streams.map(|s| s.chunks_mut(len)));
    let mut work: Vec<Piece<'_, P>> = (scratch.iter_mut().zip(pieces.iter_mut()).enumerate())
        .map(|(k, (scratch, caller))| Piece {
            first: k * len,
            len: len.min(n - k * len),
            kept: kept.as_mut().and_then(Iterator::next),
            rngs: streams.as_mut().and_then(Iterator::next),
            scratch,
            caller,
        })
        .collect();
    if count <= 1 {
        work.iter_mut().for_each(|p| observe_piece(scene, p, config, then));
    } else {
        work.par_iter_mut().for_each(|p| observe_piece(scene, p, config, then));
    }
}

/// The observations of a piece's slots, made noisy with `noise` if there is noise,
/// handed to `then` [`HANDED_EVERY`] at a time.
fn observe_piece<P>(
    scene: &Scene<'_>,
    piece: &mut Piece<'_, P>,
    noise: Option<NoiseConfig>,
    then: &impl Fn(&mut P, usize, &[Observation]),
) {
    let Scratch { found, run } = &mut *piece.scratch;
    for from in (0..piece.len).step_by(HANDED_EVERY) {
        let to = (from + HANDED_EVERY).min(piece.len);
        let block = match piece.kept.as_deref_mut() {
            Some(kept) => &mut kept[from..to],
            None => {
                // grown once: a piece's short last run must not shrink it for the next tick
                if run.len() < HANDED_EVERY {
                    run.resize(HANDED_EVERY, Observation::empty(0, 0));
                }
                &mut run[..to - from]
            }
        };
        for (k, obs) in block.iter_mut().enumerate() {
            observe_slot(scene, piece.first + from + k, obs, found);
            // Only the copy the agent reads is noisy; the body keeps the ground truth.
            if let (Some(c), Some(rngs)) = (noise, piece.rngs.as_deref_mut()) {
                noise::apply(c, &mut rngs[from + k], obs);
            }
        }
        then(piece.caller, piece.first + from, block);
    }
}

/// Slot `slot`'s observation, but for the radio and the noise.
fn observe_slot(scene: &Scene<'_>, slot: usize, obs: &mut Observation, found: &mut Found) {
    let b = scene.slot_body[slot];
    let body = &scene.bodies[b];
    obs.tick = scene.tick;
    obs.robot = slot as RobotId;
    let mut flags = if scene.resets[slot] { obs_flags::RESET } else { 0 };
    if body.maintenance {
        flags |= obs_flags::MAINTENANCE;
    }
    if scene.arena.in_base(&body.pos) {
        flags |= obs_flags::IN_BASE;
    }
    if body.carrying {
        flags |= obs_flags::CARRYING;
    }
    if scene.gps {
        flags |= obs_flags::GPS;
    }
    if body.state != BodyState::Active || (scene.finite_battery && body.battery <= 0.0) {
        flags |= obs_flags::IMMOBILE;
    }
    obs.flags = flags;
    obs.pose = [body.pos.x, body.pos.y, body.heading.theta];
    obs.odometry = body.odometry;
    obs.power = body.power;
    obs.radio = match scene.radio {
        Some(all) => all,
        None => scene.radios[slot],
    };
    let ranges = if body.solid() {
        let r = sensing_range(scene.r_max, body.coefficients.get(SENSOR));
        sensing::Ranges { bodies: r, nests: r.max(scene.nest_min_range) }
    } else {
        sensing::Ranges::all(0.0)
    };
    let around = sensing::Around { bodies: scene.seen, grid: scene.grid, me: b };
    sensing::sense(scene.arena, &around, body.heading, scene.radius, ranges, obs, found);
}
