//! Recording a trial to MCAP (`swarm run --record FILE.mcap`) and reading it back.
//!
//! One concept per module:
//! - [`messages`]: what is recorded, one struct per channel, with its JSON schema;
//! - [`scene`]: the `/scene` channel, Foxglove's `foxglove.SceneUpdate`;
//! - [`writer`]: the [`Recorder`], an observer of the tick loop that writes every tick;
//! - [`reader`]: [`read`], a whole recording back in memory, with clear errors for a
//!   truncated or corrupt file.
//!
//! Channels (JSON messages, `jsonschema` schemas, so Foxglove opens them), `log_time` is
//! the simulated time in nanoseconds:
//! - `/arena` (once, at time 0): geometry, robot radius, tick length, seed and scenario;
//! - `/bodies` (every tick): every solid body's ground truth;
//! - `/detections`: each detection, the tick it happens;
//! - `/resolution`: the resolution counters, each tick one of them changes;
//! - `/scene` (every [`writer::SCENE_EVERY_TICKS`] ticks): the whole scene as
//!   `foxglove.SceneUpdate`, for Foxglove's 3D panel.
//!
//! Every body carries a stable id (`id`, never reused), and a detection names the body
//! it found (`body`) as well as the slot.

pub mod error;
pub mod messages;
pub mod reader;
pub mod scene;
pub mod writer;

pub use error::RecordError;
pub use messages::{ArenaMsg, BodyMsg, DetectionMsg, FrameMsg, ResolutionMsg};
pub use reader::{read, read_bytes, Recording};
pub use writer::Recorder;
