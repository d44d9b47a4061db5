//! Differential-drive kinematics with the paper's degraded wheel-speed limit.
//!
//! A commanded `(v, omega)` becomes wheel targets `v -/+ omega b / 2`; each wheel is
//! clipped to its own limit `v_{l,r}` (the paper's velocity equation), so a weak wheel
//! bends the path instead of merely slowing the robot.

use crate::degradation::Coefficients;
use crate::heading::Heading;

/// The paper's velocity equation: the top speed of a wheel with coefficient `d`,
/// `v_{l,r} = v_max / (1 + e^{-5 (2 d - 1)})`.
///
/// ```
/// use swarm_world::drive::wheel_speed_limit;
/// assert!((wheel_speed_limit(0.22, 0.5) - 0.11).abs() < 1e-15);
/// ```
pub fn wheel_speed_limit(v_max: f64, d: f64) -> f64 {
    v_max / (1.0 + (-5.0 * (2.0 * d - 1.0)).exp())
}

/// [`wheel_speed_limit`] at every level a coefficient can take, worked out once: a tick
/// looks a wheel's limit up (the same bits) rather than taking an exponential per wheel.
///
/// ```
/// use swarm_world::degradation::{Coefficients, LEFT};
/// use swarm_world::drive::{wheel_speed_limit, SpeedLimits};
/// let mut c = Coefficients::healthy(100);
/// c.set_levels(LEFT, 63);
/// let limits = SpeedLimits::new(0.22, 100);
/// assert_eq!(limits.of(&c, LEFT), wheel_speed_limit(0.22, 0.63));
/// ```
#[derive(Clone, Debug)]
pub struct SpeedLimits {
    v_max: f64,
    /// `by_level[l]`: the limit at `d = l / levels`.
    by_level: Vec<f64>,
}

impl SpeedLimits {
    /// The limits of a wheel of top speed `v_max` whose coefficient has `levels` levels.
    pub fn new(v_max: f64, levels: u32) -> Self {
        let by_level = (0..=levels).map(|l| wheel_speed_limit(v_max, l as f64 / levels as f64)).collect();
        Self { v_max, by_level }
    }

    /// The limit `v_{l,r}` of the wheel whose coefficient is `c`'s `i`-th.
    pub fn of(&self, c: &Coefficients, i: usize) -> f64 {
        if c.levels() as usize + 1 == self.by_level.len() {
            self.by_level[c.level(i) as usize]
        } else {
            wheel_speed_limit(self.v_max, c.get(i))
        }
    }
}

/// The result of driving one tick: what the wheels were asked and what they did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelMotion {
    /// Wheel targets `(left, right)` from the command, m/s.
    pub target: [f64; 2],
    /// Wheel speeds after the per-wheel limits, m/s.
    pub actual: [f64; 2],
    /// Resulting body linear velocity, m/s.
    pub v: f64,
    /// Resulting body angular velocity, rad/s.
    pub omega: f64,
}

/// The differential drive of one robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffDrive {
    /// Wheel separation `b`, m.
    pub wheel_separation: f64,
    /// `v_max`, m/s.
    pub v_max: f64,
    /// `omega_max`, rad/s.
    pub omega_max: f64,
}

impl DiffDrive {
    /// Turns a command into wheel motion under the limits `limits = [v_l, v_r]`.
    ///
    /// ```
    /// use swarm_world::drive::DiffDrive;
    /// let d = DiffDrive { wheel_separation: 0.16, v_max: 0.22, omega_max: 2.84 };
    /// // A left wheel limited to 0.05 m/s turns a straight command into a left curve.
    /// let m = d.wheels(0.2, 0.0, [0.05, 0.2]);
    /// assert!((m.v - 0.125).abs() < 1e-12 && m.omega > 0.0);
    /// ```
    pub fn wheels(&self, v: f64, omega: f64, limits: [f64; 2]) -> WheelMotion {
        let v = v.clamp(-self.v_max, self.v_max);
        let omega = omega.clamp(-self.omega_max, self.omega_max);
        let half = omega * self.wheel_separation / 2.0;
        let target = [v - half, v + half];
        let actual = [target[0].clamp(-limits[0], limits[0]), target[1].clamp(-limits[1], limits[1])];
        WheelMotion {
            target,
            actual,
            v: (actual[0] + actual[1]) / 2.0,
            omega: (actual[1] - actual[0]) / self.wheel_separation,
        }
    }
}

/// Integrates a pose over `dt` at constant `(v, omega)` along the exact arc.
///
/// ```
/// use swarm_world::drive::integrate;
/// use swarm_world::heading::Heading;
/// let (x, y, h) = integrate(0.0, 0.0, Heading::new(0.0), 0.2, 0.0, 0.5);
/// assert_eq!((x, y, h.theta), (0.1, 0.0, 0.0));
/// ```
pub fn integrate(x: f64, y: f64, heading: Heading, v: f64, omega: f64, dt: f64) -> (f64, f64, Heading) {
    let theta = heading.theta;
    let theta1 = theta + omega * dt;
    if (omega * dt).abs() < 1e-9 {
        let mid = heading.to(theta + 0.5 * omega * dt);
        (x + v * dt * mid.cos, y + v * dt * mid.sin, heading.to(theta1))
    } else {
        let r = v / omega;
        let h1 = Heading::new(theta1);
        (x + r * (h1.sin - heading.sin), y - r * (h1.cos - heading.cos), h1)
    }
}

pub use swarm_protocol::angle::wrap as wrap_angle;

#[cfg(test)]
mod tests {
    use super::*;

    const VMAX: f64 = 0.22;

    #[test]
    fn velocity_equation_closed_form() {
        // v = v_max / (1 + e^{-5(2d-1)})
        let cases = [
            (1.0, VMAX / (1.0 + (-5.0f64).exp())),
            (0.63, VMAX / (1.0 + (-1.3f64).exp())),
            (0.5, VMAX / 2.0),
            (0.0, VMAX / (1.0 + 5.0f64.exp())),
        ];
        for (d, v) in cases {
            assert!((wheel_speed_limit(VMAX, d) - v).abs() < 1e-15, "d = {d}");
        }
        assert!((wheel_speed_limit(VMAX, 1.0) - 0.218_527_573).abs() < 1e-9);
        assert!((wheel_speed_limit(VMAX, 0.63) - 0.172_883_696).abs() < 1e-9);
        assert!((wheel_speed_limit(VMAX, 0.0) - 0.001_472_427).abs() < 1e-9);
    }

    #[test]
    fn healthy_wheels_drive_straight_and_turn_in_place() {
        let d = DiffDrive { wheel_separation: 0.16, v_max: VMAX, omega_max: 2.84 };
        let lim = wheel_speed_limit(VMAX, 1.0);
        let m = d.wheels(0.22, 0.0, [lim, lim]);
        assert_eq!(m.omega, 0.0);
        assert_eq!(m.v, lim);
        let m = d.wheels(0.0, 2.0, [lim, lim]);
        assert_eq!(m.v, 0.0);
        assert!((m.omega - 2.0).abs() < 1e-12);
    }

    #[test]
    fn looked_up_limits_are_the_equation_at_every_level() {
        let limits = SpeedLimits::new(VMAX, 100);
        let mut c = crate::degradation::Coefficients::healthy(100);
        for l in 0..=100 {
            c.set_levels(0, l);
            assert_eq!(limits.of(&c, 0).to_bits(), wheel_speed_limit(VMAX, c.get(0)).to_bits(), "level {l}");
        }
        // A coefficient of other levels than the table's is worked out directly.
        let mut coarse = crate::degradation::Coefficients::healthy(10);
        coarse.set_levels(1, 7);
        assert_eq!(limits.of(&coarse, 1), wheel_speed_limit(VMAX, 0.7));
    }

    #[test]
    fn arc_integration_returns_home_after_a_full_circle() {
        let (mut x, mut y, mut th) = (1.0, 2.0, 0.3);
        for _ in 0..600 {
            let h;
            (x, y, h) = integrate(x, y, Heading::new(th), 0.1, std::f64::consts::TAU / 100.0, 1.0 / 6.0);
            th = h.theta;
        }
        assert!((x - 1.0).abs() < 1e-9 && (y - 2.0).abs() < 1e-9);
        assert!((wrap_angle(th) - 0.3).abs() < 1e-9);
    }
}
