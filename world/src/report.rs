//! The ground truth a recorder or a renderer reads: per body and per slot.

use serde::{Deserialize, Serialize};
use swarm_protocol::RobotId;

use crate::body::{Body, BodyState};

/// What one robot slot did over the trial so far: one entry of the results' `robots`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SlotReport {
    /// The slot.
    pub slot: RobotId,
    /// Resources delivered into the base by this slot (across repairs and replacements).
    pub resources: u32,
    /// Whether the slot's robot was chosen to degrade (the paper's `R*`).
    pub afflicted: bool,
    /// `[d_l, d_r, d_S]` of the slot's current robot (`final_coefficients`, by name).
    #[serde(rename = "final_coefficients", with = "by_name")]
    pub coefficients: [f64; 3],
    /// The per-period drop probabilities of `[d_l, d_r, d_S]` (by name).
    #[serde(with = "by_name")]
    pub probabilities: [f64; 3],
    /// Energy drawn, in units of `P_0`.
    pub energy_used: f64,
    /// Seconds spent stuck (free to move, not waiting, in place beyond the grace time).
    pub seconds_stuck: f64,
    /// The longest time it stayed in place while free to move and not waiting, seconds.
    pub longest_in_place_s: f64,
    /// When a motor coefficient reached 0, seconds.
    pub motor_failed_at_s: Option<f64>,
    /// When `d_S` reached 0, seconds.
    pub sensor_failed_at_s: Option<f64>,
    /// Whether it carries a resource at the end (`carrying_at_end`).
    #[serde(rename = "carrying_at_end")]
    pub carrying: bool,
}

/// `[d_l, d_r, d_S]` written as `{"d_l", "d_r", "d_s"}`: a results file names what it holds.
pub mod by_name {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Named {
        d_l: f64,
        d_r: f64,
        d_s: f64,
    }

    /// Writes `c` by name.
    pub fn serialize<S: Serializer>(c: &[f64; 3], s: S) -> Result<S::Ok, S::Error> {
        Named { d_l: c[0], d_r: c[1], d_s: c[2] }.serialize(s)
    }

    /// Reads `c` by name.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        let n = Named::deserialize(d)?;
        Ok([n.d_l, n.d_r, n.d_s])
    }
}

impl SlotReport {
    /// The report of `slot`, whose current body is `body`, with ticks of `dt` seconds.
    pub(crate) fn of(slot: RobotId, body: &Body, resources: u32, dt: f64) -> Self {
        let secs = |t: Option<u64>| t.map(|t| t as f64 * dt);
        SlotReport {
            slot,
            resources,
            afflicted: body.afflicted,
            coefficients: body.coefficients.all(),
            probabilities: body.probabilities,
            energy_used: body.energy_used,
            seconds_stuck: body.stuck.stuck_ticks as f64 * dt,
            longest_in_place_s: body.stuck.longest_ticks as f64 * dt,
            motor_failed_at_s: secs(body.motor_failed_tick),
            sensor_failed_at_s: secs(body.sensor_failed_tick),
            carrying: body.carrying,
        }
    }
}

/// One body as a recorder or a renderer sees it (ground truth, not an observation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyView {
    /// The body's id: stable for the whole trial and never reused (a replacement is a new
    /// body, a new id), unlike its slot.
    pub id: u32,
    /// The slot whose robot it is, `None` for a shut-down hulk.
    pub slot: Option<RobotId>,
    /// Physical state.
    pub state: BodyState,
    /// `(x, y, theta)`.
    pub pose: [f64; 3],
    /// Measured `(v, omega)` over the last tick.
    pub velocity: [f64; 2],
    /// `[d_l, d_r, d_S]`.
    pub coefficients: [f64; 3],
    /// Sensing range `r`, m.
    pub range: f64,
    /// Carries a resource.
    pub carrying: bool,
    /// Under `T_P`: on its way home for repair.
    pub maintenance: bool,
    /// The controller mode and networked flag its agent reported this tick (slot bodies).
    pub mode: Option<(u32, bool)>,
}

impl BodyView {
    /// The view of body `id`, `b`, which senses within `range` and whose agent reported
    /// `mode`.
    pub(crate) fn of(id: u32, b: &Body, range: f64, mode: Option<(u32, bool)>) -> Self {
        BodyView {
            id,
            slot: b.slot,
            state: b.state,
            pose: [b.pos.x, b.pos.y, b.heading.theta],
            velocity: b.odometry,
            coefficients: b.coefficients.all(),
            range,
            carrying: b.carrying,
            maintenance: b.maintenance,
            mode,
        }
    }
}
