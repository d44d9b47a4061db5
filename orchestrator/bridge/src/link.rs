//! One Zenoh session of a gateway: what carries the traffic between two iceoryx2 domains.
//!
//! The session is configured here, in code, and from Zenoh's built-in defaults only: no
//! configuration file or `ZENOH_CONFIG` of the machine enters, so a run behaves the same
//! wherever it is started. The settings follow what `docs/spec/CROSS-HOST.md` measured of
//! Zenoh 1.10:
//!
//! - Peer mode with explicit endpoints: a listening side listens only where it is told
//!   (without an explicit list a peer also listens on every interface) and connects
//!   nowhere; a connecting side listens nowhere.
//! - Multicast and gossip scouting off: nothing is discovered, and no UDP multicast socket
//!   is opened, so a loopback run stays on 127.0.0.1 and a cross-host run reaches only the
//!   hosts it names.
//! - `CongestionControl::Block` on every sender: with the default `Drop`, 17-88 % of a
//!   stream vanished silently, which a lockstep bridge cannot afford.
//! - A lease of the caller's choice (`transport/link/tx/lease`, 4 keep-alives in each):
//!   a hung peer or a lost host sends no close and is noticed only after the lease it
//!   announced, 10 s by default.
//! - Liveliness tokens, watched with history, are how a lost peer is noticed: a data
//!   subscriber gets no signal of its own when its peer goes.
//! - A connecting side retries every 100 ms at first (`connect/retry`, set as a whole
//!   object: its fields cannot be inserted one by one), so a peer that comes back is
//!   reconnected within about 0.1 s instead of 1 s.
//!
//! Everything is synchronous (`zenoh::Wait`): Zenoh runs its own tokio runtimes, and the
//! gateway's threads never need one of their own.

use std::collections::BTreeSet;
use std::str::FromStr;
use std::time::{Duration, Instant};

use zenoh::config::{Config, EndPoint};
use zenoh::handlers::{FifoChannel, FifoChannelHandler};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::{Sample, SampleKind};
use zenoh::{Session, Wait};

use crate::error::LinkError;

/// Samples a receiver holds before Zenoh's rx thread waits for the reader: far more than
/// one lockstep tick puts on a key, so a tick's burst never stalls the link.
const RECEIVER_CAPACITY: usize = 1 << 14;
/// Liveliness events a watch holds: peers come and go rarely.
const WATCH_CAPACITY: usize = 1 << 10;
/// Keep-alives sent in each lease, Zenoh's default: a link is declared lost only after
/// several of them are missed in a row, not on one late packet.
const KEEP_ALIVES_PER_LEASE: u32 = 4;
/// The connecting side's retries: 100 ms first, doubling up to 1 s while nobody answers.
const CONNECT_RETRY: &str = "{period_init_ms: 100, period_max_ms: 1000, period_increase_factor: 2}";

/// Where a session listens or connects: Zenoh endpoints such as `tcp/127.0.0.1:7447`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Role {
    /// Listen on exactly these endpoints and connect nowhere (the side that waits).
    Listen(Vec<String>),
    /// Connect to these endpoints, retrying in the background, and listen nowhere.
    Connect(Vec<String>),
}

impl Role {
    /// `listen` or `connect`, for messages.
    fn name(&self) -> &'static str {
        match self {
            Role::Listen(_) => "listen",
            Role::Connect(_) => "connect",
        }
    }

    /// The role's endpoints.
    fn endpoints(&self) -> &[String] {
        match self {
            Role::Listen(e) | Role::Connect(e) => e,
        }
    }
}

/// `s` as a JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if u32::from(c) < 0x20 => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `endpoints` as a JSON array, each checked to be a Zenoh endpoint first so that a
/// malformed one is named on its own.
fn endpoint_list(endpoints: &[String]) -> Result<String, LinkError> {
    let mut items = Vec::with_capacity(endpoints.len());
    for e in endpoints {
        EndPoint::from_str(e)
            .map_err(|err| LinkError::Endpoint { endpoint: e.clone(), message: err.to_string() })?;
        items.push(json_string(e));
    }
    Ok(format!("[{}]", items.join(", ")))
}

/// The session's whole configuration: Zenoh's defaults with the settings of the module
/// documentation on top.
pub(crate) fn config(role: &Role, lease: Duration) -> Result<Config, LinkError> {
    let lease_ms = u64::try_from(lease.as_millis()).unwrap_or(u64::MAX);
    if lease_ms == 0 {
        return Err(LinkError::Config {
            key: "transport/link/tx/lease".into(),
            value: format!("{lease:?}"),
            message: "the lease must be at least 1 ms".into(),
        });
    }
    let endpoints = endpoint_list(role.endpoints())?;
    let (listen, connect) = match role {
        Role::Listen(_) => (endpoints, "[]".to_string()),
        Role::Connect(_) => ("[]".to_string(), endpoints),
    };
    let settings = [
        ("mode", "\"peer\"".to_string()),
        ("listen/endpoints", listen),
        // A listener that cannot bind fails the open at once, without retrying.
        ("listen/timeout_ms", "0".into()),
        ("listen/exit_on_failure", "true".into()),
        ("connect/endpoints", connect),
        // A connector keeps retrying in the background, however long the other side takes.
        ("connect/timeout_ms", "-1".into()),
        ("connect/exit_on_failure", "false".into()),
        ("connect/retry", CONNECT_RETRY.into()),
        ("scouting/multicast/enabled", "false".into()),
        ("scouting/gossip/enabled", "false".into()),
        ("transport/link/tx/lease", lease_ms.to_string()),
        ("transport/link/tx/keep_alive", KEEP_ALIVES_PER_LEASE.to_string()),
    ];
    let mut config = Config::default();
    for (key, value) in settings {
        config.insert_json5(key, &value).map_err(|err| LinkError::Config {
            key: key.into(),
            value: value.clone(),
            message: err.to_string(),
        })?;
    }
    Ok(config)
}

/// A closure turning Zenoh's error of declaring `what` on `key` into a [`LinkError`].
fn declare_error<'a>(what: &'static str, key: &'a str) -> impl FnOnce(zenoh::Error) -> LinkError + 'a {
    move |err| LinkError::Declare { what, key: key.to_owned(), message: err.to_string() }
}

/// One Zenoh session of a gateway. Dropping it closes the session: its senders,
/// receivers and tokens stop working and the peers see its tokens go.
pub struct Link {
    /// The session everything of this link is declared on.
    session: Session,
}

impl Link {
    /// Opens a peer-mode session in `role`, announcing `lease` as the time after which a
    /// silent link is declared lost. A [`Role::Listen`] fails if an endpoint cannot be
    /// bound; a [`Role::Connect`] returns while it still retries in the background (after
    /// Zenoh's start delay of about 0.5 s when nobody answers). Errors name the endpoints
    /// and carry Zenoh's message.
    pub fn open(role: &Role, lease: Duration) -> Result<Link, LinkError> {
        let config = config(role, lease)?;
        let session = zenoh::open(config).wait().map_err(|err| LinkError::Open {
            role: role.name(),
            endpoints: role.endpoints().join(", "),
            message: err.to_string(),
        })?;
        Ok(Link { session })
    }

    /// A reliable, ordered sender on `key`, blocking when the link is congested
    /// (`CongestionControl::Block`) rather than dropping what it sends.
    pub fn sender(&self, key: &str) -> Result<Sender, LinkError> {
        let publisher = self
            .session
            .declare_publisher(key.to_owned())
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(declare_error("a sender", key))?;
        Ok(Sender { key: key.to_owned(), publisher })
    }

    /// A receiver of the payloads put on `key`, in the order they were sent, queued in a
    /// FIFO channel large enough that a lockstep tick's burst never holds up Zenoh's rx
    /// thread.
    pub fn receiver(&self, key: &str) -> Result<Receiver, LinkError> {
        let subscriber = self
            .session
            .declare_subscriber(key.to_owned())
            .with(FifoChannel::new(RECEIVER_CAPACITY))
            .wait()
            .map_err(declare_error("a receiver", key))?;
        Ok(Receiver { key: key.to_owned(), subscriber })
    }

    /// Declares the liveliness token `key`, alive for the peers until the returned
    /// [`Token`] drops or the session goes. Declared after this side's receivers, it tells
    /// a peer that sees it that those receivers are in place too (declarations travel in
    /// order on the link).
    pub fn token(&self, key: &str) -> Result<Token, LinkError> {
        let token = self
            .session
            .liveliness()
            .declare_token(key.to_owned())
            .wait()
            .map_err(declare_error("a liveliness token", key))?;
        Ok(Token { _token: token })
    }

    /// Watches the liveliness tokens matching `key_expr`: the ones alive now first
    /// (history on), then every appearance and disappearance.
    pub fn watch(&self, key_expr: &str) -> Result<Watch, LinkError> {
        let subscriber = self
            .session
            .liveliness()
            .declare_subscriber(key_expr.to_owned())
            .history(true)
            .with(FifoChannel::new(WATCH_CAPACITY))
            .wait()
            .map_err(declare_error("a liveliness watch", key_expr))?;
        Ok(Watch { subscriber })
    }

    /// Waits up to `timeout` until a token matching `key_expr` is alive (how one side
    /// waits for the other) and returns the keys alive then, sorted: the first one and
    /// any that arrived with it.
    pub fn wait_alive(&self, key_expr: &str, timeout: Duration) -> Result<Vec<String>, LinkError> {
        let watch = self.watch(key_expr)?;
        let deadline = Instant::now() + timeout;
        let mut alive = BTreeSet::new();
        loop {
            match watch.subscriber.recv_deadline(deadline) {
                Ok(Some(sample)) => apply(&mut alive, liveness(&sample)),
                Ok(None) => return Err(LinkError::NotAlive { key_expr: key_expr.to_owned(), timeout }),
                Err(_) => return Err(LinkError::Closed { key: key_expr.to_owned() }),
            }
            while let Some(event) = watch.try_next() {
                apply(&mut alive, event);
            }
            if !alive.is_empty() {
                return Ok(alive.into_iter().collect());
            }
        }
    }

    /// Closes the session now, reporting Zenoh's error if closing fails (dropping the
    /// link closes it too, silently).
    pub fn close(self) -> Result<(), LinkError> {
        self.session.close().wait().map_err(|err| LinkError::Close { message: err.to_string() })
    }
}

/// Applies one liveliness event to the set of keys alive.
fn apply(alive: &mut BTreeSet<String>, event: Liveness) {
    match event {
        Liveness::Alive(key) => {
            alive.insert(key);
        }
        Liveness::Gone(key) => {
            alive.remove(&key);
        }
    }
}

/// The liveliness event a watch's sample stands for.
fn liveness(sample: &Sample) -> Liveness {
    let key = sample.key_expr().as_str().to_owned();
    match sample.kind() {
        SampleKind::Put => Liveness::Alive(key),
        SampleKind::Delete => Liveness::Gone(key),
    }
}

/// A reliable, ordered, blocking sender on one key. It is `Send + Sync`: two threads of a
/// gateway may share it.
pub struct Sender {
    /// The key, for messages.
    key: String,
    /// The publisher, declared with `CongestionControl::Block`.
    publisher: Publisher<'static>,
}

impl Sender {
    /// Puts `bytes` on the key. Blocks while the link is congested; fails if the session
    /// is closed, or if the link stayed congested so long that Zenoh closed it.
    pub fn send(&self, bytes: &[u8]) -> Result<(), LinkError> {
        self.publisher
            .put(bytes)
            .wait()
            .map_err(|err| LinkError::Send { key: self.key.clone(), message: err.to_string() })
    }
}

/// The payloads put on one key, in order.
pub struct Receiver {
    /// The key, for messages.
    key: String,
    /// The subscriber and its FIFO channel.
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
}

impl Receiver {
    /// The next payload, waiting up to `timeout`: `Ok(None)` when none came in time, an
    /// error only once the session is closed.
    pub fn recv_timeout(&self, timeout: Duration) -> Result<Option<Vec<u8>>, LinkError> {
        self.received(self.subscriber.recv_timeout(timeout))
    }

    /// The next payload if one is queued: `Ok(None)` when none is, an error only once the
    /// session is closed.
    pub fn try_recv(&self) -> Result<Option<Vec<u8>>, LinkError> {
        self.received(self.subscriber.try_recv())
    }

    /// The payload of what the channel gave.
    fn received(&self, got: zenoh::Result<Option<Sample>>) -> Result<Option<Vec<u8>>, LinkError> {
        match got {
            Ok(sample) => Ok(sample.map(|s| s.payload().to_bytes().into_owned())),
            Err(_) => Err(LinkError::Closed { key: self.key.clone() }),
        }
    }
}

/// A liveliness token, alive for the peers while this value lives.
pub struct Token {
    /// Undeclared on drop.
    _token: LivelinessToken,
}

/// The appearances and disappearances of the liveliness tokens matching a key expression.
pub struct Watch {
    /// The liveliness subscriber (history on) and its FIFO channel.
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
}

impl Watch {
    /// The next event if one is queued (`None` too once the session is closed).
    pub fn try_next(&self) -> Option<Liveness> {
        self.subscriber.try_recv().ok().flatten().map(|s| liveness(&s))
    }

    /// The next event, waiting up to `timeout` (`None` when none came in time, or once
    /// the session is closed).
    pub fn next_timeout(&self, timeout: Duration) -> Option<Liveness> {
        self.subscriber.recv_timeout(timeout).ok().flatten().map(|s| liveness(&s))
    }
}

/// A change of a watched liveliness token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Liveness {
    /// The token with this key is alive (it was declared, or was alive when watching began).
    Alive(String),
    /// The token with this key is gone: undeclared, or its session closed or lost.
    Gone(String),
}

/// A free TCP port on 127.0.0.1 for a loopback run's listener: bound at port 0, read and
/// released, so another process may in principle take it before the listener does.
pub fn free_loopback_port() -> std::io::Result<u16> {
    let socket = std::net::TcpListener::bind(("127.0.0.1", 0))?;
    Ok(socket.local_addr()?.port())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Long enough that a loaded machine never loses a link by accident.
    const LEASE: Duration = Duration::from_secs(5);
    /// How long a test waits for anything before it fails.
    const PATIENCE: Duration = Duration::from_secs(10);

    fn loopback() -> String {
        format!("tcp/127.0.0.1:{}", free_loopback_port().unwrap())
    }

    /// A listening session and one connected to it, on a free loopback port.
    fn pair() -> (Link, Link) {
        let endpoint = loopback();
        let a = Link::open(&Role::Listen(vec![endpoint.clone()]), LEASE).unwrap();
        let b = Link::open(&Role::Connect(vec![endpoint]), LEASE).unwrap();
        (a, b)
    }

    /// Message `i` of the stream: its index, then bytes that depend on both.
    fn message(i: u32) -> Vec<u8> {
        let mut m = i.to_le_bytes().to_vec();
        m.extend((0..10_000u32).map(|j| (i.wrapping_mul(31) ^ j) as u8));
        m
    }

    #[test]
    fn a_blocking_stream_arrives_whole_and_in_order() {
        let (a, b) = pair();
        let rx = b.receiver("test/data").unwrap();
        let _ready = b.token("test/b").unwrap();
        assert_eq!(a.wait_alive("test/b", PATIENCE).unwrap(), ["test/b"]);
        let tx = a.sender("test/data").unwrap();
        for i in 0..1000 {
            tx.send(&message(i)).unwrap();
        }
        for i in 0..1000 {
            let got = rx.recv_timeout(PATIENCE).unwrap();
            assert!(got == Some(message(i)), "message {i} arrives intact, in order");
        }
        assert_eq!(rx.try_recv().unwrap(), None, "nothing more than was sent");
        b.close().unwrap();
        assert!(matches!(rx.recv_timeout(PATIENCE), Err(LinkError::Closed { .. })));
        assert!(matches!(rx.try_recv(), Err(LinkError::Closed { .. })));
    }

    #[test]
    fn a_watch_sees_a_peer_come_and_go() {
        let (a, b) = pair();
        let _token = a.token("test/a").unwrap();
        let watch = b.watch("test/*").unwrap();
        assert_eq!(watch.next_timeout(PATIENCE), Some(Liveness::Alive("test/a".into())));
        drop(a);
        assert_eq!(watch.next_timeout(PATIENCE), Some(Liveness::Gone("test/a".into())));
        assert_eq!(watch.try_next(), None);
    }

    #[test]
    fn connecting_where_nobody_listens_opens_and_retries_in_the_background() {
        let endpoint = loopback();
        let early = Link::open(&Role::Connect(vec![endpoint.clone()]), LEASE)
            .expect("Zenoh opens a connecting peer session even with nobody listening");
        let late = Link::open(&Role::Listen(vec![endpoint]), LEASE).unwrap();
        let _token = late.token("test/late").unwrap();
        assert_eq!(early.wait_alive("test/late", PATIENCE).unwrap(), ["test/late"]);
    }

    #[test]
    fn listening_on_a_taken_endpoint_fails_naming_it() {
        let taken = std::net::TcpListener::bind(("127.0.0.1", 0)).unwrap();
        let endpoint = format!("tcp/{}", taken.local_addr().unwrap());
        let Err(err) = Link::open(&Role::Listen(vec![endpoint.clone()]), LEASE) else {
            panic!("listening on a taken endpoint fails");
        };
        assert!(matches!(err, LinkError::Open { role: "listen", .. }), "{err}");
        assert!(err.to_string().contains(&endpoint), "{err}");
    }

    #[test]
    fn a_malformed_endpoint_or_a_zero_lease_is_refused_by_name() {
        let bad = "127.0.0.1:7447".to_string();
        let err = config(&Role::Connect(vec![bad.clone()]), LEASE).unwrap_err();
        assert!(matches!(&err, LinkError::Endpoint { endpoint, .. } if *endpoint == bad));
        let err = config(&Role::Listen(vec![loopback()]), Duration::ZERO).unwrap_err();
        assert!(err.to_string().contains("transport/link/tx/lease"), "{err}");
    }

    #[test]
    fn the_configuration_stays_on_the_named_endpoints() {
        let endpoint = "tcp/127.0.0.1:7447".to_string();
        let get = |c: &Config, key: &str| c.get_json(key).unwrap().replace(' ', "");
        let listen = config(&Role::Listen(vec![endpoint.clone()]), Duration::from_millis(1500));
        let connect = config(&Role::Connect(vec![endpoint.clone()]), LEASE);
        for c in [listen.as_ref().unwrap(), connect.as_ref().unwrap()] {
            assert_eq!(get(c, "mode"), "\"peer\"");
            assert_eq!(get(c, "scouting/multicast/enabled"), "false");
            assert_eq!(get(c, "scouting/gossip/enabled"), "false");
            assert_eq!(get(c, "transport/link/tx/keep_alive"), "4");
        }
        let (listen, connect) = (listen.unwrap(), connect.unwrap());
        assert_eq!(get(&listen, "listen/endpoints"), format!("[\"{endpoint}\"]"));
        assert_eq!(get(&listen, "connect/endpoints"), "[]");
        assert_eq!(get(&listen, "transport/link/tx/lease"), "1500");
        assert_eq!(get(&connect, "listen/endpoints"), "[]");
        assert_eq!(get(&connect, "connect/endpoints"), format!("[\"{endpoint}\"]"));
        let retry = get(&connect, "connect/retry");
        assert!(retry.contains("\"period_init_ms\":100"), "{retry}");
    }

    #[test]
    fn senders_are_shared_between_threads() {
        fn send_sync<T: Send + Sync>() {}
        fn send<T: Send>() {}
        send_sync::<Sender>();
        send::<Receiver>();
        send::<Watch>();
        send::<Link>();
    }
}
