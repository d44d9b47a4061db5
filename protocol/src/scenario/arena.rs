//! The arena's entities as the world and the agents use them: the base rectangle (the
//! preset strip or the file's own), the wall rectangles placed in a given arena kind, and
//! the constrained preset's blocks.

use super::trial::{ArenaConfig, ArenaKind};
use crate::angle::atan2;

/// The most nests an arena may have (every robot measures every nest each tick).
pub const MAX_NESTS: usize = 100;

/// The constrained preset's wall blocks (`default_scenario.toml` gives the same): they
/// leave three corridors 2 m wide, x in [1, 3], [4, 6], [7, 9] for y in [2, 7].
pub const CONSTRAINED_BLOCKS: [[f64; 4]; 4] =
    [[0.0, 2.0, 1.0, 7.0], [3.0, 2.0, 4.0, 7.0], [6.0, 2.0, 7.0, 7.0], [9.0, 2.0, 10.0, 7.0]];

impl ArenaConfig {
    /// The base as the file gives it (unscaled): `base`, else the strip of `base_height`
    /// across the full width.
    pub fn base_rect(&self) -> [f64; 4] {
        self.base.unwrap_or([0.0, 0.0, self.width, self.base_height])
    }

    /// Every wall rectangle placed in `kind` (unscaled): the preset's blocks under the
    /// constrained arena, then `walls`.
    pub fn placed_walls(&self, kind: ArenaKind) -> Vec<[f64; 4]> {
        let blocks = match kind {
            ArenaKind::Open => &[][..],
            ArenaKind::Constrained => &self.blocks[..],
        };
        blocks.iter().chain(&self.walls).copied().collect()
    }
}

/// The base, scaled as the world has it: where robots start (on the grid), unload, are
/// repaired and replaced.
///
/// ```
/// use swarm_protocol::{scenario::Base, Scenario};
/// let b = Base::of(&Scenario::default().arena);
/// assert!(b.contains(5.0, 1.0) && !b.contains(5.0, 3.0));
/// assert_eq!(b.distance(5.0, 5.0), 3.0);
/// assert_eq!(b.heading_from(5.0, 5.0), -std::f64::consts::FRAC_PI_2);
/// assert_eq!(b.exit_heading, std::f64::consts::FRAC_PI_2);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Base {
    /// Left edge, m.
    pub x0: f64,
    /// Bottom edge, m.
    pub y0: f64,
    /// Right edge, m.
    pub x1: f64,
    /// Top edge, m.
    pub y1: f64,
    /// The way out of the base toward the most open floor: the heading (0, pi/2, pi or
    /// -pi/2) across the side with the widest stretch of arena beyond it.
    pub exit_heading: f64,
}

impl Base {
    /// The base of the arena `a`, scaled.
    pub fn of(a: &ArenaConfig) -> Self {
        let k = a.scale;
        let [x0, y0, x1, y1] = a.base_rect().map(|v| v * k);
        let (w, h) = (a.width * k, a.height * k);
        use std::f64::consts::{FRAC_PI_2, PI};
        // Ties go to the first: the paper's strip has room only above it.
        let sides = [(h - y1, FRAC_PI_2), (w - x1, 0.0), (x0, PI), (y0, -FRAC_PI_2)];
        let exit_heading = sides.iter().fold(sides[0], |best, s| if s.0 > best.0 { *s } else { best }).1;
        Self { x0, y0, x1, y1, exit_heading }
    }

    /// True if `(x, y)` is inside the base (its edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.x0 <= x && x <= self.x1 && self.y0 <= y && y <= self.y1
    }

    /// Distance from `(x, y)` to the base, m (0 inside).
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = self.offset(x, y);
        // Exact along one axis, as the strip's `y - base_height` always was.
        match (dx == 0.0, dy == 0.0) {
            (true, _) => dy.abs(),
            (_, true) => dx.abs(),
            _ => dx.hypot(dy),
        }
    }

    /// The heading of the straight line from `(x, y)` to the nearest point of the base
    /// (Algorithm 1's return); straight down (-pi/2) from inside, as for the strip.
    pub fn heading_from(&self, x: f64, y: f64) -> f64 {
        use std::f64::consts::{FRAC_PI_2, PI};
        let (dx, dy) = self.offset(x, y);
        if dx == 0.0 && dy == 0.0 {
            -FRAC_PI_2
        } else if dx == 0.0 {
            FRAC_PI_2.copysign(dy)
        } else if dy == 0.0 {
            if dx > 0.0 {
                0.0
            } else {
                PI
            }
        } else {
            atan2(dy, dx)
        }
    }

    /// The vector from `(x, y)` to the nearest point of the base.
    fn offset(&self, x: f64, y: f64) -> (f64, f64) {
        let along = |v: f64, lo: f64, hi: f64| {
            if v < lo {
                lo - v
            } else if v > hi {
                hi - v
            } else {
                0.0
            }
        };
        (along(x, self.x0, self.x1), along(y, self.y0, self.y1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn the_presets_read_back_to_their_arena_kind() {
        for kind in [ArenaKind::Open, ArenaKind::Constrained] {
            let s = Scenario::from_toml_str(&crate::scenario::preset_toml(kind)).unwrap();
            let mut expected = Scenario::default();
            expected.trial.arena = kind;
            assert_eq!(s, expected);
        }
        assert_eq!(Scenario::default().arena.blocks, CONSTRAINED_BLOCKS);
    }

    #[test]
    fn a_base_on_the_left_is_left_to_the_right() {
        let mut s = Scenario::default();
        s.arena.base = Some([0.0, 0.0, 2.0, 10.0]);
        let b = Base::of(&s.arena);
        assert_eq!(b.exit_heading, 0.0);
        assert_eq!(b.heading_from(5.0, 3.0), PI);
        assert_eq!(b.distance(5.0, 3.0), 3.0);
        let mut s = Scenario::default();
        s.arena.base = Some([4.0, 4.0, 6.0, 6.0]);
        let b = Base::of(&s.arena);
        assert_eq!(b.heading_from(5.0, 9.0), -FRAC_PI_2);
        assert_eq!(b.heading_from(5.0, 1.0), FRAC_PI_2);
        assert_eq!(b.heading_from(1.0, 5.0), 0.0);
        assert!((b.heading_from(9.0, 9.0) + 3.0 * PI / 4.0).abs() < 1e-12);
        assert!((b.distance(9.0, 9.0) - 3.0 * 2f64.sqrt()).abs() < 1e-12);
        assert!(b.contains(4.0, 6.0) && !b.contains(3.9, 5.0));
    }
}
