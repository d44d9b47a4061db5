//! The recorder: an observer of the tick loop that writes MCAP.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use serde::Serialize;
use swarm_protocol::Scenario;
use swarm_world::World;

use super::error::RecordError;
use super::messages::*;

/// Writes a trial, tick by tick, to an MCAP file. It only reads the world.
pub struct Recorder {
    writer: Writer<BufWriter<File>>,
    scenario: Scenario,
    seed: u64,
    dt: f64,
    channels: [u16; 4],
    sequence: u32,
    detections_written: usize,
    last_resolution: ResolutionMsg,
    arena_written: bool,
    error: Option<String>,
}

const ARENA: usize = 0;
const BODIES: usize = 1;
const DETECTIONS: usize = 2;
const RESOLUTION: usize = 3;

impl Recorder {
    /// Creates `path` (zstd-compressed chunks) with the channels of [`super`].
    pub fn create(path: &Path, scenario: &Scenario, seed: u64) -> Result<Self, RecordError> {
        let fail =
            |e: &dyn std::fmt::Display| RecordError::Create { path: path.into(), reason: e.to_string() };
        let file = File::create(path).map_err(|e| fail(&e))?;
        let mut writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .profile("")
            .library(concat!("swarm ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| fail(&e))?;
        let mut channels = [0u16; 4];
        let specs = [
            (ARENA_TOPIC, "swarm.Arena", arena_schema()),
            (BODIES_TOPIC, "swarm.Frame", frame_schema()),
            (DETECTIONS_TOPIC, "swarm.Detection", detection_schema()),
            (RESOLUTION_TOPIC, "swarm.Resolution", resolution_schema()),
        ];
        for (i, (topic, name, schema)) in specs.into_iter().enumerate() {
            let data = serde_json::to_vec(&schema).expect("schema serialises");
            let schema_id = writer.add_schema(name, "jsonschema", &data).map_err(|e| fail(&e))?;
            channels[i] =
                writer.add_channel(schema_id, topic, "json", &BTreeMap::new()).map_err(|e| fail(&e))?;
        }
        Ok(Self {
            writer,
            scenario: scenario.clone(),
            seed,
            dt: scenario.dt(),
            channels,
            sequence: 0,
            detections_written: 0,
            last_resolution: ResolutionMsg::default(),
            arena_written: false,
            error: None,
        })
    }

    fn write<T: Serialize>(&mut self, channel: usize, tick: u64, msg: &T) {
        if self.error.is_some() {
            return;
        }
        let data = serde_json::to_vec(msg).expect("message serialises");
        let time = (tick as f64 * self.dt * 1e9).round() as u64;
        let header = MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time: time,
            publish_time: time,
        };
        self.sequence = self.sequence.wrapping_add(1);
        if let Err(e) = self.writer.write_to_known_channel(&header, &data) {
            self.error = Some(e.to_string());
        }
    }

    /// Records the world after a tick (call it from the tick loop's observer).
    pub fn on_tick(&mut self, world: &World) {
        let tick = world.tick();
        if !self.arena_written {
            let arena = ArenaMsg::new(&self.scenario, self.seed, world);
            self.write(ARENA, 0, &arena);
            self.arena_written = true;
        }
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
            self.detections_written += 1;
        }
        let counters = ResolutionMsg::new(res, tick);
        if counters.counters_differ(&self.last_resolution) {
            self.write(RESOLUTION, tick, &counters);
            self.last_resolution = counters;
        }
    }

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<(), RecordError> {
        if let Some(e) = self.error.take() {
            return Err(RecordError::Write(e.to_string()));
        }
        self.writer.finish().map_err(|e| RecordError::Write(e.to_string()))?;
        Ok(())
    }
}
