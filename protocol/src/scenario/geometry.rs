//! The arena's geometry as a whole: every nest on the open floor above the base, every
//! wall block inside the arena and above the base, room in the base for the starting grid,
//! and a way from the base to every nest. Each refusal names the entity (`arena.nests[1]`,
//! `arena.blocks[0]`, `trial.robots`) and what is accepted, in the file's own (unscaled)
//! numbers; the checks themselves use the scaled arena, as the world does, because the
//! robots' size does not scale.

use super::trial::{ArenaConfig, ArenaKind, RobotConfig, TrialConfig};
use crate::error::ConfigError;

/// The smallest gap the world leaves between robots on its starting grid, m
/// (`world/src/spawn.rs`, `SPAWN_GAP`; `tests/bad_inputs.rs` checks the two agree).
pub const SPAWN_GAP: f64 = 0.05;

/// The most wall blocks an arena may have (the constrained arena has 4; every robot is
/// checked against every block each tick).
pub const MAX_BLOCKS: usize = 100;

/// Every nest's disc inside the arena and clear of the base strip, where robots start and
/// unload (a nest there makes foraging a no-op); under the constrained arena, no nest
/// centre inside a block.
pub fn nests(a: &ArenaConfig, kind: ArenaKind) -> Result<(), ConfigError> {
    let r = a.nest_radius;
    let widest = (a.width / 2.0).min((a.height - a.base_height) / 2.0);
    if r > widest {
        return Err(ConfigError::new(
            "arena.nest_radius",
            format!(
                "a radius that leaves a nest room between the walls and above the base: at most {widest}"
            ),
            r,
        ));
    }
    let (x0, x1, y0, y1) = (r, a.width - r, a.base_height + r, a.height - r);
    for (i, n) in a.nests.iter().enumerate() {
        if !(x0 <= n[0] && n[0] <= x1 && y0 <= n[1] && n[1] <= y1) {
            return Err(ConfigError::new(
                format!("arena.nests[{i}]"),
                format!(
                    "a centre whose disc of nest_radius = {r} lies inside the walls and above the base \
                     (base_height = {}): x in [{x0}, {x1}], y in [{y0}, {y1}]",
                    a.base_height
                ),
                format!("[{}, {}]", n[0], n[1]),
            ));
        }
        if kind == ArenaKind::Constrained {
            if let Some(b) = a.blocks.iter().position(|b| inside(b, n[0], n[1])) {
                return Err(ConfigError::new(
                    format!("arena.nests[{i}]"),
                    "a centre outside every wall block",
                    format!("[{}, {}], inside arena.blocks[{b}] = {:?}", n[0], n[1], a.blocks[b]),
                ));
            }
        }
    }
    Ok(())
}

/// Under the constrained arena: at most [`MAX_BLOCKS`] blocks, each inside the arena and
/// above the base (robots start spread across the whole base, so a block there would
/// hold some of them inside a wall).
pub fn blocks(a: &ArenaConfig, kind: ArenaKind) -> Result<(), ConfigError> {
    if kind != ArenaKind::Constrained {
        return Ok(());
    }
    if a.blocks.len() > MAX_BLOCKS {
        return Err(ConfigError::new("arena.blocks", format!("at most {MAX_BLOCKS} blocks"), a.blocks.len()));
    }
    for (i, b) in a.blocks.iter().enumerate() {
        let accepted = if b[0] < 0.0 || b[2] > a.width || b[1] < 0.0 || b[3] > a.height {
            format!("a block inside the arena, [0, {}] x [0, {}]", a.width, a.height)
        } else if b[1] < a.base_height {
            format!(
                "a block above the base, y0 >= base_height = {} (robots start across the base)",
                a.base_height
            )
        } else {
            continue;
        };
        return Err(ConfigError::new(format!("arena.blocks[{i}]"), accepted, format!("{b:?}")));
    }
    Ok(())
}

/// Room for the robots: the world's starting grid must hold `trial.robots` in the base,
/// and under the constrained arena a robot must be able to drive from the base to every
/// nest.
pub fn room(t: &TrialConfig, a: &ArenaConfig, robot: &RobotConfig) -> Result<(), ConfigError> {
    let fits = base_capacity(a, robot);
    if t.robots > fits {
        return Err(ConfigError::new(
            "trial.robots",
            format!(
                "at most {fits} robots fit in the base of this arena, {SPAWN_GAP} m apart \
                 (raise arena.scale or arena.base_height)"
            ),
            t.robots,
        ));
    }
    if t.arena == ArenaKind::Constrained {
        if let Some(i) = (0..a.nests.len()).find(|&i| !reachable(a, robot.radius, i)) {
            return Err(ConfigError::new(
                "arena.blocks",
                "blocks that leave a way from the base to every nest as wide as a robot \
                 (2 * robot.radius)",
                format!("blocks that wall arena.nests[{i}] off from the base"),
            ));
        }
    }
    Ok(())
}

/// How many robots the world's starting grid fits in the base: cells of at least one
/// robot's width plus [`SPAWN_GAP`], as `world/src/spawn.rs` lays them out.
pub fn base_capacity(a: &ArenaConfig, robot: &RobotConfig) -> u32 {
    let k = a.scale;
    let (w, h) = (a.width * k, a.base_height * k);
    let min_cell = 2.0 * robot.radius + SPAWN_GAP;
    let cols = (w / min_cell).floor() as u32;
    let rows = (h / min_cell).floor() as u32;
    cols.saturating_mul(rows)
}

/// True if `(x, y)` lies strictly inside block `b`.
fn inside(b: &[f64; 4], x: f64, y: f64) -> bool {
    b[0] < x && x < b[2] && b[1] < y && y < b[3]
}

/// True if a robot's centre can go from the base to a point of nest `i`'s disc.
///
/// The room a robot's centre has is the arena shrunk by its radius, less every block grown
/// by it (as a box: a little more than the true rounded corner, so a gap squeezed between
/// two corners may be refused). Cut along every edge of those boxes, that room is a grid
/// of rectangles each wholly free or wholly blocked; a flood fill over the free ones,
/// from those in the base, must reach one that touches the nest.
fn reachable(a: &ArenaConfig, r: f64, nest: usize) -> bool {
    let k = a.scale;
    let grown: Vec<[f64; 4]> =
        a.blocks.iter().map(|b| [b[0] * k - r, b[1] * k - r, b[2] * k + r, b[3] * k + r]).collect();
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
        !grown.iter().any(|b| inside(b, cx, cy))
    };
    let n = a.nests[nest];
    let (nx0, ny0, nr) = (n[0] * k, n[1] * k, a.nest_radius * k);
    let touches_nest = |i: usize, j: usize| {
        let dx = (xs[i] - nx0).max(0.0).max(nx0 - xs[i + 1]);
        let dy = (ys[j] - ny0).max(0.0).max(ny0 - ys[j + 1]);
        dx * dx + dy * dy < nr * nr
    };
    let base_top = a.base_height * k - r;
    let mut seen = vec![false; nx * ny];
    let mut todo: Vec<(usize, usize)> = (0..nx)
        .flat_map(|i| (0..ny).map(move |j| (i, j)))
        .filter(|&(i, j)| ys[j] < base_top && free(i, j))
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
        // The same wall in the open arena is not there.
        s.arena.blocks = vec![[0.0, 2.0, 10.0, 7.0]];
        s.trial.arena = ArenaKind::Open;
        s.validate().unwrap();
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
        assert!(e.field == "arena.blocks[0]" && e.accepted.contains("above the base"), "{e}");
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
