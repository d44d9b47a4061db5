//! The messages of the tick protocol.
//!
//! Every message is `#[repr(C)]`, `Copy`, fixed-size and free of pointers, so the same
//! bytes can live in a shared-memory sample of the multi-process transport or on the
//! stack of the in-process one. Lists are fixed-capacity arrays with a count; entries past
//! the count are zero and meaningless.
//!
//! One tick `t` (see `docs/spec/ARCHITECTURE.md`): the world publishes [`Observation`] `t` to each
//! agent; each agent reads it and the [`Beacon`]s the others published at `t - 1`, then
//! publishes its own beacon for `t` and its [`Command`] for `t`; the world applies all
//! commands of `t` and steps to `t + 1`.
//!
//! With the `zero-copy` feature (the runtime enables it) every message also derives
//! iceoryx2's `ZeroCopySend`, with a versioned type name the processes compare; with
//! `wire` (the gateway between domains) bincode's `Encode` and `Decode`, a checked,
//! portable encoding for the network.

#[cfg(feature = "zero-copy")]
use iceoryx2::prelude::ZeroCopySend;

mod beacon;
mod limits;
pub use beacon::{Beacon, SensedLink};
pub use limits::{
    RobotId, MAX_BEACON_LINKS, MAX_OBSTACLES, MAX_SENSED_ROBOTS, NEST_COUNT, RADIO_WORDS, WINDOW_CAPACITY,
};

/// Flag bits of [`Observation::flags`].
pub mod obs_flags {
    /// The robot's centre is inside the base strip.
    pub const IN_BASE: u32 = 1 << 0;
    /// The robot carries a resource.
    pub const CARRYING: u32 = 1 << 1;
    /// Global positioning is available (GPF). LPF agents may use the pose only while
    /// they are networked (localised through the swarm's ad-hoc network).
    pub const GPS: u32 = 1 << 2;
    /// The robot cannot move (a failed motor, or shut down).
    pub const IMMOBILE: u32 = 1 << 3;
    /// Detected as faulty under predictive resolution: return to the base for repair.
    pub const MAINTENANCE: u32 = 1 << 4;
    /// A fresh robot in this slot (repaired, or a replacement): forget everything learned.
    pub const RESET: u32 = 1 << 5;
}

/// The closest point of one obstacle feature (a wall, a wall block or a robot), as a
/// 360 degree range sensor reports it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.ObstacleReading.v1"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct ObstacleReading {
    /// Free distance from the robot's body surface to the obstacle's surface, metres.
    pub distance: f64,
    /// Unit vector toward the closest point in the robot's frame (x ahead, y to the
    /// left). A vector rather than an angle: the sensor needs no arctangent, and the
    /// controller's tests ("within 90 degrees of my goal") are dot products.
    pub direction: [f64; 2],
}

impl ObstacleReading {
    /// The direction as a bearing relative to the heading, radians in (-pi, pi].
    pub fn bearing(&self) -> f64 {
        crate::angle::atan2(self.direction[1], self.direction[0])
    }
}

/// A robot sensed with line of sight, within this robot's degraded range `r`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.RobotReading.v1"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct RobotReading {
    /// The sensed robot's slot.
    pub id: RobotId,
    /// Reserved, keeps the layout free of implicit padding.
    pub _pad: u32,
    /// Centre-to-centre distance, metres.
    pub distance: f64,
    /// Unit vector toward its centre in this robot's frame (x ahead, y to the left).
    pub direction: [f64; 2],
}

/// One resource nest, if sensed.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.NestReading.v1"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct NestReading {
    /// 1 if the nest is within range `r` with line of sight, else 0.
    pub visible: u32,
    /// Reserved, keeps the layout free of implicit padding.
    pub _pad: u32,
    /// Distance from the robot's centre to the nest's edge (0 inside), metres.
    pub distance: f64,
    /// Unit vector toward the nest's centre in the robot's frame (x ahead, y to the left).
    pub direction: [f64; 2],
}

impl NestReading {
    /// The direction as a bearing relative to the heading, radians in (-pi, pi].
    pub fn bearing(&self) -> f64 {
        crate::angle::atan2(self.direction[1], self.direction[0])
    }
}

/// World to agent, once per tick: what the robot's own sensors measured.
///
/// The degradation coefficients are not in it: an agent sees their effects only as a
/// real robot would (a shorter sensing range, slower wheels, more power drawn).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.Observation.v2"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct Observation {
    /// The tick this observation belongs to.
    pub tick: u64,
    /// The robot it is for.
    pub robot: RobotId,
    /// [`obs_flags`] bits.
    pub flags: u32,
    /// Global pose `(x, y, theta)`, metres and radians (see [`obs_flags::GPS`]).
    pub pose: [f64; 3],
    /// Odometry over the last tick: linear velocity `v` (m/s) and angular velocity
    /// `omega` (rad/s) as the robot actually moved.
    pub odometry: [f64; 2],
    /// Rate of power consumption `Delta P` over the last tick (per simulated second).
    pub power: f64,
    /// Number of valid entries in `obstacles`.
    pub obstacle_count: u32,
    /// Number of valid entries in `robots`.
    pub robot_count: u32,
    /// Nearest obstacle features first.
    pub obstacles: [ObstacleReading; MAX_OBSTACLES],
    /// Nearest robots first.
    pub robots: [RobotReading; MAX_SENSED_ROBOTS],
    /// The nests, in the scenario's order; in an arena of more than [`NEST_COUNT`]
    /// nests, the nearest visible ones, still in the scenario's order.
    pub nests: [NestReading; NEST_COUNT],
    /// Whom this robot's radio reaches this tick, both ways: what it and they send now
    /// (see [`crate::radio`]).
    pub radio: Radio,
}

/// A set of robot slots: whom a robot's radio reaches at one tick (itself included).
///
/// ```
/// use swarm_protocol::Radio;
/// let mut r = Radio::default();
/// assert!(!r.hears(70));
/// r.insert(70);
/// r.insert(70);
/// assert!(r.hears(70) && !r.hears(6) && r.count == 1);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct Radio {
    /// Bit `j % 64` of word `j / 64` is set for robot `j`.
    pub words: [u64; RADIO_WORDS],
    /// Number of robots in the set: the bits set, or under `everyone` the swarm's size
    /// (past [`Radio::CAPACITY`] too).
    pub count: u32,
    /// 1 if it reaches every robot of the swarm (`global` exchange): a shortcut for
    /// [`crate::radio::heard`]; the bits are set as well.
    pub everyone: u32,
}

impl Radio {
    /// The robot slots its bits can name: `0..CAPACITY`.
    pub const CAPACITY: u32 = 64 * RADIO_WORDS as u32;

    /// True if robot `j` is in the set.
    pub fn hears(&self, j: RobotId) -> bool {
        let j = j as usize;
        j < 64 * RADIO_WORDS && self.words[j / 64] & (1 << (j % 64)) != 0
    }

    /// Adds robot `j` (below `64 * RADIO_WORDS`).
    pub fn insert(&mut self, j: RobotId) {
        let (w, b) = (j as usize / 64, j as usize % 64);
        if self.words[w] & (1 << b) == 0 {
            self.words[w] |= 1 << b;
            self.count += 1;
        }
    }
}

impl Observation {
    /// An observation with nothing sensed, for `robot` at `tick`.
    pub fn empty(tick: u64, robot: RobotId) -> Self {
        Self {
            tick,
            robot,
            flags: 0,
            pose: [0.0; 3],
            odometry: [0.0; 2],
            power: 0.0,
            obstacle_count: 0,
            robot_count: 0,
            obstacles: [ObstacleReading::default(); MAX_OBSTACLES],
            robots: [RobotReading::default(); MAX_SENSED_ROBOTS],
            nests: [NestReading::default(); NEST_COUNT],
            radio: Radio::default(),
        }
    }

    /// True if the flag bit `flag` (from [`obs_flags`]) is set.
    pub fn has(&self, flag: u32) -> bool {
        self.flags & flag != 0
    }

    /// The valid obstacle readings.
    pub fn obstacles(&self) -> &[ObstacleReading] {
        &self.obstacles[..self.obstacle_count as usize]
    }

    /// The valid robot readings.
    pub fn robots(&self) -> &[RobotReading] {
        &self.robots[..self.robot_count as usize]
    }
}

/// What an agent asks of the world's resources this tick.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Action {
    /// Nothing.
    #[default]
    None = 0,
    /// Pick up a resource (granted only if the nest edge is within the collect distance).
    Collect = 1,
    /// Drop the carried resource (counted only inside the base).
    Deposit = 2,
}

impl Action {
    /// Decodes the wire value; unknown values are `None`.
    pub fn from_u32(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::None),
            1 => Some(Self::Collect),
            2 => Some(Self::Deposit),
            _ => None,
        }
    }
}

/// The controller state an agent reports with its command (for results, stuck
/// accounting and recordings). The world never acts on it except to tell a deliberate
/// wait from being stuck.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ControllerMode {
    /// Random exploration.
    #[default]
    Explore = 0,
    /// Avoiding an obstacle within the avoid distance.
    Avoid = 1,
    /// Heading for a sensed nest.
    Approach = 2,
    /// Carrying a resource back to the base.
    ReturnToBase = 3,
    /// LPF: not localised, or no networked node within the link range; standing still.
    Wait = 4,
    /// Stopped for good (failed or shut down).
    Stopped = 5,
}

impl ControllerMode {
    /// Decodes the wire value.
    pub fn from_u32(v: u32) -> Option<Self> {
        Some(match v {
            0 => Self::Explore,
            1 => Self::Avoid,
            2 => Self::Approach,
            3 => Self::ReturnToBase,
            4 => Self::Wait,
            5 => Self::Stopped,
            _ => return None,
        })
    }
}

/// Bits of [`Command::detection`]: what the agent's fault detector found this tick.
pub mod detection {
    /// No fault.
    pub const NONE: u32 = 0;
    /// A motor fault (a signature of `X_M` with `x_i > 1`).
    pub const MOTOR: u32 = 1 << 0;
    /// A sensor fault (a signature of `X_S` with `x_i > 1`).
    pub const SENSOR: u32 = 1 << 1;
}

/// Agent to world, once per tick.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.Command.v1"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct Command {
    /// The tick this command answers.
    pub tick: u64,
    /// The robot it is from.
    pub robot: RobotId,
    /// [`Action`] as its `u32` value.
    pub action: u32,
    /// Commanded linear velocity `v`, m/s (clipped per wheel by the world).
    pub v: f64,
    /// Commanded angular velocity `omega`, rad/s.
    pub omega: f64,
    /// [`ControllerMode`] as its `u32` value.
    pub mode: u32,
    /// 1 if the agent considers itself networked (LPF), else 0.
    pub networked: u32,
    /// [`detection`] bits.
    pub detection: u32,
    /// Reserved, keeps the layout free of implicit padding.
    pub _pad: u32,
}

impl Command {
    /// A command to stand still.
    pub fn idle(tick: u64, robot: RobotId) -> Self {
        Self {
            tick,
            robot,
            action: Action::None as u32,
            v: 0.0,
            omega: 0.0,
            mode: ControllerMode::Wait as u32,
            networked: 0,
            detection: detection::NONE,
            _pad: 0,
        }
    }
}

/// Agent to all agents, every update period: the sender's behavioural window `W_j`, the
/// last `len` samples, for the suppression term of the others' detectors.
///
/// Dimension-major: `motor[..3 * len]` is `v[0..len]`, then `omega[0..len]`, then
/// `dP[0..len]` (each normalised to [0, 1]); `sensor[..len]` is `gamma / r_max`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.BehaviouralWindow.v1"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct BehaviouralWindow {
    /// The tick it was sent in.
    pub tick: u64,
    /// The sender.
    pub robot: RobotId,
    /// Valid samples per dimension.
    pub len: u32,
    /// Motor samples, dimension-major.
    pub motor: [f64; 3 * WINDOW_CAPACITY],
    /// Sensor samples.
    pub sensor: [f64; WINDOW_CAPACITY],
}

impl BehaviouralWindow {
    /// An empty window of `robot` at `tick`.
    pub fn empty(tick: u64, robot: RobotId) -> Self {
        Self { tick, robot, len: 0, motor: [0.0; 3 * WINDOW_CAPACITY], sensor: [0.0; WINDOW_CAPACITY] }
    }

    /// The valid motor samples, dimension-major.
    pub fn motor(&self) -> &[f64] {
        &self.motor[..3 * self.len as usize]
    }

    /// The valid sensor samples.
    pub fn sensor(&self) -> &[f64] {
        &self.sensor[..self.len as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_have_no_implicit_padding() {
        // Every field is 4 or 8 bytes and explicitly padded, so the size is the sum.
        assert_eq!(std::mem::size_of::<ObstacleReading>(), 24);
        assert_eq!(std::mem::size_of::<RobotReading>(), 32);
        assert_eq!(std::mem::size_of::<NestReading>(), 32);
        assert_eq!(std::mem::size_of::<SensedLink>(), 16);
        assert_eq!(std::mem::size_of::<Command>(), 8 + 4 + 4 + 8 + 8 + 4 + 4 + 4 + 4);
        assert_eq!(std::mem::size_of::<BehaviouralWindow>(), 16 + 8 * 4 * WINDOW_CAPACITY);
        assert_eq!(
            std::mem::size_of::<Observation>(),
            [8, 4, 4, 24, 16, 8, 4, 4].iter().sum::<usize>()
                + 24 * MAX_OBSTACLES
                + 32 * MAX_SENSED_ROBOTS
                + 32 * NEST_COUNT
                + std::mem::size_of::<Radio>()
        );
        assert_eq!(std::mem::size_of::<Beacon>() % 8, 0);
        assert_eq!(std::mem::size_of::<Radio>(), 8 * RADIO_WORDS + 8);
    }

    #[test]
    fn wire_enums_round_trip() {
        for a in [Action::None, Action::Collect, Action::Deposit] {
            assert_eq!(Action::from_u32(a as u32), Some(a));
        }
        assert_eq!(Action::from_u32(7), None);
        for m in 0..6 {
            assert_eq!(ControllerMode::from_u32(m).unwrap() as u32, m);
        }
        assert_eq!(ControllerMode::from_u32(6), None);
    }
}
