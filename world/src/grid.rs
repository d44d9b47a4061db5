//! A uniform grid of square cells over the arena: which points may lie near a place, so
//! that sensing, collisions and the radio look at a robot's neighbourhood instead of the
//! whole swarm (at constant density, a bounded number of candidates per query).
//!
//! A query returns every point whose coordinates are each within the reach of the place
//! (and a few others nearby), cell by cell. Callers keep their own exact test, and where
//! the order of what they find matters they put it in index order (the order a scan of
//! every point meets it), so the grid changes what is visited, never what is found.
//!
//! ```
//! use nalgebra::Point2;
//! use swarm_world::grid::Grid;
//! let points = [Point2::new(1.0, 1.0), Point2::new(9.0, 9.0), Point2::new(1.5, 0.5)];
//! let mut grid = Grid::default();
//! grid.rebuild([0.0, 0.0, 10.0, 10.0], 2.0, points.iter().copied().enumerate());
//! let mut near = Vec::new();
//! grid.near(Point2::new(1.2, 1.0), 0.5, &mut near);
//! near.sort_unstable();
//! assert_eq!(near, [0, 2]);
//! ```

use nalgebra::Point2;

/// Added to every query's reach, m: covers the rounding of the callers' own distance
/// tests (ulps of coordinates below 10^6 m), so that the grid never misses a point they
/// would accept.
const PAD: f64 = 1e-6;
/// Cells per point at most (and at least this many cells allowed): a huge arena with
/// few robots gets coarser cells instead of a huge table.
const CELLS_PER_POINT: usize = 4;
/// Cells a grid of few points may still have.
const MIN_CELLS: usize = 64;

/// Points binned into square cells: each cell's points in ascending index order.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    x0: f64,
    y0: f64,
    /// `1 / cell side`, 1/m.
    inverse_cell: f64,
    cols: usize,
    rows: usize,
    /// Cell `c` holds `items[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// The position of each of `items`, beside it: a query's callers read the candidates'
    /// positions in order instead of gathering them from all over their own arrays.
    points: Vec<Point2<f64>>,
    // Scratch of `rebuild`, kept to avoid allocating every tick.
    staged: Vec<(u32, Point2<f64>)>,
    cell_of: Vec<u32>,
    cursor: Vec<u32>,
}

impl Grid {
    /// Bins `points` (index, position) into cells of side at least `cell` (> 0) over the
    /// rectangle `[x0, y0, x1, y1]`; a point outside it counts in the nearest edge cell.
    /// Indices must come in ascending order.
    pub fn rebuild(
        &mut self,
        area: [f64; 4],
        cell: f64,
        points: impl IntoIterator<Item = (usize, Point2<f64>)>,
    ) {
        self.staged.clear();
        self.staged.extend(points.into_iter().map(|(i, p)| (i as u32, p)));
        let [x0, y0, x1, y1] = area;
        let (w, h) = ((x1 - x0).max(0.0), (y1 - y0).max(0.0));
        let most = (CELLS_PER_POINT * self.staged.len()).max(MIN_CELLS) as f64;
        let side = cell.max((w * h / most).sqrt()).max(w.max(h) / most);
        (self.x0, self.y0, self.inverse_cell) = (x0, y0, 1.0 / side);
        self.cols = ((w / side).ceil() as usize).max(1);
        self.rows = ((h / side).ceil() as usize).max(1);
        let cells = self.cols * self.rows;
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        self.cell_of.clear();
        for k in 0..self.staged.len() {
            let p = self.staged[k].1;
            let c = self.row(p.y) * self.cols + self.col(p.x);
            self.cell_of.push(c as u32);
            self.starts[c + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        // Counting sort, stable: each cell keeps the given (ascending) order.
        self.items.clear();
        self.items.resize(self.staged.len(), 0);
        self.points.clear();
        self.points.resize(self.staged.len(), Point2::origin());
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.starts[..cells]);
        for (k, &(i, p)) in self.staged.iter().enumerate() {
            let c = self.cell_of[k] as usize;
            let at = self.cursor[c] as usize;
            (self.items[at], self.points[at]) = (i, p);
            self.cursor[c] += 1;
        }
    }

    /// Sets `out` to the indices of every point with `|x - p.x| <= reach` and
    /// `|y - p.y| <= reach` (and possibly others nearby), cell by cell: ascending within
    /// a cell, in no order across cells.
    pub fn near(&self, p: Point2<f64>, reach: f64, out: &mut Vec<u32>) {
        out.clear();
        for (items, _) in self.rows(p, reach) {
            out.extend_from_slice(items);
        }
    }

    /// What [`Grid::near`] returns, as it lies in the grid: for each row of cells the
    /// query meets, the indices of that row's run of cells and their positions (as they
    /// were binned), alike.
    ///
    /// ```
    /// use nalgebra::Point2;
    /// use swarm_world::grid::Grid;
    /// let points = [Point2::new(1.0, 1.0), Point2::new(9.0, 9.0), Point2::new(1.5, 0.5)];
    /// let mut grid = Grid::default();
    /// grid.rebuild([0.0, 0.0, 10.0, 10.0], 2.0, points.iter().copied().enumerate());
    /// for (items, positions) in grid.rows(Point2::new(1.2, 1.0), 0.5) {
    ///     for (&i, p) in items.iter().zip(positions) {
    ///         assert_eq!(*p, points[i as usize]);
    ///     }
    /// }
    /// ```
    pub fn rows(&self, p: Point2<f64>, reach: f64) -> impl Iterator<Item = (&[u32], &[Point2<f64>])> {
        let r = reach + PAD;
        // A grid never rebuilt has no cells: no rows (an empty range) rather than clamping.
        let (c0, c1, r0, r1) = if self.items.is_empty() {
            (0, 0, 1, 0)
        } else {
            (self.col(p.x - r), self.col(p.x + r), self.row(p.y - r), self.row(p.y + r))
        };
        (r0..=r1).map(move |row| {
            // A row's cells are adjacent in `items`, so the span is one slice.
            let (a, b) = (self.starts[row * self.cols + c0], self.starts[row * self.cols + c1 + 1]);
            let span = a as usize..b as usize;
            (&self.items[span.clone()], &self.points[span])
        })
    }

    /// The column of `x`, clamped to the grid.
    fn col(&self, x: f64) -> usize {
        clamp_cell((x - self.x0) * self.inverse_cell, self.cols)
    }

    /// The row of `y`, clamped to the grid.
    fn row(&self, y: f64) -> usize {
        clamp_cell((y - self.y0) * self.inverse_cell, self.rows)
    }
}

/// `floor(t)` clamped to `[0, n - 1]` (NaN to 0): monotone in `t`, so a range of
/// coordinates maps to a range of cells.
fn clamp_cell(t: f64, n: usize) -> usize {
    if t >= 1.0 {
        // `t` is at least 1 here: the signed cast (saturating at `i64::MAX`) gives the
        // same cell as the unsigned one, in fewer instructions.
        (t as i64 as usize).min(n - 1)
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// What a scan of every point finds: those within `reach` on both axes.
    fn brute(points: &[Point2<f64>], p: Point2<f64>, reach: f64) -> Vec<u32> {
        (0..points.len())
            .filter(|&i| (points[i].x - p.x).abs() <= reach && (points[i].y - p.y).abs() <= reach)
            .map(|i| i as u32)
            .collect()
    }

    #[test]
    fn finds_what_a_scan_finds() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut grid = Grid::default();
        let mut near = Vec::new();
        for round in 0..200 {
            let (w, h) = (rng.random_range(0.5..60.0), rng.random_range(0.5..60.0));
            let n = rng.random_range(0..300);
            let points: Vec<Point2<f64>> =
                (0..n).map(|_| Point2::new(rng.random_range(0.0..=w), rng.random_range(0.0..=h))).collect();
            let cell = rng.random_range(0.05..8.0);
            grid.rebuild([0.0, 0.0, w, h], cell, points.iter().copied().enumerate());
            for _ in 0..20 {
                let p = Point2::new(rng.random_range(-1.0..w + 1.0), rng.random_range(-1.0..h + 1.0));
                let reach = rng.random_range(0.0..10.0);
                grid.near(p, reach, &mut near);
                for (items, positions) in grid.rows(p, reach) {
                    assert_eq!(items.len(), positions.len());
                    assert!(items.iter().zip(positions).all(|(&i, q)| *q == points[i as usize]));
                }
                near.sort_unstable();
                assert!(near.windows(2).all(|w| w[0] < w[1]), "round {round}: a point twice");
                let found: Vec<u32> =
                    near.iter().copied().filter(|&i| brute(&points, p, reach).contains(&i)).collect();
                assert_eq!(found, brute(&points, p, reach), "round {round}");
            }
        }
    }

    #[test]
    fn a_point_exactly_at_the_reach_or_outside_the_area_is_found() {
        let points = [Point2::new(3.0, 3.0), Point2::new(-5.0, 20.0), Point2::new(1e12, 1e12)];
        let mut grid = Grid::default();
        grid.rebuild([0.0, 0.0, 10.0, 10.0], 1.0, points.iter().copied().enumerate());
        let mut near = Vec::new();
        grid.near(Point2::new(1.0, 3.0), 2.0, &mut near);
        assert_eq!(near, [0]);
        grid.near(Point2::new(0.0, 10.0), 0.5, &mut near);
        assert_eq!(near, [1], "an outside point sits in the edge cell");
        grid.near(Point2::new(9.9, 9.9), 0.1, &mut near);
        assert!(near.contains(&2), "so does one far away");
    }

    #[test]
    fn few_points_in_a_huge_area_get_few_cells() {
        let mut grid = Grid::default();
        grid.rebuild([0.0, 0.0, 1e6, 1e6], 0.1, [(0, Point2::new(5.0, 5.0))]);
        assert!(grid.cols * grid.rows <= MIN_CELLS + 2 * grid.cols + 1, "{} x {}", grid.cols, grid.rows);
        let mut near = Vec::new();
        grid.near(Point2::new(5.0, 5.0), 0.1, &mut near);
        assert_eq!(near, [0]);
        grid.rebuild([0.0, 0.0, 1e6, 1e6], 0.1, std::iter::empty());
        grid.near(Point2::new(5.0, 5.0), 0.1, &mut near);
        assert!(near.is_empty());
    }
}
