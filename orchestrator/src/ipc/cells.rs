//! The arena cut into cells for routing `local` exchange over shared memory.

use swarm_protocol::Scenario;

/// How far past `R_c` an agent subscribes, m: it subscribes at tick `t - 1` for what is
/// sent at `t`, robots move at most `v_max / tick_hz` (3.7 cm) per tick, and a sender
/// keeps publishing on a cell it has just left for up to [`CELL_HYSTERESIS_M`]; a metre
/// covers both with room for contact pushes.
pub const CELL_MARGIN_M: f64 = 1.0;

/// A sender keeps publishing on its cell until it is this far outside it, m: a robot
/// waiting on a cell border would otherwise switch services every tick.
pub const CELL_HYSTERESIS_M: f64 = 0.5;

/// The arena cut into square cells for routing `local` exchange: a robot publishes on
/// the service of the cell it is in and subscribes to the cells within
/// `R_c + CELL_MARGIN_M` of it, so it drains only what its neighbourhood sent.
///
/// ```
/// use swarm_orchestrator::ipc::cells::CellGrid;
/// use swarm_protocol::{Exchange, Scenario};
/// let mut s = Scenario::default();
/// assert!(CellGrid::of(&s).is_none()); // global exchange broadcasts
/// s.communication.exchange = Exchange::Local;
/// s.communication.range_m = 2.0;
/// let g = CellGrid::of(&s).unwrap();
/// assert_eq!((g.cols, g.rows), (4, 4)); // 3 m cells over 10 m
/// assert_eq!(g.cell_of(9.9, 0.1), 3);
/// assert_eq!(g.cells_near(0.5, 0.5, 1.0), vec![0]);
/// assert_eq!(g.cells_near(2.9, 0.5, 1.0).len(), 2);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellGrid {
    /// Cells across (x).
    pub cols: usize,
    /// Cells up (y).
    pub rows: usize,
    /// Side of a cell, m.
    pub size: f64,
    /// How far from a robot the cells it subscribes to may be: `R_c + CELL_MARGIN_M`.
    pub reach: f64,
    /// Where robots appear, m: the rectangle `[x0, y0, x1, y1]` around the base (where
    /// replacements appear) and the start region.
    pub arrivals: [f64; 4],
}

impl CellGrid {
    /// At most this many cells a side: cells are never smaller than the arena over 32.
    pub const MAX_SIDE: usize = 32;

    /// The grid of `s`, `None` under global exchange.
    pub fn of(s: &Scenario) -> Option<Self> {
        if s.communication.exchange != swarm_protocol::Exchange::Local {
            return None;
        }
        let (w, h) = (s.arena.width * s.arena.scale, s.arena.height * s.arena.scale);
        let reach = s.communication.range_m + CELL_MARGIN_M;
        let size = reach.max(w.max(h) / Self::MAX_SIDE as f64);
        let side = |len: f64| ((len / size).ceil() as usize).clamp(1, Self::MAX_SIDE);
        Some(Self { cols: side(w), rows: side(h), size, reach, arrivals: arrivals(s) })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cols * self.rows
    }

    /// Always false (a grid has a cell).
    pub fn is_empty(&self) -> bool {
        false
    }

    fn col(&self, x: f64) -> usize {
        ((x / self.size).floor().max(0.0) as usize).min(self.cols - 1)
    }

    fn row(&self, y: f64) -> usize {
        ((y / self.size).floor().max(0.0) as usize).min(self.rows - 1)
    }

    /// The cell of the point `(x, y)` (clamped into the grid).
    pub fn cell_of(&self, x: f64, y: f64) -> usize {
        self.row(y) * self.cols + self.col(x)
    }

    /// Distance from `(x, y)` to the square of `cell`, m (0 inside it).
    pub fn distance_to(&self, cell: usize, x: f64, y: f64) -> f64 {
        let (x0, y0) = ((cell % self.cols) as f64 * self.size, (cell / self.cols) as f64 * self.size);
        let dx = (x0 - x).max(0.0).max(x - (x0 + self.size));
        let dy = (y0 - y).max(0.0).max(y - (y0 + self.size));
        (dx * dx + dy * dy).sqrt()
    }

    /// The cell a sender at `(x, y)` publishes on, having published on `current`: it stays
    /// until it is [`CELL_HYSTERESIS_M`] outside it.
    pub fn sending_cell(&self, current: Option<usize>, x: f64, y: f64) -> usize {
        match current {
            Some(c) if c < self.len() && self.distance_to(c, x, y) <= CELL_HYSTERESIS_M => c,
            _ => self.cell_of(x, y),
        }
    }

    /// The cells whose square lies within `r` of `(x, y)`, in index order.
    pub fn cells_near(&self, x: f64, y: f64, r: f64) -> Vec<usize> {
        let mut out = Vec::new();
        let (c0, c1) = (self.col(x - r), self.col(x + r));
        let (r0, r1) = (self.row(y - r), self.row(y + r));
        for row in r0..=r1 {
            for col in c0..=c1 {
                if self.distance_to(row * self.cols + col, x, y) <= r {
                    out.push(row * self.cols + col);
                }
            }
        }
        out
    }

    /// The cells a robot subscribes to at `pose` (`x`, `y`): those within [`Self::reach`];
    /// for a robot not in the arena (a waiting replacement, or before its first
    /// observation), every cell within reach of the base, where it will appear.
    pub fn subscribed(&self, pose: Option<[f64; 2]>) -> Vec<usize> {
        match pose {
            Some([x, y]) if self.contains(x, y) => self.cells_near(x, y, self.reach),
            _ => {
                let [x0, y0, x1, y1] = self.arrivals;
                let (cols, rows) = (
                    self.col(x0 - self.reach)..=self.col(x1 + self.reach),
                    self.row(y0 - self.reach)..=self.row(y1 + self.reach),
                );
                rows.flat_map(|r| cols.clone().map(move |c| r * self.cols + c)).collect()
            }
        }
    }

    /// The cells a robot at `pose` keeps subscriptions to once it has them: those within
    /// `reach + CELL_MARGIN_M` (hysteresis; see [`Self::subscribed`] for one not in the
    /// arena).
    pub fn kept(&self, pose: Option<[f64; 2]>) -> Vec<usize> {
        match pose {
            Some([x, y]) if self.contains(x, y) => self.cells_near(x, y, self.reach + CELL_MARGIN_M),
            _ => self.subscribed(pose),
        }
    }

    /// True if `(x, y)` is inside the grid's rectangle.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x.is_finite()
            && y.is_finite()
            && (0.0..=self.cols as f64 * self.size).contains(&x)
            && (0.0..=self.rows as f64 * self.size).contains(&y)
    }
}

/// The rectangle around the base and the start region of `s`, scaled.
fn arrivals(s: &Scenario) -> [f64; 4] {
    let k = s.arena.scale;
    let base = s.arena.base_rect();
    let region = match s.arena.starts {
        swarm_protocol::scenario::Starts::Uniform { region: Some(r) } => r,
        _ => base,
    };
    [
        base[0].min(region[0]) * k,
        base[1].min(region[1]) * k,
        base[2].max(region[2]) * k,
        base[3].max(region[3]) * k,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robots_cells_cover_every_sender_it_can_hear_next_tick() {
        // Subscriptions made at t - 1 around A must hold the cell of every B that sends
        // at t from within R_c plus three ticks' moves of A's position at t - 1.
        let mut s = Scenario::default();
        s.communication.exchange = swarm_protocol::Exchange::Local;
        s.arena.scale = 3.0;
        for range in [0.5, 2.0, 5.0, 40.0] {
            s.communication.range_m = range;
            let g = CellGrid::of(&s).unwrap();
            let step = 0.11;
            let mut k = 0u32;
            for i in 0..60 {
                for j in 0..60 {
                    let (ax, ay) = (i as f64 * 0.5 + 0.01, j as f64 * 0.5 + 0.01);
                    let near = g.subscribed(Some([ax, ay]));
                    let kept = g.kept(Some([ax, ay]));
                    assert!(near.iter().all(|c| kept.contains(c)));
                    for d in 0..16 {
                        k += 1;
                        let phi = d as f64 * std::f64::consts::TAU / 16.0 + (k % 7) as f64 * 0.1;
                        let r = (range + step) * ((k % 5) as f64 / 4.0);
                        let (bx, by) = (ax + r * phi.cos(), ay + r * phi.sin());
                        if g.contains(bx, by) {
                            assert!(
                                near.contains(&g.cell_of(bx, by)),
                                "R_c {range}: A ({ax}, {ay}) B ({bx}, {by})"
                            );
                        }
                    }
                }
            }
            // robots not in the arena listen on every cell within reach of the base
            let waiting = g.subscribed(None);
            assert!(waiting.contains(&g.cell_of(29.0, s.arena.base_height * 3.0 + range)));
        }
    }
}
