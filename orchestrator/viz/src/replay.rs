//! The HTML replay: one self-contained page (inline script and data, nothing fetched)
//! that plays a recording on a canvas, with play/pause, speed, a time slider, trails,
//! sensing ranges, detections flagged as they happen, zoom (wheel) and pan (drag),
//! keyboard controls (space plays or pauses, arrows step a tick, shift+arrows 10 s) and a
//! click on a robot to inspect it: its id, slot, state and mode, and a plot of its
//! coefficients over time with its detections marked and, with the AAPD detector, the
//! largest population scores of its repertoires `X_M` and `X_S` (a fault past 1).
//!
//! The canvas holds the arena alone, [`ARENA_PX`] pixels along its longer side, with a
//! [`MARGIN_PX`] band for the outer walls, at the page's top-left corner: before any zoom
//! the world point `(x, y)` is at pixel `(MARGIN_PX + x * scale, MARGIN_PX + (height - y)
//! * scale)` with `scale = ARENA_PX / max(width, height)` ([`layout`]).
//! `#t=SECONDS` (or `?t=SECONDS`) in the address seeks there on load and stays paused;
//! `&speed=X` picks a speed of the list and `&play` starts playing; `&click=X,Y`
//! dispatches a click at canvas pixel `(X, Y)` once loaded (so a headless browser can
//! inspect a robot).
//! A script error turns the page magenta and its title to `error: ...`.

use serde_json::{json, Value};

use super::layout::{Layout, ARENA_PX};
use super::palette;
use crate::record::messages::{StateMsg, DETECTION_FLAG_S};
use crate::record::Recording;
use std::collections::BTreeMap;

const TEMPLATE: &str = include_str!("replay.html");

/// Room around the arena on the replay canvas, for the outer walls, pixels.
pub const MARGIN_PX: f64 = 8.0;

/// The arena layout of the replay canvas (before any zoom or pan).
pub fn layout(rec: &Recording) -> Layout {
    Layout::new(rec.arena.width, rec.arena.height, MARGIN_PX, MARGIN_PX)
}

/// The replay canvas's size, pixels.
pub fn canvas_size(rec: &Recording) -> (u32, u32) {
    let l = layout(rec);
    let side = |m: f64| (l.len(m) + 2.0 * MARGIN_PX).round() as u32;
    (side(rec.arena.width), side(rec.arena.height))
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

/// Numbers per body in a frame row of [`data`].
pub const STRIDE: usize = 9;

/// Seconds between two points of a body's coefficient history in [`data`].
pub const HISTORY_S: f64 = 1.0;

/// The data the page plays, compact: per frame `[tick, then` [`STRIDE`] `numbers per body:
/// id, slot (-1 for a hulk), state (0 active, 1 immobile, 2 hulk), x mm, y mm, theta
/// mrad, flags, range mm, mode (-1 without an agent)]`; per body id its coefficient
/// history every [`HISTORY_S`], `[tick, d_l, d_r, d_S]` in thousandths; per body id its
/// repertoires' history (AAPD only), `[tick, max x_i of X_M, of X_S` in thousandths`,
/// members of X_M, of X_S]`; detections as `[tick, slot, kind, delta, body id]`.
pub fn data(rec: &Recording) -> Value {
    let a = &rec.arena;
    let (history, populations) = (coefficient_history(rec), repertoire_history(rec));
    let frames: Vec<Value> = rec
        .frames
        .iter()
        .map(|f| {
            let mut row: Vec<i64> = Vec::with_capacity(1 + STRIDE * f.bodies.len());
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
                    i64::from(b.id),
                    b.slot.map_or(-1, i64::from),
                    state,
                    mm(b.x),
                    mm(b.y),
                    mm(b.theta),
                    fl as i64,
                    mm(b.range),
                    b.mode.map_or(-1, i64::from),
                ]);
            }
            json!(row)
        })
        .collect();
    let detections: Vec<Value> = rec
        .detections
        .iter()
        .map(|d| json!([d.tick, d.robot, d.kind, (d.delta * 1000.0).round() / 1000.0, d.body]))
        .collect();
    let palette: serde_json::Map<String, Value> =
        palette::ALL.iter().map(|(n, c)| (n.to_string(), json!(palette::hex(*c)))).collect();
    let s = &a.scenario;
    json!({
        "title": format!("{} {} arena, N = {} seed {}", s.trial.algorithm.paper_name(), s.trial.arena.name(), a.robots, a.seed),
        "width": a.width, "height": a.height, "base": a.base,
        "nests": a.nests.iter().map(|n| json!([n.x, n.y, n.radius])).collect::<Vec<_>>(),
        "blocks": a.blocks,
        "radius": a.robot_radius, "dt": a.dt, "robots": a.robots,
        "scale": layout(rec).scale, "arena_px": ARENA_PX, "margin": MARGIN_PX,
        "palette": palette,
        "frames": frames,
        "stride": STRIDE,
        "modes": (0..).map_while(swarm_protocol::ControllerMode::from_u32).map(|m| format!("{m:?}")).collect::<Vec<_>>(),
        "flag_s": DETECTION_FLAG_S,
        "history": history,
        "populations": populations,
        "detections": detections,
    })
}

/// Per body id its coefficients every [`HISTORY_S`] (and at the last frame), `[tick,
/// d_l, d_r, d_S]` in thousandths.
fn coefficient_history(rec: &Recording) -> BTreeMap<u32, Vec<[i64; 4]>> {
    let every = (HISTORY_S / rec.arena.dt).round().max(1.0) as u64;
    let mut history: BTreeMap<u32, Vec<[i64; 4]>> = BTreeMap::new();
    for (i, f) in rec.frames.iter().enumerate() {
        if !f.tick.is_multiple_of(every) && i + 1 != rec.frames.len() {
            continue;
        }
        for b in &f.bodies {
            let [dl, dr, ds] = b.coefficients.map(mm);
            history.entry(b.id).or_default().push([f.tick as i64, dl, dr, ds]);
        }
    }
    history
}

/// Per body id its AAPD repertoires as recorded, `[tick, max x_i of X_M, of X_S` in
/// thousandths`, members of X_M, of X_S]`.
fn repertoire_history(rec: &Recording) -> BTreeMap<u32, Vec<[i64; 5]>> {
    let mut populations: BTreeMap<u32, Vec<[i64; 5]>> = BTreeMap::new();
    for m in &rec.detectors {
        for d in &m.robots {
            populations.entry(d.body).or_default().push([
                m.tick as i64,
                mm(d.motor.max_score),
                mm(d.sensor.max_score),
                i64::from(d.motor.members),
                i64::from(d.sensor.members),
            ]);
        }
    }
    populations
}

/// `v` in thousandths, as the page's data holds lengths and scores.
fn mm(v: f64) -> i64 {
    (v * 1000.0).round() as i64
}

/// The whole page.
pub fn html(rec: &Recording) -> String {
    // `</` cannot end the data's script element early once escaped.
    let data = serde_json::to_string(&data(rec)).expect("data serialises").replace("</", "<\\/");
    let (w, h) = canvas_size(rec);
    TEMPLATE.replace("@WIDTH@", &w.to_string()).replace("@HEIGHT@", &h.to_string()).replace("@DATA@", &data)
}
