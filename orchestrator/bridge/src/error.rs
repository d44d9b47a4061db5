//! The errors of the gateway's Zenoh link. Zenoh's own errors are boxed trait objects
//! whose text is all they offer; each variant keeps that text beside what was being done
//! and on which endpoint or key, so a failed run says where it failed.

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
