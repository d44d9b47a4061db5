//! Moving well: heading control, obstacle avoidance and the escape from being stuck.
//!
//! Headings here are global (radians, counter-clockwise from +x); the observation's
//! directions are unit vectors in the robot's frame, compared with a heading by turning
//! that heading into the robot's frame once.

use swarm_protocol::message::ObstacleReading;

use swarm_protocol::angle::atan2;
pub use swarm_protocol::angle::wrap;

/// Turns toward `desired` (global) from `heading`: `omega` proportional to the error, and
/// forward speed falling with the error, zero beyond 90 degrees (turn on the spot).
pub fn steer(heading: f64, desired: f64, v_cruise: f64, gain: f64, omega_max: f64) -> (f64, f64) {
    let err = wrap(desired - heading);
    let omega = (gain * err).clamp(-omega_max, omega_max);
    let v = v_cruise * err.cos().max(0.0).powi(2);
    (v, omega)
}

/// The directions less than a half-angle off an axis, kept as the half-angle's cosine
/// (what a direction's projection on the axis is compared with), so that a controller
/// takes it once, not once per tick.
///
/// ```
/// use swarm_agent::navigation::{clearance, Cone};
/// use swarm_protocol::message::ObstacleReading;
/// let ahead = [ObstacleReading { distance: 0.3, direction: [1.0, 0.0] }];
/// let cone = Cone::new(std::f64::consts::FRAC_PI_4);
/// assert_eq!(clearance(&ahead, 0.0, 0.0, cone), 0.3);
/// assert_eq!(clearance(&ahead, 0.0, std::f64::consts::FRAC_PI_2, cone), f64::INFINITY);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    min_cos: f64,
}

impl Cone {
    /// The cone of half-angle `half_angle`, rad.
    pub fn new(half_angle: f64) -> Self {
        Self { min_cos: half_angle.cos() }
    }
}

/// The obstacles within `avoid_distance` that lie in the way of `desired` (inside `cone`
/// around it), combined into one repulsion: the global direction toward them, and the
/// free distance of the nearest. `None` if nothing is in the way.
pub fn blocking(
    obstacles: &[ObstacleReading],
    heading: f64,
    desired: f64,
    avoid_distance: f64,
    cone: Cone,
) -> Option<(f64, f64)> {
    let (sin_d, cos_d) = (desired - heading).sin_cos();
    let min_cos = cone.min_cos;
    let (mut sx, mut sy, mut nearest) = (0.0, 0.0, f64::INFINITY);
    for o in obstacles {
        if o.distance > avoid_distance {
            break; // sorted nearest first
        }
        let [ox, oy] = o.direction;
        if ox * cos_d + oy * sin_d <= min_cos {
            continue; // off the way
        }
        // Weight by closeness, so the nearest contact dominates.
        let w = 1.0 + (avoid_distance - o.distance) / avoid_distance.max(1e-9);
        sx += w * ox;
        sy += w * oy;
        nearest = nearest.min(o.distance);
    }
    nearest.is_finite().then(|| (wrap(heading + atan2(sy, sx)), nearest))
}

/// Which way to go round an obstacle lying in direction `toward` when heading for
/// `desired`: +1 moves along the tangent counter-clockwise from it, -1 clockwise. The
/// side that turns less from `desired` wins by more than `margin`; otherwise keep right
/// (sidestep to one's own right, leaving the obstacle on the left), so that two robots
/// meeting head-on always sidestep in opposite directions and pass.
pub fn choose_side(toward: f64, desired: f64, margin: f64) -> f64 {
    let ccw = wrap(toward + std::f64::consts::FRAC_PI_2 - desired).abs();
    let cw = wrap(toward - std::f64::consts::FRAC_PI_2 - desired).abs();
    if (ccw - cw).abs() > margin {
        if ccw < cw {
            1.0
        } else {
            -1.0
        }
    } else {
        -1.0
    }
}

/// The free distance in direction `dir` (global): the nearest obstacle whose closest
/// point lies inside `cone` around it; infinite if none does.
pub fn clearance(obstacles: &[ObstacleReading], heading: f64, dir: f64, cone: Cone) -> f64 {
    let (sin_d, cos_d) = (dir - heading).sin_cos();
    let min_cos = cone.min_cos;
    obstacles
        .iter()
        .find(|o| o.direction[0] * cos_d + o.direction[1] * sin_d >= min_cos)
        .map_or(f64::INFINITY, |o| o.distance)
}

/// The heading that skirts an obstacle in direction `toward` on side `side`, at free
/// distance `distance`: along the tangent, bending away as the gap closes.
pub fn skirt(toward: f64, side: f64, distance: f64, avoid_distance: f64) -> f64 {
    let closeness = (1.0 - distance / avoid_distance.max(1e-9)).clamp(0.0, 1.0);
    wrap(toward + side * (std::f64::consts::FRAC_PI_2 + closeness * std::f64::consts::FRAC_PI_4))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn steering_turns_on_the_spot_beyond_ninety_degrees() {
        let (v, w) = steer(0.0, PI * 0.75, 0.22, 3.0, 2.84);
        assert_eq!(v, 0.0);
        assert_eq!(w, 2.84);
        let (v, w) = steer(0.0, 0.0, 0.22, 3.0, 2.84);
        assert_eq!((v, w), (0.22, 0.0));
    }

    #[test]
    fn only_obstacles_in_the_way_block() {
        let at = |distance: f64, bearing: f64| ObstacleReading {
            distance,
            direction: [f64::cos(bearing), f64::sin(bearing)],
        };
        let o = [at(0.2, PI), at(0.3, 0.1), at(0.9, 0.0)]; // behind, ahead, too far
        let (dir, d) = blocking(&o, 0.0, 0.0, 0.5, Cone::new(FRAC_PI_2)).unwrap();
        assert!((dir - 0.1).abs() < 1e-12 && d == 0.3);
        assert!(blocking(&o[..1], 0.0, 0.0, 0.5, Cone::new(FRAC_PI_2)).is_none());
    }

    #[test]
    fn head_on_robots_pass_each_other() {
        // A heads down (-pi/2) and sees B below; B heads up and sees A above.
        let a = choose_side(-FRAC_PI_2, -FRAC_PI_2, 0.35);
        let b = choose_side(FRAC_PI_2, FRAC_PI_2, 0.35);
        let a_dir = skirt(-FRAC_PI_2, a, 0.4, 0.5);
        let b_dir = skirt(FRAC_PI_2, b, 0.4, 0.5);
        // They sidestep in opposite global directions (one +x, the other -x).
        assert!(a_dir.cos() * b_dir.cos() < 0.0, "{a_dir} {b_dir}");
    }

    #[test]
    fn side_follows_the_goal_when_it_clearly_matters() {
        // Obstacle straight ahead (+x), goal up-right: go round counter-clockwise.
        assert_eq!(choose_side(0.0, 0.6, 0.35), 1.0);
        assert_eq!(choose_side(0.0, -0.6, 0.35), -1.0);
    }
}
