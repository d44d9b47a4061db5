//! `/scene`: the trial as Foxglove's `foxglove.SceneUpdate` (JSON encoding), so its 3D
//! panel draws the arena and every robot coloured as in the frames.
//!
//! The types follow Foxglove's published schema (field names, nesting, which fields are
//! required); the primitive lists the scene never uses (arrows, spheres, triangles,
//! models) are always empty. Everything is in one fixed frame, [`FRAME_ID`]: x, y as in
//! the arena (m), z up. Each message holds the whole scene (it first deletes every entity
//! of the topic), so a viewer that seeks shows the right scene from one message.

use schemars::JsonSchema;
use serde::Serialize;

use super::messages::{ArenaMsg, BodyMsg};
use crate::palette::{self, Rgb};

/// The frame every entity is in.
pub const FRAME_ID: &str = "arena";
/// Height of a robot's cylinder, m (TurtleBot3 Burger: about 0.19 m).
pub const ROBOT_HEIGHT: f64 = 0.19;
/// Height of walls and blocks, m.
pub const WALL_HEIGHT: f64 = 0.3;
/// Thickness the outer walls are drawn with, outside the arena, m.
pub const OUTER_WALL_THICKNESS: f64 = 0.05;

/// A time: seconds and nanoseconds since the trial's start.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "time")]
pub struct Time {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds, `[0, 999999999]`.
    #[schemars(range(max = 999_999_999))]
    pub nsec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after the start.
    pub fn from_ns(ns: u64) -> Self {
        Self { sec: (ns / 1_000_000_000) as u32, nsec: (ns % 1_000_000_000) as u32 }
    }
}

/// A duration; zero means "until replaced or deleted".
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "duration")]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `[0, 999999999]`.
    #[schemars(range(max = 999_999_999))]
    pub nsec: u32,
}

/// A point or a size in 3D, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Vector3")]
pub struct Vector3 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m.
    pub z: f64,
}

/// An orientation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Quaternion")]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// A position and an orientation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Pose")]
pub struct Pose {
    /// Position, m.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// At `(x, y, z)`, turned by `theta` rad about z.
    pub fn at(x: f64, y: f64, z: f64, theta: f64) -> Self {
        let h = theta / 2.0;
        Self {
            position: Vector3 { x, y, z },
            orientation: Quaternion { x: 0.0, y: 0.0, z: round3(h.sin()), w: round3(h.cos()) },
        }
    }
}

/// An RGBA colour, each channel in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Color")]
pub struct Color {
    /// Red, `[0, 1]`.
    pub r: f64,
    /// Green, `[0, 1]`.
    pub g: f64,
    /// Blue, `[0, 1]`.
    pub b: f64,
    /// Alpha, `[0, 1]`.
    pub a: f64,
}

impl Color {
    /// The palette colour `c`, opaque.
    pub fn of(c: Rgb) -> Self {
        let f = |v: u8| round3(v as f64 / 255.0);
        Self { r: f(c.0), g: f(c.1), b: f(c.2), a: 1.0 }
    }
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// A key and its value, shown when an entity is selected.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.KeyValuePair")]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// A box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.CubePrimitive")]
pub struct CubePrimitive {
    /// Its centre and orientation.
    pub pose: Pose,
    /// Its size along each axis, m.
    pub size: Vector3,
    /// Its colour.
    pub color: Color,
}

/// A cylinder (a robot, a nest, a ring).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.CylinderPrimitive")]
pub struct CylinderPrimitive {
    /// Its centre and orientation.
    pub pose: Pose,
    /// Its bounding box, m (x, y the diameters, z the height).
    pub size: Vector3,
    /// Bottom radius as a fraction of the box.
    pub bottom_scale: f64,
    /// Top radius as a fraction of the box.
    pub top_scale: f64,
    /// Its colour.
    pub color: Color,
}

/// A polyline.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.LinePrimitive")]
pub struct LinePrimitive {
    /// 0 line strip, 1 line loop, 2 line list.
    #[serde(rename = "type")]
    #[schemars(range(max = 2))]
    pub kind: u8,
    /// The frame of the points.
    pub pose: Pose,
    /// Line width, m (or pixels if `scale_invariant`).
    pub thickness: f64,
    /// `thickness` is in pixels.
    pub scale_invariant: bool,
    /// The points, m.
    pub points: Vec<Vector3>,
    /// The line's colour.
    pub color: Color,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: all in order).
    pub indices: Vec<u32>,
}

/// A text label.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.TextPrimitive")]
pub struct TextPrimitive {
    /// Where.
    pub pose: Pose,
    /// Always faces the camera.
    pub billboard: bool,
    /// Font size (pixels if `scale_invariant`, else m).
    pub font_size: f64,
    /// `font_size` is in pixels.
    pub scale_invariant: bool,
    /// Its colour.
    pub color: Color,
    /// The text.
    pub text: String,
}

/// A primitive kind the scene never uses: its lists are always empty.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Unused {}

/// One thing in the scene: the arena, or one body (id `body <id>`, the stable body id).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.SceneEntity")]
pub struct SceneEntity {
    /// Simulated time of the tick.
    pub timestamp: Time,
    /// Its frame, [`FRAME_ID`].
    pub frame_id: String,
    /// `arena`, or `body <id>`.
    pub id: String,
    /// Zero: until replaced.
    pub lifetime: Duration,
    /// Follows its frame.
    pub frame_locked: bool,
    /// For a body: its slot and state (its coefficients are on `/bodies`, to plot).
    pub metadata: Vec<KeyValuePair>,
    /// Always empty.
    #[schemars(length(max = 0))]
    pub arrows: Vec<Unused>,
    /// Boxes: floor, base, walls.
    pub cubes: Vec<CubePrimitive>,
    /// Always empty.
    #[schemars(length(max = 0))]
    pub spheres: Vec<Unused>,
    /// Cylinders: nests, a robot and its rings.
    pub cylinders: Vec<CylinderPrimitive>,
    /// Lines: a robot's heading.
    pub lines: Vec<LinePrimitive>,
    /// Always empty.
    #[schemars(length(max = 0))]
    pub triangles: Vec<Unused>,
    /// Texts: a robot's id.
    pub texts: Vec<TextPrimitive>,
    /// Always empty.
    #[schemars(length(max = 0))]
    pub models: Vec<Unused>,
}

impl SceneEntity {
    fn new(timestamp: Time, id: String) -> Self {
        Self {
            timestamp,
            frame_id: FRAME_ID.into(),
            id,
            lifetime: Duration::default(),
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// Removes entities before the new ones are added.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.SceneEntityDeletion")]
pub struct SceneEntityDeletion {
    /// Entities older than this go.
    pub timestamp: Time,
    /// 0 the entity `id`, 1 every entity of the topic.
    #[serde(rename = "type")]
    #[schemars(range(max = 1))]
    pub kind: u8,
    /// The entity, for `type` 0.
    pub id: String,
}

/// `/scene`: the whole scene at one tick.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.SceneUpdate")]
pub struct SceneUpdate {
    /// Every earlier entity goes (a removed body disappears).
    pub deletions: Vec<SceneEntityDeletion>,
    /// The arena, then one entity per body.
    pub entities: Vec<SceneEntity>,
}

fn flat_box(x0: f64, y0: f64, x1: f64, y1: f64, z0: f64, height: f64, c: Rgb) -> CubePrimitive {
    CubePrimitive {
        pose: Pose::at((x0 + x1) / 2.0, (y0 + y1) / 2.0, z0 + height / 2.0, 0.0),
        size: Vector3 { x: x1 - x0, y: y1 - y0, z: height },
        color: Color::of(c),
    }
}

fn disc(x: f64, y: f64, z0: f64, radius: f64, height: f64, c: Rgb) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Pose::at(x, y, z0 + height / 2.0, 0.0),
        size: Vector3 { x: 2.0 * radius, y: 2.0 * radius, z: height },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Color::of(c),
    }
}

/// The arena: floor, base, nests, blocks and the four outer walls, from what `/arena` holds.
pub fn arena_entity(a: &ArenaMsg, timestamp: Time) -> SceneEntity {
    let mut e = SceneEntity::new(timestamp, "arena".into());
    let (w, h, t) = (a.width, a.height, OUTER_WALL_THICKNESS);
    e.cubes.push(flat_box(0.0, 0.0, w, h, -0.02, 0.02, palette::FLOOR));
    let [bx0, by0, bx1, by1] = a.base;
    e.cubes.push(flat_box(bx0, by0, bx1, by1, 0.0, 0.002, palette::BASE));
    for [x0, y0, x1, y1] in
        [[-t, -t, 0.0, h + t], [w, -t, w + t, h + t], [0.0, -t, w, 0.0], [0.0, h, w, h + t]]
    {
        e.cubes.push(flat_box(x0, y0, x1, y1, 0.0, WALL_HEIGHT, palette::WALL));
    }
    for b in &a.blocks {
        e.cubes.push(flat_box(b[0], b[1], b[2], b[3], 0.0, WALL_HEIGHT, palette::WALL));
    }
    for n in &a.nests {
        e.cylinders.push(disc(n.x, n.y, 0.0, n.radius, 0.004, palette::NEST));
    }
    e
}

/// One body: a cylinder coloured by state, a heading line on top, a flat ring under it
/// when returning or going for repair, a red one when `detected` recently, a yellow disc
/// on top when carrying, and its id as a label.
pub fn body_entity(a: &ArenaMsg, b: &BodyMsg, detected: bool, timestamp: Time) -> SceneEntity {
    let mut e = SceneEntity::new(timestamp, format!("body {}", b.id));
    let r = a.robot_radius;
    let slot = b.slot.map_or("none (shut down)".into(), |s| s.to_string());
    e.metadata = vec![
        KeyValuePair { key: "slot".into(), value: slot },
        KeyValuePair { key: "state".into(), value: format!("{:?}", b.state).to_lowercase() },
    ];
    if detected {
        e.cylinders.push(disc(b.x, b.y, 0.0, r + 0.07, 0.006, palette::DETECTION));
    }
    if b.maintenance {
        e.cylinders.push(disc(b.x, b.y, 0.0, r + 0.035, 0.008, palette::MAINTENANCE));
    } else if b.returning() {
        e.cylinders.push(disc(b.x, b.y, 0.0, r + 0.035, 0.008, palette::RETURNING));
    }
    e.cylinders.push(disc(b.x, b.y, 0.0, r, ROBOT_HEIGHT, palette::body(b.state)));
    let (c, s) = (b.theta.cos(), b.theta.sin());
    let z = ROBOT_HEIGHT + 0.002;
    if b.carrying {
        e.cylinders.push(disc(
            b.x + 0.6 * r * c,
            b.y + 0.6 * r * s,
            ROBOT_HEIGHT,
            0.3 * r,
            0.02,
            palette::CARRYING,
        ));
    }
    let p = |k: f64| Vector3 { x: round3(b.x + k * r * c), y: round3(b.y + k * r * s), z };
    e.lines.push(LinePrimitive {
        kind: 0,
        pose: Pose::at(0.0, 0.0, 0.0, 0.0),
        thickness: 0.02,
        scale_invariant: false,
        points: vec![p(0.0), p(1.0)],
        color: Color::of(palette::WALL),
        colors: Vec::new(),
        indices: Vec::new(),
    });
    e.texts.push(TextPrimitive {
        pose: Pose::at(b.x, b.y, ROBOT_HEIGHT + 0.1, 0.0),
        billboard: true,
        font_size: 12.0,
        scale_invariant: true,
        color: Color::of(palette::TEXT),
        text: b.id.to_string(),
    });
    e
}

/// The whole scene of one tick at `time_ns`: the arena and `bodies`, those in `detected`
/// (body ids) ringed red.
pub fn scene_update(a: &ArenaMsg, bodies: &[BodyMsg], detected: &[u32], time_ns: u64) -> SceneUpdate {
    let timestamp = Time::from_ns(time_ns);
    let mut entities = vec![arena_entity(a, timestamp)];
    entities.extend(bodies.iter().map(|b| body_entity(a, b, detected.contains(&b.id), timestamp)));
    SceneUpdate { deletions: vec![SceneEntityDeletion { timestamp, kind: 1, id: String::new() }], entities }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::messages::{schema_of, NestMsg, StateMsg};

    fn arena() -> ArenaMsg {
        ArenaMsg {
            format: crate::record::messages::FORMAT.into(),
            width: 10.0,
            height: 8.0,
            base: [6.0, 0.0, 10.0, 2.0],
            nests: vec![NestMsg { x: 5.0, y: 6.0, radius: 0.5 }; 2],
            blocks: vec![[1.0, 1.0, 2.0, 3.0]; 5],
            robot_radius: 0.1,
            dt: 1.0 / 6.0,
            robots: 1,
            seed: 1,
            scenario: swarm_protocol::Scenario::default(),
        }
    }

    fn body(id: u32, state: StateMsg) -> BodyMsg {
        BodyMsg {
            id,
            slot: (state != StateMsg::Hulk).then_some(0),
            state,
            x: 3.0,
            y: 4.0,
            theta: 0.0,
            v: 0.0,
            omega: 0.0,
            coefficients: [1.0; 3],
            range: 1.0,
            carrying: false,
            maintenance: false,
            mode: None,
            networked: false,
        }
    }

    #[test]
    fn the_arena_is_drawn_from_its_lists_not_from_a_fixed_layout() {
        let e = arena_entity(&arena(), Time::from_ns(0));
        // Floor, base, four outer walls, five blocks; two nests.
        assert_eq!(e.cubes.len(), 2 + 4 + 5);
        assert_eq!(e.cylinders.len(), 2);
        let base = e.cubes[1];
        assert_eq!((base.pose.position.x, base.pose.position.y), (8.0, 1.0));
        assert_eq!((base.size.x, base.size.y), (4.0, 2.0));
    }

    #[test]
    fn a_scene_names_bodies_by_id_and_rings_only_the_detected_body() {
        let a = arena();
        let bodies = [body(4, StateMsg::Hulk), body(9, StateMsg::Active)];
        let s = scene_update(&a, &bodies, &[4], 1_500_000_000);
        let ids: Vec<&str> = s.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, ["arena", "body 4", "body 9"]);
        let red = Color::of(palette::DETECTION);
        assert!(s.entities[1].cylinders.iter().any(|c| c.color == red));
        assert!(s.entities[2].cylinders.iter().all(|c| c.color != red));
        assert_eq!(s.entities[1].cylinders.last().unwrap().color, Color::of(palette::HULK));
        assert_eq!(s.entities[1].timestamp, Time { sec: 1, nsec: 500_000_000 });
        assert_eq!(s.deletions[0].kind, 1);
    }

    #[test]
    fn schemas_carry_titles_descriptions_units_and_required_fields() {
        let scene = schema_of::<SceneUpdate>();
        assert_eq!(scene["title"], "foxglove.SceneUpdate");
        let entity = &scene["properties"]["entities"]["items"];
        assert_eq!(entity["title"], "foxglove.SceneEntity");
        let required: Vec<&str> =
            entity["required"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        for f in ["timestamp", "frame_id", "id", "lifetime", "cubes", "cylinders", "lines", "texts", "models"]
        {
            assert!(required.contains(&f), "{f} not required: {required:?}");
        }
        let frame = schema_of::<crate::record::FrameMsg>();
        let b = &frame["properties"]["bodies"]["items"];
        assert_eq!(b["properties"]["x"]["x-unit"], "m");
        assert!(b["properties"]["x"]["description"].as_str().unwrap().contains("m"));
        let required = b["required"].as_array().unwrap();
        assert!(required.contains(&"id".into()) && !required.contains(&"slot".into()));
        let res = schema_of::<crate::record::ResolutionMsg>();
        assert_eq!(res["properties"]["shutdowns"]["type"], "integer", "{res}");
        assert!(res["required"].as_array().unwrap().contains(&"replacements".into()), "{res}");
    }
}
