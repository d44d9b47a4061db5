//! Where the arena lands on a picture: world metres to pixels, y pointing up.

/// Pixels per metre of the arena's longer side when it is drawn [`ARENA_PX`] wide.
pub const ARENA_PX: f64 = 800.0;

/// A linear map from the arena (metres, y up) to pixels (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Pixels per metre.
    pub scale: f64,
    /// Pixel x of the arena's left edge.
    pub left: f64,
    /// Pixel y of the arena's top edge.
    pub top: f64,
    /// Arena height, m.
    pub height_m: f64,
}

impl Layout {
    /// The arena `width` x `height` m drawn with its longer side [`ARENA_PX`] long, its
    /// top-left corner at (`left`, `top`).
    pub fn new(width: f64, height: f64, left: f64, top: f64) -> Self {
        Self { scale: ARENA_PX / width.max(height), left, top, height_m: height }
    }

    /// The pixel of the world point `(x, y)`, as real coordinates.
    pub fn to_px_f(&self, x: f64, y: f64) -> (f64, f64) {
        (self.left + x * self.scale, self.top + (self.height_m - y) * self.scale)
    }

    /// The pixel of the world point `(x, y)`.
    pub fn to_px(&self, x: f64, y: f64) -> (i32, i32) {
        let (px, py) = self.to_px_f(x, y);
        (px.round() as i32, py.round() as i32)
    }

    /// A length in pixels.
    pub fn len(&self, metres: f64) -> f64 {
        metres * self.scale
    }
}
