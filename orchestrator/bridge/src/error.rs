//! Why a gateway failed: its Zenoh link ([`LinkError`]: Zenoh's own errors are boxed trait
//! objects whose text is all they offer, so each variant keeps that text beside what was
//! being done and on which endpoint or key), or anything else ([`GatewayError`]).

use std::time::Duration;

/// What can go wrong on a gateway's Zenoh session.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// An endpoint string is not a Zenoh endpoint (`tcp/127.0.0.1:7447`).
    #[error("endpoint {endpoint:?} is not a Zenoh endpoint: {message}")]
    Endpoint {
        /// The endpoint as given.
        endpoint: String,
        /// Zenoh's message.
        message: String,
    },
    /// Zenoh refused a setting of the session's configuration.
    #[error("configuration {key} = {value}: {message}")]
    Config {
        /// The configuration key (`transport/link/tx/lease`).
        key: String,
        /// The JSON5 value that was refused.
        value: String,
        /// Zenoh's message.
        message: String,
    },
    /// The session did not open (typically a listening endpoint that is taken).
    #[error("opening a Zenoh session ({role} {endpoints}): {message}")]
    Open {
        /// `listen` or `connect`.
        role: &'static str,
        /// The role's endpoints, comma-separated.
        endpoints: String,
        /// Zenoh's message.
        message: String,
    },
    /// Closing the session failed.
    #[error("closing the Zenoh session: {message}")]
    Close {
        /// Zenoh's message.
        message: String,
    },
    /// Declaring a sender, receiver, token or watch failed (an invalid key, a closed session).
    #[error("declaring {what} on {key:?}: {message}")]
    Declare {
        /// What was declared.
        what: &'static str,
        /// The key or key expression.
        key: String,
        /// Zenoh's message.
        message: String,
    },
    /// A put failed (the session is closed, or a blocked link was closed).
    #[error("sending on {key:?}: {message}")]
    Send {
        /// The sender's key.
        key: String,
        /// Zenoh's message.
        message: String,
    },
    /// The receiver's session is closed: nothing more will arrive.
    #[error("receiving on {key:?}: the session is closed")]
    Closed {
        /// The receiver's key.
        key: String,
    },
    /// No liveliness token matching the key expression appeared in time.
    #[error("no liveliness token matching {key_expr:?} within {timeout:?}")]
    NotAlive {
        /// The key expression waited for.
        key_expr: String,
        /// How long it was waited for.
        timeout: Duration,
    },
}

use swarm_orchestrator::ipc::IpcError;

/// Why a gateway failed.
#[derive(Debug, thiserror::Error)]
pub enum GatewayError {
    /// Its shared-memory side (iceoryx2) failed.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// Its Zenoh side failed.
    #[error("Zenoh: {0}")]
    Link(#[from] LinkError),
    /// A payload from another gateway did not decode: a gateway of another build, or a
    /// corrupted stream.
    #[error("a payload from another domain's gateway did not decode ({0}); are both hosts running the same build of swarm?")]
    Wire(String),
    /// A frame could not be encoded.
    #[error("encoding a frame: {0}")]
    Encode(String),
    /// The gateway was started wrongly.
    #[error("{0}")]
    Usage(String),
    /// The other side did not appear in time.
    #[error("{0}")]
    Unreachable(String),
}

impl From<bincode::error::DecodeError> for GatewayError {
    fn from(e: bincode::error::DecodeError) -> Self {
        Self::Wire(e.to_string())
    }
}

impl From<bincode::error::EncodeError> for GatewayError {
    fn from(e: bincode::error::EncodeError) -> Self {
        Self::Encode(e.to_string())
    }
}
