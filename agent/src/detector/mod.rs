//! Fault detection: the paper's immune-inspired AAPD detector (Algorithm 3) and what it
//! is built from.
//!
//! - [`matching`]: the matching specificity `m`, the comparison kernel;
//! - [`behaviour`]: behavioural samples, signatures `p` and windows `W`;
//! - [`repertoire`]: a repertoire `X` of signatures with their population scores `x_i`;
//! - [`learned`]: the learned faulty repertoires `Y_M` and `Y_S`;
//! - [`aapd`]: one robot's detector, tying them together.

pub mod aapd;
pub mod behaviour;
pub mod learned;
pub mod matching;
pub mod repertoire;
