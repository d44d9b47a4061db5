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
    /// otherwise the radios are marked after the observations
    /// ([`crate::radio::mark_heard`]).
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

/// Fills `observations` (every slot's, in slot order) from `scene`, in pieces over the
/// current pool's threads when the swarm is large. `scratch` grows to one per piece.
pub(crate) fn observe_all(
    scene: &Scene<'_>,
    observations: &mut [Observation],
    noise: Option<&mut SensorNoise>,
    scratch: &mut Vec<Scratch>,
) {
    let n = observations.len();
    let noise = noise.map(SensorNoise::streams_mut);
    let Some(len) = crate::parallel::chunk_len(n) else {
        scratch.resize_with(scratch.len().max(1), Scratch::default);
        return observe_piece(scene, 0, observations, noise, &mut scratch[0]);
    };
    scratch.resize_with(scratch.len().max(n.div_ceil(len)), Scratch::default);
    let pieces = observations.par_chunks_mut(len).zip(scratch.par_iter_mut()).enumerate();
    match noise {
        Some((c, streams)) => pieces
            .zip(streams.par_chunks_mut(len))
            .for_each(|((k, (obs, s)), rngs)| observe_piece(scene, k * len, obs, Some((c, rngs)), s)),
        None => pieces.for_each(|(k, (obs, s))| observe_piece(scene, k * len, obs, None, s)),
    }
}

/// The observations of slots `first..first + observations.len()`, with their noise
/// streams (as many) if there is noise.
fn observe_piece(
    scene: &Scene<'_>,
    first: usize,
    observations: &mut [Observation],
    mut noise: Option<(NoiseConfig, &mut [ChaCha8Rng])>,
    scratch: &mut Scratch,
) {
    for (k, obs) in observations.iter_mut().enumerate() {
        let slot = first + k;
        observe_slot(scene, slot, obs, scratch);
        // Only the copy the agent reads is noisy; the body keeps the ground truth.
        if let Some((c, rngs)) = noise.as_mut() {
            noise::apply(*c, &mut rngs[k], obs);
        }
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
