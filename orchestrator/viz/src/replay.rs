//! The HTML replay: one self-contained page (inline script and data, nothing fetched)
//! that plays a recording on a canvas, with play/pause, speed, a time slider, trails and
//! detections flagged as they happen.
//!
//! The canvas holds the arena alone, [`ARENA_PX`] pixels along its longer side, at the
//! page's top-left corner: the world point `(x, y)` is at pixel
//! `(x * scale, (height - y) * scale)` with `scale = ARENA_PX / max(width, height)`.
//! `#t=SECONDS` (or `?t=SECONDS`) in the address seeks there on load and stays paused;
//! `&speed=X` picks a speed of the list and `&play` starts playing.
//! A script error turns the page magenta and its title to `error: ...`.

use serde_json::{json, Value};

use super::layout::{Layout, ARENA_PX};
use super::palette;
use crate::record::messages::StateMsg;
use crate::record::Recording;

const TEMPLATE: &str = include_str!("replay.html");

/// The arena layout of the replay canvas.
pub fn layout(rec: &Recording) -> Layout {
    Layout::new(rec.arena.width, rec.arena.height, 0.0, 0.0)
}

/// Flags of a body in the replay data.
pub mod flags {
    /// Carries a resource.
    pub const CARRYING: u32 = 1;
    /// Returning to the base.
    pub const RETURNING: u32 = 2;
    /// Going home for repair.
    pub const MAINTENANCE: u32 = 4;
    /// Networked (LPF).
    pub const NETWORKED: u32 = 8;
}

/// The data the page plays, compact: per frame `[tick, then 7 numbers per body: slot (-1
/// for a hulk), state (0 active, 1 immobile, 2 hulk), x mm, y mm, theta mrad, flags,
/// range mm]`.
pub fn data(rec: &Recording) -> Value {
    let a = &rec.arena;
    let mm = |v: f64| (v * 1000.0).round() as i64;
    let frames: Vec<Value> = rec
        .frames
        .iter()
        .map(|f| {
            let mut row: Vec<i64> = Vec::with_capacity(1 + 7 * f.bodies.len());
            row.push(f.tick as i64);
            for b in &f.bodies {
                let state = match b.state {
                    StateMsg::Active => 0,
                    StateMsg::Immobile => 1,
                    StateMsg::Hulk => 2,
                };
                let mut fl = 0;
                if b.carrying {
                    fl |= flags::CARRYING;
                }
                if b.returning() {
                    fl |= flags::RETURNING;
                }
                if b.maintenance {
                    fl |= flags::MAINTENANCE;
                }
                if b.networked {
                    fl |= flags::NETWORKED;
                }
                row.extend([
                    b.slot.map_or(-1, i64::from),
                    state,
                    mm(b.x),
                    mm(b.y),
                    mm(b.theta),
                    fl as i64,
                    mm(b.range),
                ]);
            }
            json!(row)
        })
        .collect();
    let detections: Vec<Value> = rec
        .detections
        .iter()
        .map(|d| json!([d.tick, d.robot, d.kind, (d.delta * 1000.0).round() / 1000.0]))
        .collect();
    let palette: serde_json::Map<String, Value> =
        palette::ALL.iter().map(|(n, c)| (n.to_string(), json!(palette::hex(*c)))).collect();
    let s = &a.scenario;
    json!({
        "title": format!("{:?} {:?} N = {} seed {}", s.trial.algorithm, s.trial.arena, a.robots, a.seed),
        "width": a.width, "height": a.height, "base_height": a.base_height,
        "nests": a.nests.iter().map(|n| json!([n.x, n.y, n.radius])).collect::<Vec<_>>(),
        "blocks": a.blocks,
        "radius": a.robot_radius, "dt": a.dt, "robots": a.robots,
        "scale": layout(rec).scale, "arena_px": ARENA_PX,
        "palette": palette,
        "frames": frames,
        "detections": detections,
    })
}

/// The whole page.
pub fn html(rec: &Recording) -> String {
    // `</` cannot end the data's script element early once escaped.
    let data = serde_json::to_string(&data(rec)).expect("data serialises").replace("</", "<\\/");
    let l = layout(rec);
    let w = l.len(rec.arena.width).round() as u32;
    let h = l.len(rec.arena.height).round() as u32;
    TEMPLATE.replace("@WIDTH@", &w.to_string()).replace("@HEIGHT@", &h.to_string()).replace("@DATA@", &data)
}
