//! The recorded messages, one struct per channel, and their JSON schemas.
//!
//! Floats are rounded on the way out (poses to 0.1 mm, angles to 1e-4 rad) to keep the
//! recording small; recording only observes, so this rounding never reaches the trial.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use swarm_protocol::Scenario;
use swarm_world::{BodyState, BodyView, DetectionRecord, FaultKind, Resolution, World};

use swarm_orchestrator::results::ResolutionCounts;

/// Topic of the arena message.
pub const ARENA_TOPIC: &str = "/arena";
/// Topic of the per-tick body states.
pub const BODIES_TOPIC: &str = "/bodies";
/// Topic of the detections.
pub const DETECTIONS_TOPIC: &str = "/detections";
/// Topic of the resolution counters.
pub const RESOLUTION_TOPIC: &str = "/resolution";

/// Rounds to `1 / scale`.
pub fn round_to(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}

/// A nest: centre and radius, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NestMsg {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Radius, m.
    pub radius: f64,
}

/// `/arena`: the static scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArenaMsg {
    /// Format tag.
    pub format: String,
    /// Arena width, m.
    pub width: f64,
    /// Arena height, m.
    pub height: f64,
    /// The base is the strip `0 <= y <= base_height`.
    pub base_height: f64,
    /// Resource nests.
    pub nests: Vec<NestMsg>,
    /// Wall blocks inside the arena, `[x0, y0, x1, y1]` (the outer walls are the arena's edge).
    pub blocks: Vec<[f64; 4]>,
    /// Robot radius, m.
    pub robot_radius: f64,
    /// Tick length, s.
    pub dt: f64,
    /// Robot slots.
    pub robots: u32,
    /// Run seed.
    pub seed: u64,
    /// The complete scenario.
    pub scenario: Scenario,
}

/// The format tag of [`ArenaMsg::format`].
pub const FORMAT: &str = "swarm-recording/1";

impl ArenaMsg {
    /// The arena of `world`.
    pub fn new(scenario: &Scenario, seed: u64, world: &World) -> Self {
        let a = world.arena();
        Self {
            format: FORMAT.into(),
            width: a.width,
            height: a.height,
            base_height: a.base.y1,
            nests: a
                .nests
                .iter()
                .map(|n| NestMsg { x: n.center.x, y: n.center.y, radius: n.radius })
                .collect(),
            blocks: a.walls[4..].iter().map(|b| [b.mins.x, b.mins.y, b.maxs.x, b.maxs.y]).collect(),
            robot_radius: world.radius(),
            dt: scenario.dt(),
            robots: scenario.trial.robots,
            seed,
            scenario: scenario.clone(),
        }
    }
}

/// A body's physical state, as recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StateMsg {
    /// Driven by its agent.
    Active,
    /// A motor has failed.
    Immobile,
    /// Shut down, left as an obstacle.
    Hulk,
}

/// One body at one tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyMsg {
    /// Its slot, `None` for a hulk.
    pub slot: Option<u32>,
    /// Physical state.
    pub state: StateMsg,
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
    /// Measured speed, m/s.
    pub v: f64,
    /// Measured turn rate, rad/s.
    pub omega: f64,
    /// `[d_l, d_r, d_S]`.
    pub coefficients: [f64; 3],
    /// Sensing range, m.
    pub range: f64,
    /// Carries a resource.
    pub carrying: bool,
    /// Under `T_P`: going home for repair.
    pub maintenance: bool,
    /// Controller mode code (`protocol::ControllerMode`), `None` without an agent.
    pub mode: Option<u32>,
    /// LPF: networked, as its agent reported.
    pub networked: bool,
}

impl BodyMsg {
    /// The recorded form of `b`.
    pub fn new(b: &BodyView) -> Self {
        let state = match b.state {
            BodyState::Immobile => StateMsg::Immobile,
            BodyState::Hulk => StateMsg::Hulk,
            _ => StateMsg::Active,
        };
        let (mode, networked) = match b.mode {
            Some((m, n)) => (Some(m), n),
            None => (None, false),
        };
        Self {
            slot: b.slot,
            state,
            x: round_to(b.pose[0], 1e4),
            y: round_to(b.pose[1], 1e4),
            theta: round_to(b.pose[2], 1e4),
            v: round_to(b.velocity[0], 1e4),
            omega: round_to(b.velocity[1], 1e4),
            coefficients: b.coefficients.map(|c| round_to(c, 1e4)),
            range: round_to(b.range, 1e4),
            carrying: b.carrying,
            maintenance: b.maintenance,
            mode,
            networked,
        }
    }

    /// Controller mode `ReturnToBase`.
    pub fn returning(&self) -> bool {
        self.mode == Some(swarm_protocol::ControllerMode::ReturnToBase as u32)
    }
}

/// `/bodies`: every solid body after one tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameMsg {
    /// The tick.
    pub tick: u64,
    /// Simulated time, s.
    pub t: f64,
    /// Every solid body.
    pub bodies: Vec<BodyMsg>,
}

/// `/detections`: one detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetectionMsg {
    /// When.
    pub tick: u64,
    /// Simulated time, s.
    pub t: f64,
    /// Which slot.
    pub robot: u32,
    /// `motor` or `sensor`.
    pub kind: String,
    /// `min(d_l, d_r)` or `d_S` at the detection.
    pub delta: f64,
    /// `[d_l, d_r, d_S]`.
    pub coefficients: [f64; 3],
    /// The blamed coefficient was still high.
    pub false_detection: bool,
    /// The robot was in the base.
    pub in_base: bool,
}

impl DetectionMsg {
    /// The recorded form of `d`.
    pub fn new(d: &DetectionRecord, dt: f64) -> Self {
        Self {
            tick: d.tick,
            t: d.tick as f64 * dt,
            robot: d.robot,
            kind: match d.kind {
                FaultKind::Motor => "motor".into(),
                FaultKind::Sensor => "sensor".into(),
            },
            delta: d.delta,
            coefficients: d.coefficients,
            false_detection: d.false_detection,
            in_base: d.in_base,
        }
    }
}

/// `/resolution`: the counters, when one of them changes.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResolutionMsg {
    /// The tick.
    pub tick: u64,
    /// The counters so far (the results' own, flattened beside the tick).
    #[serde(flatten)]
    pub counts: ResolutionCounts,
}

impl ResolutionMsg {
    /// The counters of `r` at `tick`.
    pub fn new(r: &Resolution, tick: u64) -> Self {
        Self { tick, counts: ResolutionCounts::of(r) }
    }

    /// True if the counters (not the tick) differ.
    pub fn counters_differ(&self, other: &Self) -> bool {
        self.counts != other.counts
    }
}

fn num() -> Value {
    json!({"type": "number"})
}

fn int() -> Value {
    json!({"type": "integer"})
}

fn triple() -> Value {
    json!({"type": "array", "items": num(), "minItems": 3, "maxItems": 3})
}

/// JSON schema of `/arena`.
pub fn arena_schema() -> Value {
    json!({
        "title": "swarm.Arena", "type": "object",
        "properties": {
            "format": {"type": "string"}, "width": num(), "height": num(), "base_height": num(),
            "nests": {"type": "array", "items": {"type": "object", "properties": {"x": num(), "y": num(), "radius": num()}}},
            "blocks": {"type": "array", "items": {"type": "array", "items": num()}},
            "robot_radius": num(), "dt": num(), "robots": int(), "seed": int(),
            "scenario": {"type": "object"}
        }
    })
}

/// JSON schema of `/bodies`.
pub fn frame_schema() -> Value {
    json!({
        "title": "swarm.Frame", "type": "object",
        "properties": {
            "tick": int(), "t": num(),
            "bodies": {"type": "array", "items": {"type": "object", "properties": {
                "slot": {"type": ["integer", "null"]},
                "state": {"type": "string", "enum": ["active", "immobile", "hulk"]},
                "x": num(), "y": num(), "theta": num(), "v": num(), "omega": num(),
                "coefficients": triple(), "range": num(), "carrying": {"type": "boolean"},
                "maintenance": {"type": "boolean"},
                "mode": {"type": ["integer", "null"], "description": "0 explore, 1 avoid, 2 approach, 3 return to base, 4 wait, 5 stopped"},
                "networked": {"type": "boolean"}
            }}}
        }
    })
}

/// JSON schema of `/detections`.
pub fn detection_schema() -> Value {
    json!({
        "title": "swarm.Detection", "type": "object",
        "properties": {
            "tick": int(), "t": num(), "robot": int(),
            "kind": {"type": "string", "enum": ["motor", "sensor"]},
            "delta": num(), "coefficients": triple(),
            "false_detection": {"type": "boolean"}, "in_base": {"type": "boolean"}
        }
    })
}

/// JSON schema of `/resolution`.
pub fn resolution_schema() -> Value {
    let names = [
        "tick",
        "detections",
        "false_detections",
        "repairs",
        "strandings",
        "shutdowns",
        "removals",
        "replacements",
    ];
    let props: serde_json::Map<String, Value> = names.iter().map(|n| (n.to_string(), int())).collect();
    json!({"title": "swarm.Resolution", "type": "object", "properties": props})
}
