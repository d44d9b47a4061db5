//! The learned faulty repertoires `Y_M` and `Y_S`: signatures labelled faulty before the
//! experiments, kept constant and shared by every robot.
//!
//! They live in a JSON file (format `swarm-learned-y/1`) made by `swarm learn-y`, which
//! records the command, the seeds and the labelling rule that made it. The file committed
//! as `agent/data/learned-y.json` is built in.

use std::sync::{Arc, OnceLock};

use serde::{Deserialize, Serialize};

/// The file format's name and version.
pub const FORMAT: &str = "swarm-learned-y/1";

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
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The path given.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not JSON of the expected shape.
    #[error("not a learned-y file: {0}")]
    NotJson(serde_json::Error),
    /// Another format version (`swarm learn-y` writes the current one).
    #[error("format `{0}`, expected `{FORMAT}`")]
    Format(String),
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
        let text = std::fs::read_to_string(spec)
            .map_err(|source| LearnedYError::Read { path: spec.into(), source })?;
        Self::from_json(&text)
            .map(Arc::new)
            .map_err(|e| LearnedYError::In { path: spec.into(), error: Box::new(e) })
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
