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
    /// Every slot's radio, if they all have the same one ([`crate::radio::common`]);
    /// otherwise the radios are marked before the observations are made
    /// ([`crate::radio::mark_heard`]), and left as they are.
    pub(crate) radio: Option<Radio>,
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
}

/// How many slots are observed before their observations are handed on: few enough
/// (some 80 KB) that they are still in the core's cache when their agents read them.
const HANDED_EVERY: usize = 32;

/// Fills `observations` (every slot's, in slot order) from `scene`, in pieces over the
/// current pool's threads when the swarm is large, and hands every run of consecutive
/// slots' finished observations to `then`, with the first slot's index and that piece's
/// own `P`: one per piece of [`crate::parallel::pieces`]. `scratch` grows to one per piece.
pub(crate) fn observe_all<P: Send>(
    scene: &Scene<'_>,
    observations: &mut [Observation],
    noise: Option<&mut SensorNoise>,
    scratch: &mut Vec<Scratch>,
    pieces: &mut [P],
    then: &(impl Fn(&mut P, usize, &[Observation]) + Sync),
) {
    let n = observations.len();
    let (len, count) = crate::parallel::pieces(n);
    assert_eq!(pieces.len(), count, "one piece of the caller's per piece of {len} of {n} slots");
    let noise = noise.map(SensorNoise::streams_mut);
    scratch.resize_with(scratch.len().max(count), Scratch::default);
    if count <= 1 {
        let Some(piece) = pieces.first_mut() else { return };
        return observe_piece(scene, 0, observations, noise, &mut scratch[0], piece, then);
    }
    let pieces = observations.par_chunks_mut(len).zip(scratch.par_iter_mut()).zip(pieces.par_iter_mut());
    let pieces = pieces.enumerate();
    match noise {
        Some((c, streams)) => {
            pieces.zip(streams.par_chunks_mut(len)).for_each(|((k, ((obs, s), p)), rngs)| {
                observe_piece(scene, k * len, obs, Some((c, rngs)), s, p, then)
            })
        }
        None => pieces.for_each(|(k, ((obs, s), p))| observe_piece(scene, k * len, obs, None, s, p, then)),
    }
}

/// The observations of slots `first..first + observations.len()`, with their noise
/// streams (as many) if there is noise, handed to `then` [`HANDED_EVERY`] at a time.
fn observe_piece<P>(
    scene: &Scene<'_>,
    first: usize,
    observations: &mut [Observation],
    mut noise: Option<(NoiseConfig, &mut [ChaCha8Rng])>,
    scratch: &mut Scratch,
    piece: &mut P,
    then: &impl Fn(&mut P, usize, &[Observation]),
) {
    for (run, block) in observations.chunks_mut(HANDED_EVERY).enumerate() {
        let from = run * HANDED_EVERY;
        for (k, obs) in block.iter_mut().enumerate() {
            observe_slot(scene, first + from + k, obs, scratch);
            // Only the copy the agent reads is noisy; the body keeps the ground truth.
            if let Some((c, rngs)) = noise.as_mut() {
                noise::apply(*c, &mut rngs[from + k], obs);
            }
        }
        then(piece, first + from, block);
    }
}

/// Slot `slot`'s observation, but for the radio and the noise.
fn observe_slot(scene: &Scene<'_>, slot: usize, obs: &mut Observation, scratch: &mut Scratch) {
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
    if let Some(radio) = scene.radio {
        obs.radio = radio;
    }
    let ranges = if body.solid() {
        let r = sensing_range(scene.r_max, body.coefficients.get(SENSOR));
        sensing::Ranges { bodies: r, nests: r.max(scene.nest_min_range) }
    } else {
        sensing::Ranges::all(0.0)
    };
    let around = sensing::Around { bodies: scene.seen, grid: scene.grid, me: b };
    sensing::sense(scene.arena, &around, body.heading, scene.radius, ranges, obs, &mut scratch.found);
}
