//! What travels between gateways: [`Frame`]s, packed back to back into one Zenoh
//! payload per wake-up ([`Packet`]), in bincode's checked encoding with fixed-width
//! integers (every frame of a kind has one size, so the load model predicts bytes
//! exactly), and the tally of what a gateway sent and received.
//!
//! ```
//! use swarm_bridge::wire::{Frame, Packet, Tally};
//! let mut p = Packet::default();
//! p.push(&Frame::Stop { robot: 3 }).unwrap();
//! p.push(&Frame::Stop { robot: 4 }).unwrap();
//! let mut tally = Tally::default();
//! let frames = Packet::decode(p.bytes(), &mut tally).unwrap();
//! assert_eq!(frames, vec![Frame::Stop { robot: 3 }, Frame::Stop { robot: 4 }]);
//! assert_eq!(tally.loads()[4].messages, 2);
//! ```

use swarm_orchestrator::ipc::control::write_frame;
use swarm_orchestrator::ipc::figures::BridgeLoad;
use swarm_orchestrator::ipc::IpcError;

use crate::error::GatewayError;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation, Radio, RobotId};

/// One message between domains.
// A frame lives between its decoding and its use: boxing every observation would cost an
// allocation each; only the rare 9.6 kB window is boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, bincode::Encode, bincode::Decode)]
pub enum Frame {
    /// The world's observation of one robot of the receiving domain.
    Observation(Observation),
    /// A command an agent sent on robot `channel`'s command service (the world judges
    /// whom it claims to be).
    Command {
        /// The robot whose command service it came on.
        channel: RobotId,
        /// As sent.
        command: Command,
    },
    /// What robot `robot` wrote on its peer board for `tick`: its beacon and, when due,
    /// its behavioural window `W_j`, for the receiving domain's mirror of that board.
    Board {
        /// The board's robot.
        robot: RobotId,
        /// The tick it was written for (its slot).
        tick: u64,
        /// The beacon, as written.
        beacon: Beacon,
        /// The window, if one of `tick` is on the board.
        window: Option<Box<BehaviouralWindow>>,
    },
    /// The world asks robot `robot`'s agent to exit.
    Stop {
        /// The robot.
        robot: RobotId,
    },
    /// The robots of the receiving domain whose boards of `tick` some robot of another
    /// domain heard (its radio of `tick`): only those cross. Sent with the observations
    /// of `tick`, and applied before them.
    Exports {
        /// The tick.
        tick: u64,
        /// The robots, as a radio's set.
        robots: Radio,
    },
}

/// The kinds of frame, as [`BridgeLoad::kind`] names them.
pub const KINDS: [&str; 6] = ["observation", "command", "beacon", "window", "stop", "exports"];

impl Frame {
    fn kind(&self) -> usize {
        match self {
            Frame::Observation(_) => 0,
            Frame::Command { .. } => 1,
            Frame::Board { window: None, .. } => 2,
            Frame::Board { window: Some(_), .. } => 3,
            Frame::Stop { .. } => 4,
            Frame::Exports { .. } => 5,
        }
    }
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_fixed_int_encoding().with_little_endian()
}

/// Frames on their way into one payload, tallied as they are added.
#[derive(Default)]
pub struct Packet {
    bytes: Vec<u8>,
    tally: Tally,
}

impl Packet {
    /// Appends `frame`.
    pub fn push(&mut self, frame: &Frame) -> Result<(), bincode::error::EncodeError> {
        let len = bincode::encode_into_std_write(frame, &mut self.bytes, config())?;
        self.tally.add(frame.kind(), len);
        Ok(())
    }

    /// Nothing added since the last [`Packet::take`].
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// The payload so far.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Empties the packet for reuse, adding what it held to `sent`.
    pub fn take(&mut self, sent: &mut Tally) {
        sent.merge(&self.tally);
        self.tally = Tally::default();
        self.bytes.clear();
    }

    /// The frames of a payload, tallied into `received`. A payload that does not decode
    /// whole is refused: a gateway of another build or a corrupted stream.
    pub fn decode(payload: &[u8], received: &mut Tally) -> Result<Vec<Frame>, bincode::error::DecodeError> {
        let mut frames = Vec::new();
        let mut at = 0;
        while at < payload.len() {
            let (frame, len): (Frame, usize) = bincode::decode_from_slice(&payload[at..], config())?;
            received.add(frame.kind(), len);
            frames.push(frame);
            at += len;
        }
        Ok(frames)
    }
}

/// Messages and bytes by kind of frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    messages: [u64; 6],
    bytes: [u64; 6],
}

impl Tally {
    fn add(&mut self, kind: usize, len: usize) {
        self.messages[kind] += 1;
        self.bytes[kind] += len as u64;
    }

    /// Adds `o` to `self`.
    pub fn merge(&mut self, o: &Tally) {
        for k in 0..KINDS.len() {
            self.messages[k] += o.messages[k];
            self.bytes[k] += o.bytes[k];
        }
    }

    /// Every kind's load, in [`KINDS`] order.
    pub fn loads(&self) -> Vec<BridgeLoad> {
        (0..KINDS.len())
            .map(|k| BridgeLoad { kind: KINDS[k].into(), messages: self.messages[k], bytes: self.bytes[k] })
            .collect()
    }
}

/// The encoded size of every frame of a kind, in [`KINDS`] order: what the load model
/// multiplies its message counts by.
pub fn frame_sizes() -> [u64; 6] {
    let size = |f: &Frame| bincode::encode_to_vec(f, config()).map_or(0, |v| v.len() as u64);
    let beacon = Beacon::empty(0, 0);
    let window = BehaviouralWindow::empty(0, 0);
    [
        size(&Frame::Observation(Observation::empty(0, 0))),
        size(&Frame::Command { channel: 0, command: Command::idle(0, 0) }),
        size(&Frame::Board { robot: 0, tick: 0, beacon, window: None }),
        size(&Frame::Board { robot: 0, tick: 0, beacon, window: Some(Box::new(window)) }),
        size(&Frame::Stop { robot: 0 }),
        size(&Frame::Exports { tick: 0, robots: Radio::default() }),
    ]
}

/// The Zenoh key of what the world's gateway sends to domain `d`'s.
pub fn down_key(run_id: &str, d: u32) -> String {
    format!("swarm/{run_id}/down/{d}")
}

/// The Zenoh key of what domain `d`'s gateway sends to the world's.
pub fn up_key(run_id: &str, d: u32) -> String {
    format!("swarm/{run_id}/up/{d}")
}

/// The Zenoh keys of what every domain sends to the world's gateway.
pub fn up_keys(run_id: &str) -> String {
    format!("swarm/{run_id}/up/*")
}

/// The liveliness token of domain `d`'s gateway.
pub fn token_key(run_id: &str, d: u32) -> String {
    format!("swarm/{run_id}/gateway/{d}")
}

/// The domain of a gateway's token key, if it is one of run `run_id`.
pub fn domain_of_token(run_id: &str, key: &str) -> Option<u32> {
    key.strip_prefix(&format!("swarm/{run_id}/gateway/"))?.parse().ok()
}

/// The liveliness token of a gateway that waits, on another host, for domain `d`'s hand-off.
pub fn join_key(d: u32) -> String {
    format!("swarm/join/{d}")
}

/// Where the world's gateway puts domain `d`'s hand-off.
pub fn handoff_key(d: u32) -> String {
    format!("swarm/handoff/{d}")
}

/// Where domain `d`'s gateway on another host puts its report (its agents' with it).
pub fn reports_key(run_id: &str, d: u32) -> String {
    format!("swarm/{run_id}/reports/{d}")
}

/// `value` as one control-plane frame ([`write_frame`]): a hand-off or a report.
pub fn framed<T: serde::Serialize>(value: &T) -> Result<Vec<u8>, GatewayError> {
    let mut bytes = Vec::new();
    write_frame(&mut bytes, value).map_err(|e| IpcError::control_plane("encoding a frame", e))?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_frame_of_a_kind_has_one_size_and_round_trips() {
        let mut b = Beacon::empty(7, 2);
        b.link_count = 3;
        b.links[2].distance = 0.25;
        let mut w = BehaviouralWindow::empty(7, 2);
        w.len = 4;
        w.sensor[3] = f64::NAN;
        let frames = [
            Frame::Board { robot: 2, tick: 7, beacon: b, window: Some(Box::new(w)) },
            Frame::Board { robot: 2, tick: 7, beacon: b, window: None },
            Frame::Command { channel: 5, command: Command::idle(u64::MAX, 5) },
        ];
        let mut p = Packet::default();
        frames.iter().for_each(|f| p.push(f).unwrap());
        let sizes = frame_sizes();
        assert_eq!(p.bytes().len() as u64, sizes[3] + sizes[2] + sizes[1]);
        let back = Packet::decode(p.bytes(), &mut Tally::default()).unwrap();
        // NaN != NaN: compare the bits of the window that carried one
        assert_eq!(format!("{back:?}"), format!("{frames:?}"));
    }

    #[test]
    fn a_truncated_or_foreign_payload_is_refused() {
        let mut p = Packet::default();
        p.push(&Frame::Observation(Observation::empty(1, 1))).unwrap();
        let cut = &p.bytes()[..p.bytes().len() - 1];
        assert!(Packet::decode(cut, &mut Tally::default()).is_err());
        assert!(Packet::decode(&[9, 0, 0, 0], &mut Tally::default()).is_err());
    }
}
