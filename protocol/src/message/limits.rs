//! The sizes of the tick protocol: the robot id, and the capacities of the messages'
//! fixed-size lists.

/// Index of a robot slot, 0-based. A slot keeps its number (and its resource count)
/// across repairs and replacements.
pub type RobotId = u32;

/// Capacity of [`Observation::obstacles`](super::Observation::obstacles): the nearest
/// obstacle features within range.
pub const MAX_OBSTACLES: usize = 16;
/// Capacity of [`Observation::robots`](super::Observation::robots): the nearest robots
/// sensed within range.
pub const MAX_SENSED_ROBOTS: usize = 64;
/// Capacity of [`Beacon::links`](super::Beacon::links): the robots this robot senses,
/// nearest first.
pub const MAX_BEACON_LINKS: usize = 64;
/// Capacity of [`Observation::nests`](super::Observation::nests): the nest readings an
/// observation carries (the paper's arenas have 3 nests; an arena with more reports its
/// nearest visible ones).
pub const NEST_COUNT: usize = 3;
/// Capacity of a [`BehaviouralWindow`](super::BehaviouralWindow), samples (the paper's
/// `|W|` = 300).
pub const WINDOW_CAPACITY: usize = 300;
/// Words of a [`Radio`](super::Radio): one bit per robot slot, for up to 1,024 robots
/// ([`Radio::CAPACITY`](super::Radio::CAPACITY); local exchange is refused past it, global
/// exchange covers the rest with `everyone`).
pub const RADIO_WORDS: usize = 16;
