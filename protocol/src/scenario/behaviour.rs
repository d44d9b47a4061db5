//! `[foraging]`, `[sensing]`, `[noise]`, `[metrics]`: how the controllers forage, what
//! they sense, how noisy it is, and how a trial is measured.

use serde::{Deserialize, Serialize};

/// How the base counts as a networked node in Algorithm 2's distance test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BaseNode {
    /// At distance 0 for a robot inside the base, out of reach for any other.
    Inside,
    /// At the robot's distance to the base (named for the paper's strip).
    Strip,
}

/// What blocks line of sight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Occlusion {
    /// Wall blocks block it; robots do not.
    Walls,
    /// Nothing does.
    None,
}

/// `[foraging]`: Algorithms 1 and 2 and our design of their unspecified parts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForagingConfig {
    /// Avoid when an object's free distance is at most this, m.
    pub avoid_distance: f64,
    /// Half-angle of the cone ahead in which an object counts as in the way, degrees.
    pub avoid_cone_deg: f64,
    /// Collect when the nest edge is at most this far, m.
    pub collect_distance: f64,
    /// LPF: act only with a networked node within this, m.
    pub lpf_link_range: f64,
    /// LPF: how the base counts as a networked node.
    pub lpf_base_node: BaseNode,
    /// Cruise speed as a fraction of `v_max`.
    pub cruise_speed: f64,
    /// Heading controller gain, 1/s.
    pub turn_gain: f64,
    /// Shortest random-walk leg, s.
    pub leg_min_s: f64,
    /// Longest random-walk leg, s.
    pub leg_max_s: f64,
    /// A random-walk leg that starts inside the base heads out of it.
    pub explore_leaves_base: bool,
    /// Below this difference in turn (degrees) an avoiding robot keeps right.
    pub keep_right_margin_deg: f64,
    /// Seconds without progress before the agent unsticks itself.
    pub unstick_after_s: f64,
    /// Radius that counts as "no progress", m.
    pub unstick_radius: f64,
    /// Seconds the unstick manoeuvre lasts.
    pub unstick_for_s: f64,
}

/// `[sensing]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingConfig {
    /// What blocks line of sight.
    pub occlusion: Occlusion,
    /// A nest is sensed within `max(r, nest_min_range)` of its edge, m (0: within the
    /// degraded range `r` only).
    pub nest_min_range: f64,
}

/// `[metrics]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsConfig {
    /// Radius within which a robot counts as not moving, m.
    pub stuck_radius: f64,
    /// Seconds in place before it counts as stuck.
    pub stuck_grace_s: f64,
}

/// `[noise]` (beyond the paper): standard deviations of zero-mean Gaussian noise on what
/// a robot measures of itself and its surroundings, drawn by the world as it builds each
/// observation. Every sigma 0 (the default) draws nothing.
///
/// Only the agent's readings are noisy: the world's physics, metrics, the ideal
/// detector and recordings keep the ground truth. Whether a robot or obstacle is sensed
/// at all, the directions, the nests and the pose stay exact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    /// Added to the measured linear velocity `v`, m/s.
    pub odometry_v: f64,
    /// Added to the measured angular velocity `omega`, rad/s.
    pub odometry_omega: f64,
    /// Relative: the power reading becomes `reading * (1 + N(0, power))`, clamped to >= 0
    /// (a current sensor's error grows with the current).
    pub power: f64,
    /// Added to every range: obstacle free distances and sensed-robot centre distances,
    /// m, each clamped to >= 0.
    pub range: f64,
}

impl NoiseConfig {
    /// No noise at all (the default).
    pub const NONE: NoiseConfig =
        NoiseConfig { odometry_v: 0.0, odometry_omega: 0.0, power: 0.0, range: 0.0 };

    /// A TurtleBot3 Burger reference level (the README justifies each figure from the
    /// hardware: LDS-01 lidar, Dynamixel XL430 wheel encoders).
    pub const TURTLEBOT3: NoiseConfig =
        NoiseConfig { odometry_v: 0.005, odometry_omega: 0.05, power: 0.02, range: 0.03 };

    /// True if every sigma is 0: no random number is drawn.
    pub fn is_off(&self) -> bool {
        self.odometry_v == 0.0 && self.odometry_omega == 0.0 && self.power == 0.0 && self.range == 0.0
    }

    /// Every sigma multiplied by `k`.
    pub fn scaled(self, k: f64) -> NoiseConfig {
        NoiseConfig {
            odometry_v: self.odometry_v * k,
            odometry_omega: self.odometry_omega * k,
            power: self.power * k,
            range: self.range * k,
        }
    }
}
