//! A robot's heading `theta` with its sine and cosine, computed once: a tick's arc
//! starts from them and the sensor turns its readings into the robot's frame with
//! them, so each is worked out once per heading rather than once per use.

/// A heading, radians counter-clockwise from +x, with `sin(theta)` and `cos(theta)`
/// (bit for bit what [`f64::sin`] and [`f64::cos`] return).
///
/// ```
/// use swarm_world::heading::Heading;
/// let h = Heading::new(0.5);
/// assert_eq!((h.sin, h.cos), (0.5f64.sin(), 0.5f64.cos()));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heading {
    /// `theta`, rad.
    pub theta: f64,
    /// `sin(theta)`.
    pub sin: f64,
    /// `cos(theta)`.
    pub cos: f64,
}

impl Heading {
    /// `theta` with its sine and cosine.
    pub fn new(theta: f64) -> Self {
        let (sin, cos) = theta.sin_cos();
        Self { theta, sin, cos }
    }

    /// `theta`, keeping these sine and cosine if it is this heading's, bit for bit.
    pub fn to(self, theta: f64) -> Self {
        if theta.to_bits() == self.theta.to_bits() {
            self
        } else {
            Self::new(theta)
        }
    }
}
