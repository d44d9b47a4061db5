//! One recorded frame drawn as the paper draws the arena, with `plotters`.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use swarm_orchestrator::files::{OutputError, Staged};

use super::font;
use super::layout::Layout;
use super::palette::{self, Rgb};
use crate::record::messages::{recent_detections, StateMsg};
use crate::record::Recording;

/// The image formats of `swarm render`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG (a bitmap).
    Png,
    /// SVG (vector).
    Svg,
}

impl ImageFormat {
    /// The format a file name asks for by its extension.
    pub fn from_path(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "png" => Some(Self::Png),
            "svg" => Some(Self::Svg),
            _ => None,
        }
    }
}

/// What to draw besides the arena and the robots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderOptions {
    /// Every robot's sensing range.
    pub ranges: bool,
    /// The last this-many seconds of every slot's path (0: none).
    pub trails_s: f64,
}

/// Room around the arena, pixels.
pub const MARGIN: f64 = 20.0;
/// Height of the title strip above the arena, pixels.
pub const TITLE_H: f64 = 40.0;
/// Width of the legend column right of the arena, pixels.
pub const LEGEND_W: u32 = 330;

/// Where the arena of `rec` lands on a frame.
pub fn layout(rec: &Recording) -> Layout {
    Layout::new(rec.arena.width, rec.arena.height, MARGIN, MARGIN + TITLE_H)
}

/// The frame's size in pixels.
pub fn frame_size(rec: &Recording) -> (u32, u32) {
    let l = layout(rec);
    let w = l.len(rec.arena.width) + 2.0 * MARGIN;
    let h = l.len(rec.arena.height) + 2.0 * MARGIN + TITLE_H;
    (w.ceil() as u32 + LEGEND_W, h.ceil().max(480.0) as u32)
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// How a frame's text is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextMode {
    /// With the pixel font of [`font`], as squares: a bitmap needs no system font.
    Pixels,
    /// As text elements (SVG `<text>`: selectable, small, drawn by the viewer's font).
    Vector,
}

/// Font size of vector text for pixel-font `scale` (the pixel font is 7 pixels high).
fn vector_font_px(scale: i32) -> f64 {
    (font::GLYPH_H * scale) as f64 * 1.3
}

/// A ring around a legend swatch: colour and width.
type Ring = Option<(Rgb, u32)>;

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mode: TextMode,
    s: &str,
    x: i32,
    y: i32,
    scale: i32,
) -> DrawResult<DB> {
    match mode {
        TextMode::Pixels => {
            for (px, py, size) in font::pixels(s, x, y, scale) {
                area.draw(&Rectangle::new([(px, py), (px + size, py + size)], rgb(palette::TEXT).filled()))?;
            }
        }
        TextMode::Vector => {
            let style = ("sans-serif", vector_font_px(scale)).into_font().color(&rgb(palette::TEXT));
            area.draw_text(s, &style, (x, y - scale))?;
        }
    }
    Ok(())
}

fn disc<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    r: f64,
    style: ShapeStyle,
) -> DrawResult<DB> {
    area.draw(&Circle::new(c, r.round().max(1.0) as i32, style))
}

/// Draws frame `index` of `rec` on `area`, its text in `mode`.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rec: &Recording,
    index: usize,
    opt: &RenderOptions,
    mode: TextMode,
) -> DrawResult<DB> {
    let a = &rec.arena;
    let l = layout(rec);
    let frame = &rec.frames[index];
    area.fill(&rgb(palette::FLOOR))?;
    let ((x0, y0), (x1, y1)) = (l.to_px(0.0, a.height), l.to_px(a.width, 0.0));
    draw_arena(area, rec, &l)?;
    if opt.trails_s > 0.0 {
        draw_trails(area, rec, index, opt.trails_s, &l)?;
    }
    if opt.ranges {
        for b in frame.bodies.iter().filter(|b| b.state != StateMsg::Hulk) {
            disc(area, l.to_px(b.x, b.y), l.len(b.range), rgb(palette::RANGE).stroke_width(1))?;
        }
    }
    draw_robots(area, rec, index, &l)?;
    // Range circles stop at the arena's edge: paint over what lies outside it.
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    for (p, q) in [((0, 0), (w, y0)), ((0, y1), (w, h)), ((0, 0), (x0, h)), ((x1, 0), (w, h))] {
        area.draw(&Rectangle::new([p, q], rgb(palette::FLOOR).filled()))?;
    }
    draw_outer_walls(area, rec, &l)?;
    // Recent detections: a red ring on the body detected (by id: under T_R its slot has
    // passed to a replacement in the base the same tick).
    let r = l.len(a.robot_radius);
    for d in recent_detections(&rec.detections, frame.tick, a.dt) {
        if let Some(b) = frame.bodies.iter().find(|b| b.id == d.body) {
            disc(area, l.to_px(b.x, b.y), r + 7.0, rgb(palette::DETECTION).stroke_width(2))?;
        }
    }

    // Title: the simulated time and the run.
    let s = &a.scenario;
    let title = format!(
        "T = {:.1} S   {} {} ARENA  N = {}  SEED {}",
        frame.t,
        s.trial.algorithm.paper_name(),
        s.trial.arena.name().to_uppercase(),
        a.robots,
        a.seed
    );
    text(area, mode, &title, MARGIN as i32, 16, 2)?;
    legend(area, rec, index, x1 + 30, mode)
}

/// The outer walls: a band just outside the arena's edge.
fn draw_outer_walls<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rec: &Recording,
    l: &Layout,
) -> DrawResult<DB> {
    let a = &rec.arena;
    let (x0, y0) = l.to_px(0.0, a.height);
    let (x1, y1) = l.to_px(a.width, 0.0);
    let t = OUTER_WALL_PX;
    for (p, q) in [
        ((x0 - t, y0 - t), (x1 + t, y0)),
        ((x0 - t, y1), (x1 + t, y1 + t)),
        ((x0 - t, y0), (x0, y1)),
        ((x1, y0), (x1 + t, y1)),
    ] {
        area.draw(&Rectangle::new([p, q], rgb(palette::WALL).filled()))?;
    }
    Ok(())
}

/// Thickness the outer walls are drawn with, pixels.
pub const OUTER_WALL_PX: i32 = 6;

/// Length of the scale bar, m.
pub const SCALE_BAR_M: f64 = 1.0;

/// A [`SCALE_BAR_M`] scale bar at the arena's scale, its left end at `(x, y)`, labelled.
fn scale_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    (x, y): (i32, i32),
    mode: TextMode,
) -> DrawResult<DB> {
    let x1 = x + l.len(SCALE_BAR_M).round() as i32;
    area.draw(&Rectangle::new([(x, y + 5), (x1, y + 9)], rgb(palette::TEXT).filled()))?;
    for tick in [x, x1 - 2] {
        area.draw(&Rectangle::new([(tick, y), (tick + 2, y + 14)], rgb(palette::TEXT).filled()))?;
    }
    text(area, mode, &format!("{SCALE_BAR_M} M"), x1 + 10, y, 2)
}

/// The base strip, nests, wall blocks, then the arena's edge.
fn draw_arena<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rec: &Recording,
    l: &Layout,
) -> DrawResult<DB> {
    let a = &rec.arena;
    let (x0, y0) = l.to_px(0.0, a.height);
    let (x1, y1) = l.to_px(a.width, 0.0);
    let [bx0, by0, bx1, by1] = a.base;
    area.draw(&Rectangle::new([l.to_px(bx0, by1), l.to_px(bx1, by0)], rgb(palette::BASE).filled()))?;
    for n in &a.nests {
        disc(area, l.to_px(n.x, n.y), l.len(n.radius), rgb(palette::NEST).filled())?;
    }
    for b in &a.blocks {
        let p = l.to_px(b[0], b[3]);
        let q = l.to_px(b[2], b[1]);
        area.draw(&Rectangle::new([p, q], rgb(palette::WALL).filled()))?;
    }
    area.draw(&Rectangle::new([(x0 - 1, y0 - 1), (x1 + 1, y1 + 1)], rgb(palette::WALL).stroke_width(3)))
}

/// Each slot's path over the last `trails_s`, broken where the slot's robot was replaced
/// (a jump).
fn draw_trails<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rec: &Recording,
    index: usize,
    trails_s: f64,
    l: &Layout,
) -> DrawResult<DB> {
    let back = (trails_s / rec.arena.dt).round() as usize;
    let first = index.saturating_sub(back);
    for slot in 0..rec.arena.robots {
        let mut path: Vec<(i32, i32)> = Vec::new();
        let mut last: Option<(f64, f64)> = None;
        for f in &rec.frames[first..=index] {
            let Some(b) = f.bodies.iter().find(|b| b.slot == Some(slot)) else { continue };
            if let Some((lx, ly)) = last {
                if (b.x - lx).hypot(b.y - ly) > 0.5 {
                    area.draw(&PathElement::new(
                        std::mem::take(&mut path),
                        rgb(palette::TRAIL).stroke_width(2),
                    ))?;
                }
            }
            last = Some((b.x, b.y));
            path.push(l.to_px(b.x, b.y));
        }
        area.draw(&PathElement::new(path, rgb(palette::TRAIL).stroke_width(2)))?;
    }
    Ok(())
}

/// Robots: a disc coloured by state, a heading tick from the rim inwards, a ring when
/// returning or going for repair, a dot at the front when carrying.
fn draw_robots<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rec: &Recording,
    index: usize,
    l: &Layout,
) -> DrawResult<DB> {
    let a = &rec.arena;
    let r = l.len(a.robot_radius);
    for b in &rec.frames[index].bodies {
        let c = l.to_px(b.x, b.y);
        disc(area, c, r, rgb(palette::body(b.state)).filled())?;
        disc(area, c, r, rgb(palette::WALL).stroke_width(1))?;
        let (ct, st) = (b.theta.cos(), b.theta.sin());
        let rim = |k: f64| l.to_px(b.x + k * a.robot_radius * ct, b.y + k * a.robot_radius * st);
        if b.carrying {
            disc(area, rim(0.6), r * 0.3, rgb(palette::CARRYING).filled())?;
        } else {
            area.draw(&PathElement::new(vec![rim(0.5), rim(1.0)], rgb(palette::WALL).stroke_width(2)))?;
        }
        if b.maintenance {
            disc(area, c, r + 3.0, rgb(palette::MAINTENANCE).stroke_width(3))?;
        } else if b.returning() {
            disc(area, c, r + 3.0, rgb(palette::RETURNING).stroke_width(2))?;
        }
    }
    Ok(())
}

fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rec: &Recording,
    index: usize,
    x: i32,
    mode: TextMode,
) -> DrawResult<DB> {
    let frame = &rec.frames[index];
    let mut y = (MARGIN + TITLE_H) as i32 + 10;
    let step = 30;
    let swatch = |y: i32, fill: Rgb, ring: Ring| -> DrawResult<DB> {
        disc(area, (x + 9, y + 7), 9.0, rgb(fill).filled())?;
        disc(area, (x + 9, y + 7), 9.0, rgb(palette::WALL).stroke_width(1))?;
        if let Some((c, w)) = ring {
            disc(area, (x + 9, y + 7), 12.0, rgb(c).stroke_width(w))?;
        }
        Ok(())
    };
    let entries: [(&str, Rgb, Ring); 5] = [
        ("ROBOT, FREE TO MOVE", palette::HEALTHY, None),
        ("MOTORS FAILED", palette::IMMOBILE, None),
        ("SHUT DOWN (T_R)", palette::HULK, None),
        ("RETURNING TO BASE", palette::HEALTHY, Some((palette::RETURNING, 2))),
        ("GOING FOR REPAIR (T_P)", palette::HEALTHY, Some((palette::MAINTENANCE, 3))),
    ];
    for (label, fill, ring) in entries {
        swatch(y, fill, ring)?;
        text(area, mode, label, x + 30, y, 2)?;
        y += step;
    }
    disc(area, (x + 9, y + 7), 5.0, rgb(palette::CARRYING).filled())?;
    text(area, mode, "CARRYING A RESOURCE", x + 30, y, 2)?;
    y += step;
    disc(area, (x + 9, y + 7), 12.0, rgb(palette::DETECTION).stroke_width(2))?;
    text(area, mode, "DETECTED (LAST 3 S)", x + 30, y, 2)?;
    y += step;
    disc(area, (x + 9, y + 7), 9.0, rgb(palette::NEST).filled())?;
    text(area, mode, "NEST", x + 30, y, 2)?;
    y += step;
    area.draw(&Rectangle::new([(x, y), (x + 18, y + 14)], rgb(palette::BASE).filled()))?;
    text(area, mode, "BASE", x + 30, y, 2)?;
    y += step;
    area.draw(&Rectangle::new([(x, y), (x + 18, y + 14)], rgb(palette::WALL).filled()))?;
    text(area, mode, "WALL", x + 30, y, 2)?;
    y += step + 10;
    let counts = |state: StateMsg| frame.bodies.iter().filter(|b| b.state == state).count();
    let detections = rec.detections.iter().filter(|d| d.tick <= frame.tick).count();
    let lines = [
        format!("FREE TO MOVE {}", counts(StateMsg::Active)),
        format!("MOTORS FAILED {}", counts(StateMsg::Immobile)),
        format!("SHUT DOWN {}", counts(StateMsg::Hulk)),
        format!("DETECTIONS SO FAR {detections}"),
        format!("CARRYING {}", frame.bodies.iter().filter(|b| b.carrying).count()),
    ];
    for line in lines {
        text(area, mode, &line, x, y, 2)?;
        y += 22;
    }
    scale_bar(area, &layout(rec), (x, y + 10), mode)
}

/// A frame that could not be drawn to its file.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// Plotters failed to draw or encode it.
    #[error("cannot draw {}: {reason}", path.display())]
    Draw {
        /// The image file asked for.
        path: std::path::PathBuf,
        /// Why.
        reason: String,
    },
    /// The image file was refused (a link, a device...) or could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Renders the frame nearest `seconds` to `out` in `format`, through a temporary file
/// beside it that replaces `out` once the frame is drawn (see [`swarm_orchestrator::files`]).
pub fn render_file(
    rec: &Recording,
    seconds: f64,
    opt: &RenderOptions,
    format: ImageFormat,
    out: &Path,
) -> Result<(), RenderError> {
    let index = rec.frame_index_at(seconds);
    let size = frame_size(rec);
    let fail = |reason: String| RenderError::Draw { path: out.into(), reason };
    let staged = Staged::new(out)?;
    match format {
        ImageFormat::Png => {
            let area = BitMapBackend::new(staged.path(), size).into_drawing_area();
            draw(&area, rec, index, opt, TextMode::Pixels).map_err(|e| fail(e.to_string()))?;
            area.present().map_err(|e| fail(e.to_string()))?;
        }
        ImageFormat::Svg => {
            let area = SVGBackend::new(staged.path(), size).into_drawing_area();
            draw(&area, rec, index, opt, TextMode::Vector).map_err(|e| fail(e.to_string()))?;
            area.present().map_err(|e| fail(e.to_string()))?;
        }
    }
    Ok(staged.commit()?)
}
