//! Reading a recording back: every message in memory, by channel.

use std::path::Path;

use super::error::RecordError;
use super::messages::*;

/// A whole recording.
#[derive(Clone, Debug)]
pub struct Recording {
    /// The static scene.
    pub arena: ArenaMsg,
    /// One frame per tick, in tick order.
    pub frames: Vec<FrameMsg>,
    /// Every detection, in order.
    pub detections: Vec<DetectionMsg>,
    /// The resolution counters each time they changed.
    pub resolution: Vec<ResolutionMsg>,
    /// The agents' AAPD repertoires once a second (empty without the detector, or when
    /// the recording was made where the agents were out of reach).
    pub detectors: Vec<DetectorsMsg>,
}

impl Recording {
    /// The frame closest to `seconds` (clamped to the recording).
    pub fn frame_at(&self, seconds: f64) -> &FrameMsg {
        let tick = (seconds / self.arena.dt).round().max(0.0) as u64;
        let i = self.frames.partition_point(|f| f.tick < tick).min(self.frames.len() - 1);
        &self.frames[i]
    }

    /// Index of the frame closest to `seconds`.
    pub fn frame_index_at(&self, seconds: f64) -> usize {
        let tick = (seconds / self.arena.dt).round().max(0.0) as u64;
        self.frames.partition_point(|f| f.tick < tick).min(self.frames.len() - 1)
    }

    /// Simulated seconds the recording covers.
    pub fn duration_s(&self) -> f64 {
        self.frames.last().map_or(0.0, |f| f.t)
    }
}

/// The largest recording read, bytes. A recording is read whole into memory and decoded
/// there; at about 135 bytes per robot and simulated second (zstd chunks), 4 GiB is a
/// 900 s trial of some 35,000 robots, or N = 100 for three days.
pub const MAX_RECORDING_BYTES: u64 = 4 * swarm_protocol::files::GIB;

/// Reads the recording at `path` (a regular file of at most [`MAX_RECORDING_BYTES`]).
pub fn read(path: &Path) -> Result<Recording, RecordError> {
    let bytes = swarm_protocol::files::read_bounded(path, MAX_RECORDING_BYTES)?;
    read_bytes(&bytes).map_err(|e| RecordError::In { path: path.into(), error: Box::new(e) })
}

/// Reads a recording from its bytes.
pub fn read_bytes(bytes: &[u8]) -> Result<Recording, RecordError> {
    let bad = RecordError::Corrupt;
    let stream = mcap::MessageStream::new(bytes).map_err(|e| bad(e.to_string()))?;
    let mut arena = None;
    let mut frames = Vec::new();
    let mut detections = Vec::new();
    let mut resolution = Vec::new();
    let mut detectors = Vec::new();
    for (i, message) in stream.enumerate() {
        let m = message.map_err(|e| bad(format!("after {i} messages: {e}")))?;
        let parse_err = |e: serde_json::Error| bad(format!("message {i} on {}: {e}", m.channel.topic));
        match m.channel.topic.as_str() {
            ARENA_TOPIC => {
                let a: ArenaMsg = serde_json::from_slice(&m.data).map_err(parse_err)?;
                if a.format != FORMAT {
                    return Err(bad(format!("format `{}`, expected `{FORMAT}`", a.format)));
                }
                arena = Some(a);
            }
            BODIES_TOPIC => frames.push(serde_json::from_slice::<FrameMsg>(&m.data).map_err(parse_err)?),
            DETECTIONS_TOPIC => detections.push(serde_json::from_slice(&m.data).map_err(parse_err)?),
            RESOLUTION_TOPIC => resolution.push(serde_json::from_slice(&m.data).map_err(parse_err)?),
            DETECTORS_TOPIC => detectors.push(serde_json::from_slice(&m.data).map_err(parse_err)?),
            _ => {}
        }
    }
    let arena = arena.ok_or_else(|| bad(format!("no {ARENA_TOPIC} message")))?;
    if frames.is_empty() {
        return Err(bad(format!("no {BODIES_TOPIC} message")));
    }
    if frames.windows(2).any(|w| w[0].tick >= w[1].tick) {
        return Err(bad("frames out of tick order".into()));
    }
    Ok(Recording { arena, frames, detections, resolution, detectors })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::Recorder;
    use swarm_protocol::Scenario;

    fn recording(seconds: f64) -> (Vec<u8>, Scenario) {
        let mut s = Scenario::default();
        s.trial.robots = 3;
        s.trial.duration_s = seconds;
        let path = std::env::temp_dir().join(format!("swarm-reader-{}-{seconds}.mcap", std::process::id()));
        let mut rec = Recorder::create(&path, &s, 5).unwrap();
        let mut sim = swarm_orchestrator::Simulation::new(&s, 5).unwrap();
        while !sim.is_done() {
            sim.step();
            rec.on_tick(sim.world());
        }
        rec.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        (bytes, s)
    }

    #[test]
    fn a_recording_reads_back_whole_and_frames_are_found_by_time() {
        let (bytes, s) = recording(5.0);
        let rec = read_bytes(&bytes).unwrap();
        assert_eq!(rec.arena.scenario, s);
        assert_eq!(rec.arena.robots, 3);
        assert_eq!(rec.frames.len(), 30);
        assert!(rec.frames.iter().all(|f| f.bodies.len() == 3));
        assert_eq!(rec.frame_at(0.0).tick, 1);
        assert_eq!(rec.frame_at(2.0).tick, 12);
        assert_eq!(rec.frame_at(2.05).tick, 12);
        assert_eq!(rec.frame_at(99.0).tick, 30);
        assert_eq!(rec.duration_s(), 5.0);
        assert!(rec.detections.is_empty() && rec.resolution.is_empty());
    }

    #[test]
    fn garbage_is_refused_with_a_reason() {
        let e = read_bytes(b"\x89MCAP0\r\ngarbage").unwrap_err();
        assert!(e.to_string().starts_with("not a complete swarm recording (MCAP): "), "{e}");
        let (bytes, _) = recording(1.0);
        let e = read_bytes(&bytes[..bytes.len() - 30]).unwrap_err();
        assert!(e.to_string().contains("not a complete swarm recording"), "{e}");
    }
}
