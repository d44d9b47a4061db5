//! The recorded messages, one struct per channel, and their JSON schemas, generated from
//! these types by [`schema_of`] (descriptions from the doc comments, units in them and in
//! an `x-unit` keyword, `required` from every field that is not optional).
//!
//! Floats are rounded on the way out (poses to 0.1 mm, angles to 1e-4 rad) to keep the
//! recording small; recording only observes, so this rounding never reaches the trial.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::Value;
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
/// Topic of the Foxglove 3D scene (see [`super::scene`]).
pub const SCENE_TOPIC: &str = "/scene";
/// Topic of the robots' AAPD repertoires (recorded with the AAPD detector only).
pub const DETECTORS_TOPIC: &str = "/detectors";

/// How long a detection is flagged (a red ring) in frames, the replay and `/scene`, s.
pub const DETECTION_FLAG_S: f64 = 3.0;

/// The JSON schema of `T`, with every subschema inline (viewers need no `$ref`).
pub fn schema_of<T: JsonSchema>() -> Value {
    let generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    generator.into_root_schema_for::<T>().to_value()
}

/// The recording's time of `tick`, ns (MCAP's `log_time`, Foxglove's timestamps).
pub fn time_ns(tick: u64, dt: f64) -> u64 {
    (tick as f64 * dt * 1e9).round() as u64
}

/// Rounds to `1 / scale`.
pub fn round_to(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}

/// A nest: centre and radius, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "swarm.Nest")]
pub struct NestMsg {
    /// Centre x, m.
    #[schemars(extend("x-unit" = "m"))]
    pub x: f64,
    /// Centre y, m.
    #[schemars(extend("x-unit" = "m"))]
    pub y: f64,
    /// Radius, m.
    #[schemars(extend("x-unit" = "m"))]
    pub radius: f64,
}

/// `/arena`: the static scene, written once at time 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "swarm.Arena")]
pub struct ArenaMsg {
    /// Format tag, `swarm-recording/2`.
    pub format: String,
    /// Arena width (x extent), m; the arena is `[0, width] x [0, height]`, walled all round.
    #[schemars(extend("x-unit" = "m"))]
    pub width: f64,
    /// Arena height (y extent), m.
    #[schemars(extend("x-unit" = "m"))]
    pub height: f64,
    /// The base, `[x0, y0, x1, y1]`, m.
    #[schemars(extend("x-unit" = "m"))]
    pub base: [f64; 4],
    /// Resource nests.
    pub nests: Vec<NestMsg>,
    /// Wall blocks inside the arena, `[x0, y0, x1, y1]`, m (the outer walls are the arena's edge).
    #[schemars(extend("x-unit" = "m"))]
    pub blocks: Vec<[f64; 4]>,
    /// Robot radius, m.
    #[schemars(extend("x-unit" = "m"))]
    pub robot_radius: f64,
    /// Tick length, s.
    #[schemars(extend("x-unit" = "s"))]
    pub dt: f64,
    /// Robot slots (the swarm size N).
    pub robots: u32,
    /// Run seed.
    pub seed: u64,
    /// The complete scenario (as `swarm scenario` writes it, in JSON).
    #[schemars(with = "serde_json::Map<String, Value>")]
    pub scenario: Scenario,
}

/// The format tag of [`ArenaMsg::format`].
pub const FORMAT: &str = "swarm-recording/2";

impl ArenaMsg {
    /// The arena of `world`.
    pub fn new(scenario: &Scenario, seed: u64, world: &World) -> Self {
        let a = world.arena();
        Self {
            format: FORMAT.into(),
            width: a.width,
            height: a.height,
            base: [a.base.x0, a.base.y0, a.base.x1, a.base.y1],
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "swarm.Body")]
pub struct BodyMsg {
    /// The body's id, stable for the whole trial and never reused: a `T_R` replacement is
    /// a new body with a new id in the same slot.
    pub id: u32,
    /// Its slot (the robot id of the results), `null` once shut down (a hulk).
    pub slot: Option<u32>,
    /// Physical state.
    pub state: StateMsg,
    /// Position x, m.
    #[schemars(extend("x-unit" = "m"))]
    pub x: f64,
    /// Position y, m.
    #[schemars(extend("x-unit" = "m"))]
    pub y: f64,
    /// Heading, rad, counter-clockwise from +x.
    #[schemars(extend("x-unit" = "rad"))]
    pub theta: f64,
    /// Measured speed, m/s.
    #[schemars(extend("x-unit" = "m/s"))]
    pub v: f64,
    /// Measured turn rate, rad/s.
    #[schemars(extend("x-unit" = "rad/s"))]
    pub omega: f64,
    /// The degradation coefficients `[d_l, d_r, d_S]` (left motor, right motor, sensor), 1 healthy.
    #[schemars(extend("x-unit" = "1"))]
    pub coefficients: [f64; 3],
    /// Sensing range, m.
    #[schemars(extend("x-unit" = "m"))]
    pub range: f64,
    /// Carries a resource.
    pub carrying: bool,
    /// Under `T_P`: going home for repair.
    pub maintenance: bool,
    /// Controller mode: 0 explore, 1 avoid, 2 approach, 3 return to base, 4 wait, 5
    /// stopped; `null` without an agent (a hulk).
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
            id: b.id,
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "swarm.Frame")]
pub struct FrameMsg {
    /// The tick (1/6 s at the paper's 6 Hz).
    pub tick: u64,
    /// Simulated time, s.
    #[schemars(extend("x-unit" = "s"))]
    pub t: f64,
    /// Every solid body.
    pub bodies: Vec<BodyMsg>,
}

/// `/detections`: one detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "swarm.Detection")]
pub struct DetectionMsg {
    /// When.
    pub tick: u64,
    /// Simulated time, s.
    #[schemars(extend("x-unit" = "s"))]
    pub t: f64,
    /// Which slot (the results' `robot`).
    pub robot: u32,
    /// Which body ([`BodyMsg::id`]): under `T_R` the slot passes to a replacement the
    /// same tick, the detected body stays where it was.
    pub body: u32,
    /// `motor` or `sensor`.
    #[schemars(regex(pattern = "^(motor|sensor)$"))]
    pub kind: String,
    /// The paper's `delta`: `min(d_l, d_r)` (motor) or `d_S` (sensor) at the detection.
    #[schemars(extend("x-unit" = "1"))]
    pub delta: f64,
    /// `[d_l, d_r, d_S]` at the detection.
    #[schemars(extend("x-unit" = "1"))]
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
            body: d.body,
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
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "swarm.Resolution")]
pub struct ResolutionMsg {
    /// The tick.
    pub tick: u64,
    /// The counters so far (the results' own, flattened beside the tick).
    #[serde(flatten)]
    #[schemars(schema_with = "counts_schema")]
    pub counts: ResolutionCounts,
}

/// The schema of [`ResolutionCounts`], from its own field names (all counts, never negative).
fn counts_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let names = serde_json::to_value(ResolutionCounts::default()).expect("counts serialise");
    let names: Vec<String> = names.as_object().expect("an object").keys().cloned().collect();
    let props: serde_json::Map<String, Value> = names
        .iter()
        .map(|n| (n.clone(), serde_json::json!({"type": "integer", "minimum": 0, "description": format!("`{n}` so far (as in the results)")})))
        .collect();
    let schema = serde_json::json!({"type": "object", "properties": props, "required": names});
    schema.try_into().expect("an object schema")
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

/// Bodies detected within the last [`DETECTION_FLAG_S`] up to `tick`: the detections to
/// flag on the frame of `tick`.
pub fn recent_detections(
    detections: &[DetectionMsg],
    tick: u64,
    dt: f64,
) -> impl Iterator<Item = &DetectionMsg> {
    let recent = (DETECTION_FLAG_S / dt).round() as u64;
    detections.iter().filter(move |d| d.tick <= tick && d.tick + recent > tick)
}

/// One robot's repertoire, `X_M` or `X_S`, summarised: how many signatures it holds and
/// the largest population score `x_i` among them (the robot detects a fault when some
/// `x_i` exceeds 1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RepertoireMsg {
    /// Signatures in the repertoire.
    pub members: u32,
    /// The largest population score `x_i`, 0 when empty.
    #[schemars(extend("x-unit" = "1"))]
    pub max_score: f64,
}

impl RepertoireMsg {
    /// The summary of `r`.
    pub fn new(r: &swarm_agent::detector::repertoire::Repertoire) -> Self {
        let max = r.members().iter().map(|m| m.x).fold(0.0, f64::max);
        Self { members: r.members().len() as u32, max_score: round_to(max, 1e4) }
    }
}

/// One robot's detector in a [`DetectorsMsg`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DetectorMsg {
    /// The robot's slot (its agent).
    pub robot: u32,
    /// The body in the slot ([`BodyMsg::id`]).
    pub body: u32,
    /// The motor repertoire `X_M`.
    pub motor: RepertoireMsg,
    /// The sensor repertoire `X_S`.
    pub sensor: RepertoireMsg,
}

/// `/detectors`: every robot's AAPD repertoires, once a simulated second.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "swarm.Detectors")]
pub struct DetectorsMsg {
    /// The tick.
    pub tick: u64,
    /// Simulated time, s.
    #[schemars(extend("x-unit" = "s"))]
    pub t: f64,
    /// Every robot with an agent, by slot.
    pub robots: Vec<DetectorMsg>,
}
