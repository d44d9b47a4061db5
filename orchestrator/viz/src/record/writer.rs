//! The recorder: an observer of the tick loop that writes MCAP, into a temporary file
//! beside the target that replaces it only once the recording is complete (see
//! [`swarm_orchestrator::files`]): a planted link is never followed, and a failed recording
//! (a full disk) leaves nothing behind.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use mcap::records::MessageHeader;
use mcap::{Compression, McapError, WriteOptions, Writer};
use serde::Serialize;
use swarm_orchestrator::files::{OutputError, Staged};
use swarm_protocol::Scenario;
use swarm_world::World;

use super::error::RecordError;
use super::messages::*;
use super::scene::{scene_update, SceneUpdate};

/// `/scene` is written every this many ticks (1 Hz at the paper's 6 Hz): enough to
/// watch, and it keeps the recording small (a whole scene per message).
pub const SCENE_EVERY_TICKS: u64 = 6;

/// Writes a trial, tick by tick, to an MCAP file. It only reads the world.
pub struct Recorder {
    writer: Writer<BufWriter<File>>,
    staged: Staged,
    scenario: Scenario,
    seed: u64,
    dt: f64,
    channels: [u16; 6],
    sequence: u32,
    detections_written: usize,
    detections: Vec<DetectionMsg>,
    arena: Option<ArenaMsg>,
    last_resolution: ResolutionMsg,
    error: Option<String>,
}

const ARENA: usize = 0;
const BODIES: usize = 1;
const DETECTIONS: usize = 2;
const RESOLUTION: usize = 3;
const SCENE: usize = 4;
const DETECTORS: usize = 5;

impl Recorder {
    /// Starts the recording of `path` (zstd-compressed chunks) with the channels of
    /// [`super`]; `path` itself appears at [`Recorder::finish`].
    pub fn create(path: &Path, scenario: &Scenario, seed: u64) -> Result<Self, RecordError> {
        let fail = |e: &McapError| RecordError::Create { path: path.into(), reason: cause(e) };
        let mut staged = Staged::new(path)?;
        let file = staged.file().try_clone().map_err(OutputError::write(path))?;
        let mut writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .profile("")
            .library(concat!("swarm ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| fail(&e))?;
        let mut channels = [0u16; 6];
        for (i, (topic, name, schema)) in channel_specs().into_iter().enumerate() {
            let data = serde_json::to_vec(&schema).expect("schema serialises");
            let schema_id = writer.add_schema(name, "jsonschema", &data).map_err(|e| fail(&e))?;
            channels[i] =
                writer.add_channel(schema_id, topic, "json", &BTreeMap::new()).map_err(|e| fail(&e))?;
        }
        Ok(Self {
            writer,
            staged,
            scenario: scenario.clone(),
            seed,
            dt: scenario.dt(),
            channels,
            sequence: 0,
            detections_written: 0,
            detections: Vec::new(),
            arena: None,
            last_resolution: ResolutionMsg::default(),
            error: None,
        })
    }

    fn write<T: Serialize>(&mut self, channel: usize, tick: u64, msg: &T) {
        if self.error.is_some() {
            return;
        }
        let data = serde_json::to_vec(msg).expect("message serialises");
        let time = time_ns(tick, self.dt);
        let header = MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time: time,
            publish_time: time,
        };
        self.sequence = self.sequence.wrapping_add(1);
        if let Err(e) = self.writer.write_to_known_channel(&header, &data) {
            self.error = Some(cause(&e));
        }
    }

    /// Records the world after a tick (call it from the tick loop's observer).
    pub fn on_tick(&mut self, world: &World) {
        let tick = world.tick();
        let arena = match self.arena.take() {
            Some(a) => a,
            None => {
                let a = ArenaMsg::new(&self.scenario, self.seed, world);
                self.write(ARENA, 0, &a);
                a
            }
        };
        let frame = FrameMsg {
            tick,
            t: round_to(tick as f64 * self.dt, 1e6),
            bodies: world.bodies().iter().map(BodyMsg::new).collect(),
        };
        self.write(BODIES, tick, &frame);
        let res = world.resolution();
        while self.detections_written < res.detections.len() {
            let d = DetectionMsg::new(&res.detections[self.detections_written], self.dt);
            self.write(DETECTIONS, d.tick, &d);
            self.detections.push(d);
            self.detections_written += 1;
        }
        if tick.is_multiple_of(SCENE_EVERY_TICKS) {
            let detected: Vec<u32> =
                recent_detections(&self.detections, tick, self.dt).map(|d| d.body).collect();
            let scene = scene_update(&arena, &frame.bodies, &detected, time_ns(tick, self.dt));
            self.write(SCENE, tick, &scene);
        }
        self.arena = Some(arena);
        let counters = ResolutionMsg::new(res, tick);
        if counters.counters_differ(&self.last_resolution) {
            self.write(RESOLUTION, tick, &counters);
            self.last_resolution = counters;
        }
    }

    /// Records the agents' AAPD repertoires after a tick, once a simulated second (call it
    /// beside [`Recorder::on_tick`] where the agents are at hand: an in-process run).
    /// Nothing is written for agents without the detector.
    pub fn on_detectors<'a>(
        &mut self,
        world: &World,
        agents: impl IntoIterator<Item = &'a swarm_agent::Agent>,
    ) {
        let tick = world.tick();
        if !tick.is_multiple_of(SCENE_EVERY_TICKS) {
            return;
        }
        let bodies = world.bodies();
        let robots: Vec<DetectorMsg> = agents
            .into_iter()
            .filter_map(|a| {
                let d = a.detector()?;
                let robot = a.id();
                let body = bodies.iter().find(|b| b.slot == Some(robot))?.id;
                let (motor, sensor) =
                    (RepertoireMsg::new(d.motor_repertoire()), RepertoireMsg::new(d.sensor_repertoire()));
                Some(DetectorMsg { robot, body, motor, sensor })
            })
            .collect();
        if !robots.is_empty() {
            let msg = DetectorsMsg { tick, t: round_to(tick as f64 * self.dt, 1e6), robots };
            self.write(DETECTORS, tick, &msg);
        }
    }

    /// Writes the summary, flushes the file to disk and puts it in place; on any error
    /// the temporary file is removed and the error names the cause.
    pub fn finish(mut self) -> Result<(), RecordError> {
        let target = self.staged.target().to_path_buf();
        let fail = |reason: String| RecordError::Write { path: target.clone(), reason };
        if let Some(e) = self.error.take() {
            return Err(fail(e));
        }
        self.writer.finish().map_err(|e| fail(cause(&e)))?;
        self.writer.into_inner().into_inner().map_err(|e| fail(e.into_error().to_string()))?;
        self.staged.commit()?;
        Ok(())
    }
}

/// Every channel: topic, schema name, JSON schema; in the order of the channel indices.
pub fn channel_specs() -> [(&'static str, &'static str, serde_json::Value); 6] {
    [
        (ARENA_TOPIC, "swarm.Arena", schema_of::<ArenaMsg>()),
        (BODIES_TOPIC, "swarm.Frame", schema_of::<FrameMsg>()),
        (DETECTIONS_TOPIC, "swarm.Detection", schema_of::<DetectionMsg>()),
        (RESOLUTION_TOPIC, "swarm.Resolution", schema_of::<ResolutionMsg>()),
        (SCENE_TOPIC, "foxglove.SceneUpdate", schema_of::<SceneUpdate>()),
        (DETECTORS_TOPIC, "swarm.Detectors", schema_of::<DetectorsMsg>()),
    ]
}

/// The reason of an MCAP error: its I/O error when it has one ("No space left on device"),
/// which mcap's own message ("I/O error from writing...") hides.
fn cause(e: &McapError) -> String {
    match e {
        McapError::Io(io) => io.to_string(),
        e => e.to_string(),
    }
}
