//! The arena's geometry as a whole: every nest on the open floor, clear of the base and of
//! the other nests; every wall rectangle (the preset's blocks, the file's walls) inside
//! the arena and clear of the base; the base and the start region inside the arena; room
//! for the starting robots; and a way from the base to every nest. Each refusal names the
//! entity (`arena.nests[1]`, `arena.blocks[0]`, `arena.walls[2]`, `arena.base`,
//! `arena.starts.region`, `trial.robots`) and what is accepted, in the file's own
//! (unscaled) numbers; the checks that involve the robots' size use the scaled arena, as
//! the world does, because the robots' size does not scale.

use super::arena::CONSTRAINED_BLOCKS;
use super::trial::{ArenaConfig, ArenaKind, RobotConfig, Starts, TrialConfig};
use crate::error::ConfigError;

/// The smallest gap the world leaves between robots placed at the start, m
/// (`world/src/spawn.rs`, `SPAWN_GAP`; `tests/bad_inputs.rs` checks the two agree).
pub const SPAWN_GAP: f64 = 0.05;

/// The most wall rectangles an arena may have, blocks and walls together (the
/// constrained arena has 4; every robot is checked against every one each tick).
pub const MAX_BLOCKS: usize = 100;

/// Uniform starts are drawn one by one at random, so they need more room than the grid:
/// at most this share of the grid's capacity of the region (random discs jam near 0.55 of
/// the plane; half the grid's 0.79 leaves the draws plenty of free floor).
const UNIFORM_SHARE_OF_GRID: u32 = 2;

/// The name of wall rectangle `i` of [`ArenaConfig::placed_walls`] in the file.
fn wall_name(a: &ArenaConfig, kind: ArenaKind, i: usize) -> String {
    let blocks = if kind == ArenaKind::Constrained { a.blocks.len() } else { 0 };
    if i < blocks {
        format!("arena.blocks[{i}]")
    } else {
        format!("arena.walls[{}]", i - blocks)
    }
}

/// Every nest's disc inside the arena and clear of the base, where robots start and
/// unload (a nest there makes foraging a no-op), and of every other nest; no nest centre
/// inside a wall rectangle.
pub fn nests(a: &ArenaConfig, kind: ArenaKind) -> Result<(), ConfigError> {
    let r = a.nest_radius;
    let widest = match a.base {
        None => (a.width / 2.0).min((a.height - a.base_height) / 2.0),
        Some(_) => (a.width / 2.0).min(a.height / 2.0),
    };
    if r > widest {
        return Err(ConfigError::new(
            "arena.nest_radius",
            format!(
                "a radius that leaves a nest room between the walls and beside the base: at most {widest}"
            ),
            r,
        ));
    }
    let base = a.base_rect();
    let (x0, x1, y0, y1) = (r, a.width - r, r, a.height - r);
    let walls = a.placed_walls(kind);
    for (i, n) in a.nests.iter().enumerate() {
        let inside = x0 <= n[0] && n[0] <= x1 && y0 <= n[1] && n[1] <= y1;
        if !inside || rect_distance(&base, n[0], n[1]) < r {
            return Err(ConfigError::new(
                format!("arena.nests[{i}]"),
                format!(
                    "a centre whose disc of nest_radius = {r} lies inside the walls (x in [{x0}, {x1}], \
                     y in [{y0}, {y1}]) and clear of the base {base:?}"
                ),
                format!("[{}, {}]", n[0], n[1]),
            ));
        }
        if let Some(b) = walls.iter().position(|b| inside_rect(b, n[0], n[1])) {
            return Err(ConfigError::new(
                format!("arena.nests[{i}]"),
                "a centre outside every wall rectangle",
                format!("[{}, {}], inside {} = {:?}", n[0], n[1], wall_name(a, kind, b), walls[b]),
            ));
        }
        if let Some(j) = (0..i).find(|&j| (a.nests[j][0] - n[0]).hypot(a.nests[j][1] - n[1]) < 2.0 * r) {
            return Err(ConfigError::new(
                format!("arena.nests[{i}]"),
                format!("a nest whose disc does not overlap another's (centres at least 2 * nest_radius = {} apart)", 2.0 * r),
                format!("[{}, {}], overlapping arena.nests[{j}] = {:?}", n[0], n[1], a.nests[j]),
            ));
        }
    }
    Ok(())
}

/// The wall rectangles: under the open arena no corridor blocks but the preset's
/// (which it does not place), so none is silently dropped; at most [`MAX_BLOCKS`] placed,
/// each inside the arena and clear of the base (robots start across the base, so a wall
/// there would hold some of them inside it).
pub fn blocks(a: &ArenaConfig, kind: ArenaKind) -> Result<(), ConfigError> {
    if kind == ArenaKind::Open && !a.blocks.is_empty() && a.blocks != CONSTRAINED_BLOCKS {
        return Err(ConfigError::new(
            "arena.blocks",
            "under trial.arena = \"open\" the constrained preset's blocks (not placed) or none: \
             walls in the open arena go in arena.walls, or set trial.arena = \"constrained\"",
            format!("{:?}", a.blocks),
        ));
    }
    let walls = a.placed_walls(kind);
    if walls.len() > MAX_BLOCKS {
        let field = if a.walls.is_empty() { "arena.blocks" } else { "arena.walls" };
        return Err(ConfigError::new(
            field,
            format!("at most {MAX_BLOCKS} wall rectangles, blocks and walls together"),
            walls.len(),
        ));
    }
    let base = a.base_rect();
    for (i, b) in walls.iter().enumerate() {
        let accepted = if b[0] < 0.0 || b[2] > a.width || b[1] < 0.0 || b[3] > a.height {
            format!("a rectangle inside the arena, [0, {}] x [0, {}]", a.width, a.height)
        } else if overlap(b, &base) {
            format!("a rectangle clear of the base {base:?} (robots start across the base)")
        } else {
            continue;
        };
        return Err(ConfigError::new(wall_name(a, kind, i), accepted, format!("{b:?}")));
    }
    Ok(())
}

/// The base and the start region inside the arena; the start region clear of every wall
/// rectangle.
pub fn base(a: &ArenaConfig, kind: ArenaKind) -> Result<(), ConfigError> {
    let within = |b: &[f64; 4]| 0.0 <= b[0] && b[2] <= a.width && 0.0 <= b[1] && b[3] <= a.height;
    let arena = format!("a rectangle inside the arena, [0, {}] x [0, {}]", a.width, a.height);
    if let Some(b) = &a.base {
        if !within(b) {
            return Err(ConfigError::new("arena.base", arena, format!("{b:?}")));
        }
    }
    if let Starts::Uniform { region: Some(r) } = &a.starts {
        if !within(r) {
            return Err(ConfigError::new("arena.starts.region", arena, format!("{r:?}")));
        }
        let walls = a.placed_walls(kind);
        if let Some(w) = walls.iter().position(|w| overlap(w, r)) {
            return Err(ConfigError::new(
                "arena.starts.region",
                "a rectangle clear of every wall rectangle",
                format!("{r:?}, overlapping {} = {:?}", wall_name(a, kind, w), walls[w]),
            ));
        }
    }
    Ok(())
}

/// Room for the robots: the starting grid must hold `trial.robots` in the base (uniform
/// starts: half as many in their region), and a robot must be able to drive from the base
/// to every nest past the wall rectangles.
pub fn room(t: &TrialConfig, a: &ArenaConfig, robot: &RobotConfig) -> Result<(), ConfigError> {
    let (fits, raise) = match a.starts {
        Starts::Grid => (capacity(a.base_rect(), a.scale, robot), "arena.scale or the base"),
        Starts::Uniform { region } => (
            capacity(region.unwrap_or(a.base_rect()), a.scale, robot) / UNIFORM_SHARE_OF_GRID,
            "arena.scale or arena.starts.region",
        ),
    };
    if t.robots > fits {
        let where_ = if a.starts.is_grid() { "in the base" } else { "drawn at random in the start region" };
        return Err(ConfigError::new(
            "trial.robots",
            format!("at most {fits} robots fit {where_} of this arena, {SPAWN_GAP} m apart (raise {raise})"),
            t.robots,
        ));
    }
    let walls = a.placed_walls(t.arena);
    if !walls.is_empty() {
        if let Some(i) = (0..a.nests.len()).find(|&i| !reachable(a, &walls, robot.radius, i)) {
            let field = if a.walls.is_empty() { "arena.blocks" } else { "arena.walls" };
            return Err(ConfigError::new(
                field,
                "wall rectangles that leave a way from the base to every nest as wide as a robot \
                 (2 * robot.radius)",
                format!("rectangles that wall arena.nests[{i}] off from the base"),
            ));
        }
    }
    Ok(())
}

/// How many robots the world's starting grid fits in `rect` (unscaled) at `scale`: cells
/// of at least one robot's width plus [`SPAWN_GAP`], as `world/src/spawn.rs` lays them
/// out.
pub fn capacity(rect: [f64; 4], scale: f64, robot: &RobotConfig) -> u32 {
    let k = scale;
    let (w, h) = ((rect[2] - rect[0]) * k, (rect[3] - rect[1]) * k);
    let min_cell = 2.0 * robot.radius + SPAWN_GAP;
    let cols = (w / min_cell).floor() as u32;
    let rows = (h / min_cell).floor() as u32;
    cols.saturating_mul(rows)
}

/// True if the interiors of two rectangles overlap (touching is allowed).
fn overlap(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Distance from `(x, y)` to rectangle `b` (0 inside).
fn rect_distance(b: &[f64; 4], x: f64, y: f64) -> f64 {
    let dx = (b[0] - x).max(0.0).max(x - b[2]);
    let dy = (b[1] - y).max(0.0).max(y - b[3]);
    dx.hypot(dy)
}

/// True if `(x, y)` lies strictly inside rectangle `b`.
fn inside_rect(b: &[f64; 4], x: f64, y: f64) -> bool {
    b[0] < x && x < b[2] && b[1] < y && y < b[3]
}

/// True if a robot's centre can go from the base to a point of nest `i`'s disc.
///
/// The room a robot's centre has is the arena shrunk by its radius, less every block grown
/// by it (as a box: a little more than the true rounded corner, so a gap squeezed between
/// two corners may be refused). Cut along every edge of those boxes, that room is a grid
/// of rectangles each wholly free or wholly blocked; a flood fill over the free ones,
/// from those in the base, must reach one that touches the nest.
fn reachable(a: &ArenaConfig, walls: &[[f64; 4]], r: f64, nest: usize) -> bool {
    let k = a.scale;
    let grown: Vec<[f64; 4]> =
        walls.iter().map(|b| [b[0] * k - r, b[1] * k - r, b[2] * k + r, b[3] * k + r]).collect();
    let (w, h) = (a.width * k, a.height * k);
    let cuts = |lo: f64, hi: f64, edges: &mut dyn Iterator<Item = f64>| {
        let mut c: Vec<f64> = edges.filter(|e| lo < *e && *e < hi).chain([lo, hi]).collect();
        c.sort_by(f64::total_cmp);
        c.dedup();
        c
    };
    let xs = cuts(r, w - r, &mut grown.iter().flat_map(|b| [b[0], b[2]]));
    let ys = cuts(r, h - r, &mut grown.iter().flat_map(|b| [b[1], b[3]]));
    if xs.len() < 2 || ys.len() < 2 {
        return false;
    }
    let (nx, ny) = (xs.len() - 1, ys.len() - 1);
    let free = |i: usize, j: usize| {
        let (cx, cy) = ((xs[i] + xs[i + 1]) / 2.0, (ys[j] + ys[j + 1]) / 2.0);
        !grown.iter().any(|b| inside_rect(b, cx, cy))
    };
    let n = a.nests[nest];
    let (nx0, ny0, nr) = (n[0] * k, n[1] * k, a.nest_radius * k);
    let touches_nest = |i: usize, j: usize| {
        let dx = (xs[i] - nx0).max(0.0).max(nx0 - xs[i + 1]);
        let dy = (ys[j] - ny0).max(0.0).max(ny0 - ys[j + 1]);
        dx * dx + dy * dy < nr * nr
    };
    // Cells a robot's centre in the base reaches: those overlapping the base shrunk by r.
    let [bx0, by0, bx1, by1] = a.base_rect().map(|v| v * k);
    let in_base =
        |i: usize, j: usize| xs[i] < bx1 - r && xs[i + 1] > bx0 + r && ys[j] < by1 - r && ys[j + 1] > by0 + r;
    let mut seen = vec![false; nx * ny];
    let mut todo: Vec<(usize, usize)> = (0..nx)
        .flat_map(|i| (0..ny).map(move |j| (i, j)))
        .filter(|&(i, j)| in_base(i, j) && free(i, j))
        .collect();
    for &(i, j) in &todo {
        seen[j * nx + i] = true;
    }
    while let Some((i, j)) = todo.pop() {
        if touches_nest(i, j) {
            return true;
        }
        let around = [(i.wrapping_sub(1), j), (i + 1, j), (i, j.wrapping_sub(1)), (i, j + 1)];
        for (a, b) in around {
            if a < nx && b < ny && !seen[b * nx + a] && free(a, b) {
                seen[b * nx + a] = true;
                todo.push((a, b));
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    fn constrained() -> Scenario {
        let mut s = Scenario::default();
        s.trial.arena = ArenaKind::Constrained;
        s
    }

    #[test]
    fn the_papers_arenas_pass_at_every_scale() {
        for k in [0.5, 1.0, 2.0, 4.47, 10.0] {
            let mut s = constrained();
            s.arena.scale = k;
            s.validate().unwrap();
            s.trial.arena = ArenaKind::Open;
            s.validate().unwrap();
        }
        assert_eq!(Scenario::default().base_capacity(), 38 * 7);
    }

    #[test]
    fn a_wall_with_no_gap_a_robot_fits_through_cuts_the_nests_off() {
        let mut s = constrained();
        s.arena.blocks = vec![[0.0, 5.0, 4.95, 6.0], [5.05, 5.0, 10.0, 6.0]];
        assert_eq!(s.validate().unwrap_err().field, "arena.blocks");
        s.arena.blocks = vec![[0.0, 5.0, 4.7, 6.0], [5.3, 5.0, 10.0, 6.0]];
        s.validate().unwrap();
        // Under the open arena, blocks of one's own are refused rather than dropped; the
        // same wall in arena.walls is placed, and checked.
        s.arena.blocks = vec![[0.0, 2.0, 10.0, 7.0]];
        s.trial.arena = ArenaKind::Open;
        assert_eq!(s.validate().unwrap_err().field, "arena.blocks");
        s.arena.blocks = vec![];
        s.validate().unwrap();
        s.arena.walls = vec![[0.0, 2.0, 10.0, 7.0]];
        assert_eq!(s.validate().unwrap_err().field, "arena.walls");
        s.arena.walls = vec![[0.0, 5.0, 4.7, 6.0], [5.3, 5.0, 10.0, 6.0]];
        s.validate().unwrap();
    }

    #[test]
    fn walls_base_starts_and_nests_are_placed_in_any_arena() {
        let mut s = Scenario::default();
        s.arena.walls = vec![[4.0, 4.0, 6.0, 5.0], [1.0, 1.0, 2.0, 3.0]];
        let e = s.validate().unwrap_err();
        assert!(e.field == "arena.walls[1]" && e.accepted.contains("clear of the base"), "{e}");
        s.arena.walls.pop();
        s.validate().unwrap();
        s.arena.nests.push([5.0, 4.5]);
        let e = s.validate().unwrap_err();
        assert!(e.field == "arena.nests[3]" && e.got.contains("arena.walls[0]"), "{e}");
        s.arena.nests[3] = [6.0, 8.5];
        let e = s.validate().unwrap_err();
        assert!(e.field == "arena.nests[3]" && e.got.contains("arena.nests[1]"), "{e}");
        // A base on the left side: the nests must clear it, walls too.
        let mut s = Scenario::default();
        s.arena.base = Some([0.0, 0.0, 2.0, 10.0]);
        s.arena.nests = vec![[5.0, 2.0], [8.0, 5.0], [5.0, 8.0], [8.0, 8.0], [8.0, 2.0]];
        s.validate().unwrap();
        assert_eq!(s.base_capacity(), 7 * 38);
        s.arena.nests.push([2.5, 5.0]);
        assert_eq!(s.validate().unwrap_err().field, "arena.nests[5]");
        s.arena.nests.pop();
        s.arena.base = Some([-1.0, 0.0, 2.0, 10.0]);
        assert_eq!(s.validate().unwrap_err().field, "arena.base");
        s.arena.base = Some([0.0, 0.0, 2.0, 10.0]);
        s.arena.starts = Starts::Uniform { region: Some([3.0, 3.0, 7.0, 7.0]) };
        s.validate().unwrap();
        s.arena.walls = vec![[6.0, 6.0, 6.5, 6.5]];
        let e = s.validate().unwrap_err();
        assert!(e.field == "arena.starts.region" && e.got.contains("arena.walls[0]"), "{e}");
        s.arena.walls.clear();
        s.arena.starts = Starts::Uniform { region: Some([3.0, 3.0, 3.6, 3.6]) };
        s.trial.robots = 3;
        let e = s.validate().unwrap_err();
        assert!(e.field == "trial.robots" && e.accepted.contains("at most 2 "), "{e}");
        s.arena.nests.clear();
        assert_eq!(s.validate().unwrap_err().field, "arena.nests");
    }

    #[test]
    fn nests_and_blocks_are_placed() {
        let mut s = Scenario::default();
        s.arena.nests[1] = [5.0, 2.5];
        assert_eq!(s.validate().unwrap_err().field, "arena.nests[1]");
        let mut s = Scenario::default();
        s.arena.nest_radius = 4.5;
        let e = s.validate().unwrap_err();
        assert!(e.field == "arena.nest_radius" && e.accepted.contains("at most 4"), "{e}");
        let mut s = constrained();
        s.arena.blocks.push([4.0, 7.5, 6.0, 8.5]);
        let e = s.validate().unwrap_err();
        assert_eq!(e.field, "arena.nests[1]");
        assert!(e.got.contains("arena.blocks[4]"), "{e}");
        let mut s = constrained();
        s.arena.blocks = vec![[0.0, 1.0, 1.0, 7.0]];
        let e = s.validate().unwrap_err();
        assert!(e.field == "arena.blocks[0]" && e.accepted.contains("clear of the base"), "{e}");
        s.arena.blocks = vec![[9.0, 2.0, 10.5, 7.0]];
        let e = s.validate().unwrap_err();
        assert!(e.field == "arena.blocks[0]" && e.accepted.contains("inside the arena"), "{e}");
    }

    #[test]
    fn the_base_must_hold_the_swarm() {
        let mut s = Scenario::default();
        s.trial.robots = 267;
        let e = s.validate().unwrap_err();
        assert!(e.field == "trial.robots" && e.accepted.contains("at most 266"), "{e}");
        s.arena.scale = 2.0;
        s.validate().unwrap();
    }
}
