//! The colours of the pictures, after the paper's figures: a white floor, the base strip
//! light green, nests grey, wall blocks dark; healthy robots light, failed ones dark.

use crate::record::messages::StateMsg;

/// An sRGB colour.
pub type Rgb = (u8, u8, u8);

/// Background around the arena and the floor.
pub const FLOOR: Rgb = (255, 255, 255);
/// The base strip.
pub const BASE: Rgb = (200, 236, 200);
/// A resource nest.
pub const NEST: Rgb = (160, 160, 160);
/// Wall blocks and the arena's edge.
pub const WALL: Rgb = (60, 60, 60);
/// A robot free to move (healthy or degrading).
pub const HEALTHY: Rgb = (120, 190, 240);
/// A robot whose motors failed (immobile, its agent still running).
pub const IMMOBILE: Rgb = (110, 30, 30);
/// A shut-down robot left as an obstacle.
pub const HULK: Rgb = (25, 25, 25);
/// Ring of a robot returning to the base with a resource.
pub const RETURNING: Rgb = (240, 140, 0);
/// Ring of a robot on its way home for repair (`T_P`).
pub const MAINTENANCE: Rgb = (150, 60, 200);
/// Dot of a carried resource.
pub const CARRYING: Rgb = (235, 200, 0);
/// Sensing range circles.
pub const RANGE: Rgb = (120, 190, 240);
/// Trails.
pub const TRAIL: Rgb = (170, 170, 225);
/// A fresh detection.
pub const DETECTION: Rgb = (230, 0, 0);
/// Text.
pub const TEXT: Rgb = (0, 0, 0);

/// Every colour by name (the replay page takes them from here).
pub const ALL: [(&str, Rgb); 14] = [
    ("floor", FLOOR),
    ("base", BASE),
    ("nest", NEST),
    ("wall", WALL),
    ("healthy", HEALTHY),
    ("immobile", IMMOBILE),
    ("hulk", HULK),
    ("returning", RETURNING),
    ("maintenance", MAINTENANCE),
    ("carrying", CARRYING),
    ("range", RANGE),
    ("trail", TRAIL),
    ("detection", DETECTION),
    ("text", TEXT),
];

/// The fill of a body in `state`: light while it can move, dark once failed or shut down.
pub fn body(state: StateMsg) -> Rgb {
    match state {
        StateMsg::Active => HEALTHY,
        StateMsg::Immobile => IMMOBILE,
        StateMsg::Hulk => HULK,
    }
}

/// `#rrggbb`.
pub fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}
