//! The control plane: the start-up hand-off a world or agent process reads from its
//! stdin and the end-of-run reports it writes to its stdout, as length-prefixed bincode
//! frames. Only these travel outside shared memory.

use std::io::{Read, Write};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use swarm_protocol::{RobotId, Scenario};

use super::error::IpcError;

/// The start-up hand-off the orchestrator writes to a world or agent process's stdin.
///
/// The scenario travels as JSON text inside the bincode frame: its `FaultModel` is an
/// internally tagged enum, which bincode's serde path cannot decode (it is not
/// self-describing). JSON round-trips every `f64` exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Handoff {
    /// The run id (see [`super::names::run_prefix`]).
    pub run_id: String,
    /// The trial seed.
    pub seed: u64,
    /// The scenario, as JSON.
    pub scenario_json: String,
    /// Wall-clock milliseconds after which an agent that has not answered is dead.
    pub agent_timeout_ms: u64,
    /// Test hook: at this tick every agent also sends malformed messages (0 = never).
    pub inject_bad_at_tick: u64,
    /// The world runs at most this many times real time (0 = as fast as it can).
    pub max_speed: f64,
    /// The world shows the trial's progress on stderr.
    pub progress: bool,
    /// The run's split over domains (`None`: one domain, no gateway).
    pub split: Option<super::domain::Split>,
    /// The robots whose boards this agent opens at start-up, before its first tick
    /// ([`super::first_heard`]). Empty in the world's and the gateways' hand-offs.
    pub first_heard: Vec<RobotId>,
}

impl Handoff {
    /// A hand-off for `scenario`.
    pub fn new(run_id: &str, seed: u64, scenario: &Scenario, agent_timeout_ms: u64) -> Self {
        Self {
            run_id: run_id.to_string(),
            seed,
            scenario_json: serde_json::to_string(scenario).expect("scenario serialises"),
            agent_timeout_ms,
            inject_bad_at_tick: 0,
            max_speed: 0.0,
            progress: false,
            split: None,
            first_heard: Vec::new(),
        }
    }

    /// The hand-off of robot `robot`'s agent: this one, with the robots whose boards it
    /// opens at start-up, `heard[robot]` ([`super::first_heard`]; none if `heard` has no
    /// such entry).
    pub fn for_agent(&self, heard: &[Vec<RobotId>], robot: usize) -> Handoff {
        Handoff { first_heard: heard.get(robot).cloned().unwrap_or_default(), ..self.clone() }
    }

    /// The hand-off of every domain of its run: this one, with each domain's run id (its
    /// iceoryx2 prefix and root). One domain: just this one.
    pub fn domain_handoffs(&self) -> Vec<Handoff> {
        let Some(split) = &self.split else { return vec![self.clone()] };
        (0..split.domains.count)
            .map(|d| Handoff { run_id: super::domain::Domains::run_id_of(&split.run_id, d), ..self.clone() })
            .collect()
    }

    /// The scenario.
    pub fn scenario(&self) -> Result<Scenario, IpcError> {
        serde_json::from_str(&self.scenario_json).map_err(|e| IpcError::BadScenario(e.to_string()))
    }
}

/// The byte the orchestrator writes to the world's stdin to ask for a graceful stop.
pub const STOP_BYTE: u8 = b'S';

fn config() -> bincode::config::Configuration {
    bincode::config::standard()
}

/// Writes `value` as one frame: a little-endian `u32` length, then its bincode bytes.
pub fn write_frame<T: Serialize>(w: &mut impl Write, value: &T) -> std::io::Result<()> {
    let bytes = bincode::serde::encode_to_vec(value, config()).map_err(std::io::Error::other)?;
    let len = u32::try_from(bytes.len()).map_err(std::io::Error::other)?;
    w.write_all(&len.to_le_bytes())?;
    w.write_all(&bytes)?;
    w.flush()
}

/// The largest frame [`read_frame`] accepts: far above any hand-off or report (a report
/// holds the results of one trial), far below the 4 GiB a garbage length could ask for.
pub const MAX_FRAME: usize = 256 << 20;

/// Reads one frame written by [`write_frame`].
pub fn read_frame<T: DeserializeOwned>(r: &mut impl Read) -> std::io::Result<T> {
    let mut len = [0u8; 4];
    r.read_exact(&mut len)?;
    let len = u32::from_le_bytes(len) as usize;
    if len > MAX_FRAME {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("a frame of {len} bytes, more than the {MAX_FRAME} a frame may hold"),
        ));
    }
    let mut bytes = vec![0u8; len];
    r.read_exact(&mut bytes)?;
    let (v, _) = bincode::serde::decode_from_slice(&bytes, config()).map_err(std::io::Error::other)?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handoff_round_trips_through_a_frame() {
        let mut s = Scenario::default();
        s.trial.duration_s = 0.1 + 0.2;
        s.degradation.faults = swarm_protocol::FaultModel::Motor { share: 0.4, p: 0.33 };
        let h = Handoff::new("r1", 9, &s, 2000);
        let mut buf = Vec::new();
        write_frame(&mut buf, &h).unwrap();
        let back: Handoff = read_frame(&mut buf.as_slice()).unwrap();
        assert_eq!(back, h);
        assert_eq!(back.scenario().unwrap(), s);
    }

    #[test]
    fn a_frame_longer_than_the_limit_is_refused_before_it_is_read() {
        let garbage = u32::MAX.to_le_bytes();
        let e = read_frame::<Handoff>(&mut garbage.as_slice()).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
        assert!(e.to_string().contains("4294967295 bytes"), "{e}");
    }
}
