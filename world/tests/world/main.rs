//! The world's own tests, through its public API only, in one binary: the state machine,
//! the physical invariants under random commands, and fault resolution driven by hand.

mod physics;
mod resolution;
mod state;
