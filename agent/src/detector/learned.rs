//! The learned faulty repertoires `Y_M` and `Y_S`: signatures labelled faulty before the
//! experiments, kept constant and shared by every robot.
//!
//! They live in a JSON file (format `swarm-learned-y/1`) made by `swarm learn-y`, which
//! records the command, the seeds and the labelling rule that made it. The file committed
//! as `agent/data/learned-y.json` is built in.

use std::sync::{Arc, OnceLock};

use serde::{Deserialize, Serialize};
use swarm_protocol::files::ReadError;
use swarm_protocol::WINDOW_CAPACITY;

/// The file format's name and version.
pub const FORMAT: &str = "swarm-learned-y/1";

/// The most signatures a repertoire may hold: ten times the paper's (101 motor, 93
/// sensor); every robot matches all of them every few seconds.
pub const MAX_SIGNATURES: usize = 1000;

/// The largest learned-repertoire file read, bytes: [`MAX_SIGNATURES`] of each kind at the
/// longest signature (`signature_len` = [`WINDOW_CAPACITY`]: 3 values a motor sample, 1 a
/// sensor sample), pretty-printed in under 40 bytes a value, and room for the provenance.
pub const MAX_FILE_BYTES: u64 =
    (MAX_SIGNATURES * 4 * WINDOW_CAPACITY * 40) as u64 + swarm_protocol::files::MIB;

/// The built-in learned repertoires.
const BUILTIN: &str = include_str!("../../data/learned-y.json");

/// `Y_M` and `Y_S`, with how they were made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnedY {
    /// Always [`FORMAT`].
    pub format: String,
    /// How the file was made: the command line, seeds and labelling rule.
    pub provenance: serde_json::Value,
    /// Samples per signature.
    pub signature_len: usize,
    /// `Y_M`: motor signatures, each `3 * signature_len` values, dimension-major
    /// (`v / v_max`, then `(omega / omega_max + 1) / 2`, then `Delta P / Delta P_max`).
    pub motor: Vec<Vec<f64>>,
    /// `Y_S`: sensor signatures of `gamma / r_max`, each `signature_len` values.
    pub sensor: Vec<Vec<f64>>,
}

/// Why a learned-repertoire file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum LearnedYError {
    /// The file cannot be read, is no regular file, or is over [`MAX_FILE_BYTES`].
    #[error("cannot read {0}")]
    Read(ReadError),
    /// Not JSON of the expected shape.
    #[error("not a learned-y file: {0}")]
    NotJson(serde_json::Error),
    /// Another format version (`swarm learn-y` writes the current one).
    #[error("format `{0}`, expected `{FORMAT}`")]
    Format(String),
    /// `signature_len` outside `[1, WINDOW_CAPACITY]`, or more than [`MAX_SIGNATURES`] of a kind.
    #[error("{what} is {got}; accepted: {accepted}")]
    Size {
        /// `signature_len`, `motor signatures` or `sensor signatures`.
        what: &'static str,
        /// What the file has.
        got: usize,
        /// The accepted range.
        accepted: String,
    },
    /// Learned for another signature length than the scenario's `detector.signature_len`.
    #[error("learned for signature_len = {file}; the scenario has detector.signature_len = {scenario}")]
    SignatureLen {
        /// The file's.
        file: usize,
        /// The scenario's.
        scenario: usize,
    },
    /// A signature of the wrong length for `signature_len`.
    #[error("{repertoire} signature {index} has {got} values, expected {expected}")]
    Length {
        /// `motor` or `sensor`.
        repertoire: &'static str,
        /// Which signature.
        index: usize,
        /// Its length.
        got: usize,
        /// The length `signature_len` asks for.
        expected: usize,
    },
    /// One of the errors above, in the file at `path`.
    #[error("{path}: {error}")]
    In {
        /// The file.
        path: String,
        /// What is wrong with it.
        error: Box<LearnedYError>,
    },
}

impl LearnedY {
    /// Parses and checks a learned-repertoire file.
    pub fn from_json(text: &str) -> Result<Self, LearnedYError> {
        let y: LearnedY = serde_json::from_str(text).map_err(LearnedYError::NotJson)?;
        if y.format != FORMAT {
            return Err(LearnedYError::Format(y.format));
        }
        let n = y.signature_len;
        let size = |what, got, accepted: String| LearnedYError::Size { what, got, accepted };
        if !(1..=WINDOW_CAPACITY).contains(&n) {
            return Err(size("signature_len", n, format!("an integer in [1, {WINDOW_CAPACITY}]")));
        }
        for (what, got) in [("motor signatures", y.motor.len()), ("sensor signatures", y.sensor.len())] {
            if got > MAX_SIGNATURES {
                return Err(size(what, got, format!("at most {MAX_SIGNATURES}")));
            }
        }
        let length =
            |repertoire, index, got, expected| LearnedYError::Length { repertoire, index, got, expected };
        if let Some(bad) = y.motor.iter().position(|p| p.len() != 3 * n) {
            return Err(length("motor", bad, y.motor[bad].len(), 3 * n));
        }
        if let Some(bad) = y.sensor.iter().position(|p| p.len() != n) {
            return Err(length("sensor", bad, y.sensor[bad].len(), n));
        }
        Ok(y)
    }

    /// The built-in repertoires.
    pub fn builtin() -> Arc<LearnedY> {
        static CELL: OnceLock<Arc<LearnedY>> = OnceLock::new();
        CELL.get_or_init(|| {
            Arc::new(LearnedY::from_json(BUILTIN).expect("the built-in learned-y file is valid"))
        })
        .clone()
    }

    /// `"builtin"` or a file path, as `detector.learned_y` says.
    pub fn resolve(spec: &str) -> Result<Arc<LearnedY>, LearnedYError> {
        if spec == "builtin" {
            return Ok(Self::builtin());
        }
        let text = swarm_protocol::files::read_to_string_bounded(std::path::Path::new(spec), MAX_FILE_BYTES)
            .map_err(LearnedYError::Read)?;
        Self::from_json(&text)
            .map(Arc::new)
            .map_err(|e| LearnedYError::In { path: spec.into(), error: Box::new(e) })
    }

    /// Checks that these repertoires were learned for signatures of `signature_len`
    /// samples (the scenario's `detector.signature_len`).
    pub fn check_signature_len(&self, signature_len: usize) -> Result<(), LearnedYError> {
        if self.signature_len == signature_len {
            Ok(())
        } else {
            Err(LearnedYError::SignatureLen { file: self.signature_len, scenario: signature_len })
        }
    }

    /// An empty set (no learned faults).
    pub fn empty(signature_len: usize) -> Self {
        Self {
            format: FORMAT.into(),
            provenance: serde_json::Value::Null,
            signature_len,
            motor: Vec::new(),
            sensor: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(signature_len: usize, motor: usize) -> String {
        let sig = format!("[{}]", vec!["0.5"; 3 * signature_len].join(","));
        let motor = vec![sig; motor].join(",");
        format!("{{\"format\": \"{FORMAT}\", \"provenance\": null, \"signature_len\": {signature_len}, \"motor\": [{motor}], \"sensor\": []}}")
    }

    #[test]
    fn a_file_that_is_no_repertoire_is_refused_at_once() {
        let e = LearnedY::resolve("/dev/zero").unwrap_err();
        assert!(matches!(e, LearnedYError::Read(ReadError::NotRegular { .. })), "{e}");
        assert!(e.to_string().contains("/dev/zero"), "{e}");
        assert!(matches!(
            LearnedY::from_json(&file(0, 0)),
            Err(LearnedYError::Size { what: "signature_len", .. })
        ));
        let e = LearnedY::from_json(&file(1, MAX_SIGNATURES + 1)).unwrap_err();
        assert!(e.to_string().contains("motor signatures is 1001; accepted: at most 1000"), "{e}");
        let y = LearnedY::from_json(&file(2, 3)).unwrap();
        assert!(y.check_signature_len(2).is_ok());
        assert!(y.check_signature_len(30).unwrap_err().to_string().contains("signature_len = 2"));
        // The limit holds the largest file of the format as `swarm learn-y` writes it.
        let largest = LearnedY {
            format: FORMAT.into(),
            provenance: serde_json::Value::Null,
            signature_len: WINDOW_CAPACITY,
            motor: vec![vec![-0.123_456_789_012_345_67; 3 * WINDOW_CAPACITY]; MAX_SIGNATURES],
            sensor: vec![vec![-0.123_456_789_012_345_67; WINDOW_CAPACITY]; MAX_SIGNATURES],
        };
        let text = serde_json::to_string_pretty(&largest).unwrap();
        assert!((text.len() as u64) < MAX_FILE_BYTES, "{} bytes", text.len());
    }
}
