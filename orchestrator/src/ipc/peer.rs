//! Agent-to-agents messages: one publish-subscribe service per message kind, read in
//! robot-id order and validated on arrival.
//!
//! A kind is a [`PeerMessage`]: the beacon and the fault detector's behavioural window.
//! Adding a kind is an `impl PeerMessage`, one more
//! [`super::services::create_peer_services`] in the world and one more [`PeerLink`] in
//! the agent; the tick protocol does not change. Every peer message of tick `t` is in
//! shared memory before the world publishes observation `t + 1`, so the observation's
//! event is the only wake-up an agent needs.

use super::cells::CellGrid;
use super::names;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use swarm_protocol::RobotId;

use super::error::IpcError;
use super::peer_kind::PeerMessage;
use super::services::{service_name, Held, Svc};

/// Peer messages an agent refused (never used), by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PeerRejections {
    /// Neither of the previous nor of the current tick.
    pub wrong_tick: u64,
    /// From a robot id outside `0..N`.
    pub unknown_robot: u64,
    /// With a non-finite value or a count past its capacity.
    pub non_finite: u64,
    /// A second message of one sender for one tick.
    pub duplicate: u64,
}

impl PeerRejections {
    /// Adds `o` to `self`.
    pub fn add(&mut self, o: &Self) {
        self.wrong_tick += o.wrong_tick;
        self.unknown_robot += o.unknown_robot;
        self.non_finite += o.non_finite;
        self.duplicate += o.duplicate;
    }

    /// All refusals.
    pub fn total(&self) -> u64 {
        self.wrong_tick + self.unknown_robot + self.non_finite + self.duplicate
    }
}

/// How an agent's peer messages travel.
enum Route<'n, M: PeerMessage> {
    /// `global`: a publisher on its group's service, a subscriber on every group's.
    Groups { publisher: Publisher<Svc, M, ()>, subscribers: Vec<Subscriber<Svc, M, ()>> },
    /// `local`: a publisher on the service of the cell it is in, subscribers on the cells
    /// within reach (see [`CellGrid`]), opened as it moves.
    Cells(Box<CellRoute<'n, M>>),
}

struct CellRoute<'n, M: PeerMessage> {
    node: &'n Node<Svc>,
    grid: CellGrid,
    /// The cell published on now (`None` before the robot is first in the arena).
    here: Option<usize>,
    /// Publishers by cell, with the last tick each was used in.
    publishers: BTreeMap<usize, (Publisher<Svc, M, ()>, u64)>,
    subscribers: BTreeMap<usize, Subscriber<Svc, M, ()>>,
    /// Services opened so far.
    opens: u64,
}

impl<M: PeerMessage> CellRoute<'_, M> {
    fn service(&mut self, cell: usize) -> Result<Held<M>, IpcError> {
        self.opens += 1;
        self.node
            .service_builder(&service_name(&names::peer_cell_service(M::KIND, cell))?)
            .publish_subscribe::<M>()
            .open()
            .map_err(|e| IpcError::shared_memory(&format!("the {} service", M::KIND), e))
    }

    /// Subscribes to what `pose` needs and drops what it no longer does; moves the
    /// publisher to the cell of `pose`; drops publishers unused for `IDLE_TICKS`.
    fn follow(&mut self, pose: Option<[f64; 2]>, tick: u64) -> Result<(), IpcError> {
        let kept = self.grid.kept(pose);
        self.subscribers.retain(|c, _| kept.binary_search(c).is_ok());
        for c in self.grid.subscribed(pose) {
            if !self.subscribers.contains_key(&c) {
                let sub = self
                    .service(c)?
                    .subscriber_builder()
                    .create()
                    .map_err(|e| IpcError::shared_memory(&format!("the {} service", M::KIND), e))?;
                self.subscribers.insert(c, sub);
            }
        }
        if let Some([x, y]) = pose.filter(|[x, y]| self.grid.contains(*x, *y)) {
            self.here = Some(self.grid.sending_cell(self.here, x, y));
        }
        self.publishers.retain(|_, (_, last)| *last + IDLE_TICKS > tick);
        Ok(())
    }

    fn publisher(&mut self, tick: u64) -> Result<&Publisher<Svc, M, ()>, IpcError> {
        // not yet in the arena: nobody's radio reaches it, any cell will do
        let here = self.here.unwrap_or(0);
        if !self.publishers.contains_key(&here) {
            let p = self
                .service(here)?
                .publisher_builder()
                .max_loaned_samples(1)
                .create()
                .map_err(|e| IpcError::shared_memory(&format!("the {} service", M::KIND), e))?;
            self.publishers.insert(here, (p, tick));
        }
        let entry = self.publishers.get_mut(&here).expect("just inserted");
        entry.1 = entry.1.max(tick);
        Ok(&entry.0)
    }
}

/// A cell publisher unused for this many ticks is dropped. At least 3: every receiver
/// has drained its last sample by then (lockstep: what is sent at `t` is read at
/// `t + 1`). Far more, so a window publisher (used every 300 ticks) and a robot going
/// back and forth between two cells keep theirs: creating one maps a new segment into
/// every subscriber.
const IDLE_TICKS: u64 = 1000;

/// One agent's end of the peer services of kind `M`: by group under `global` exchange,
/// by arena cell under `local`.
pub struct PeerLink<'n, M: PeerMessage> {
    route: Route<'n, M>,
    me: RobotId,
    /// Two banks by tick parity, indexed by sender: a faster agent may already have sent
    /// tick `t` while this one still reads `t - 1`.
    banks: [Vec<M>; 2],
    /// `tick + 1` of the message in each slot of `banks`, 0 if empty.
    marks: [Vec<u64>; 2],
    scratch: Vec<M>,
    /// Refusals so far.
    pub rejected: PeerRejections,
    /// Messages published.
    pub sent: u64,
    /// Messages received and accepted.
    pub received: u64,
}

impl<'n, M: PeerMessage> PeerLink<'n, M> {
    /// Opens the services the world created, for agent `me` of `n`: the group services,
    /// or (with a cell grid) the cells around `start`, the robot's position at tick 0
    /// (every cell within reach of the base if it is not given).
    pub fn open(
        node: &'n Node<Svc>,
        me: RobotId,
        n: usize,
        cells: Option<CellGrid>,
        start: Option<[f64; 2]>,
    ) -> Result<Self, IpcError> {
        let route = match cells {
            None => {
                let (groups, per) = names::peer_groups(n);
                let mut publisher = None;
                let mut subscribers = Vec::with_capacity(groups);
                for g in 0..groups {
                    let ps = node
                        .service_builder(&service_name(&names::peer_service(M::KIND, g))?)
                        .publish_subscribe::<M>()
                        .open()
                        .map_err(|e| IpcError::shared_memory(&format!("the {} service", M::KIND), e))?;
                    if g == me as usize / per {
                        publisher =
                            Some(ps.publisher_builder().max_loaned_samples(1).create().map_err(|e| {
                                IpcError::shared_memory(&format!("the {} service", M::KIND), e)
                            })?);
                    }
                    subscribers.push(
                        ps.subscriber_builder()
                            .create()
                            .map_err(|e| IpcError::shared_memory(&format!("the {} service", M::KIND), e))?,
                    );
                }
                let publisher = publisher.ok_or(IpcError::NoPeerGroup { robot: me, robots: n })?;
                Route::Groups { publisher, subscribers }
            }
            Some(grid) => {
                let mut r = CellRoute {
                    node,
                    grid,
                    here: None,
                    publishers: BTreeMap::new(),
                    subscribers: BTreeMap::new(),
                    opens: 0,
                };
                r.follow(start, 0)?;
                Route::Cells(Box::new(r))
            }
        };
        Ok(Self {
            route,
            me,
            banks: [vec![M::placeholder(); n], vec![M::placeholder(); n]],
            marks: [vec![0; n], vec![0; n]],
            scratch: Vec::with_capacity(n),
            rejected: PeerRejections::default(),
            sent: 0,
            received: 0,
        })
    }

    /// Under `local` exchange, routes by the robot's position `pose` at `tick` (`None` or
    /// outside the arena: not in it): what it sends from now goes to its cell's service,
    /// and it subscribes to the cells it must hear from at the next tick. Call it after
    /// [`Self::drain`] and before [`Self::publish`]. Nothing to do under `global`.
    pub fn follow(&mut self, pose: Option<[f64; 2]>, tick: u64) -> Result<(), IpcError> {
        match &mut self.route {
            Route::Groups { .. } => Ok(()),
            Route::Cells(r) => r.follow(pose, tick),
        }
    }

    /// Cell services opened so far, start-up included (`local` exchange), and
    /// subscriptions held now.
    pub fn cell_figures(&self) -> (u64, usize) {
        match &self.route {
            Route::Groups { .. } => (0, 0),
            Route::Cells(r) => (r.opens, r.subscribers.len()),
        }
    }

    /// Sends `m` to every other agent (and keeps it as this agent's own).
    pub fn publish(&mut self, m: M) -> Result<(), IpcError> {
        self.publish_unheld(m)?;
        self.hold(self.me as usize, &m);
        Ok(())
    }

    /// Sends `m` without keeping it as this agent's own (the malformed-message test hook).
    pub fn publish_unheld(&mut self, m: M) -> Result<(), IpcError> {
        let publisher = match &mut self.route {
            Route::Groups { publisher, .. } => &*publisher,
            Route::Cells(r) => r.publisher(m.tick())?,
        };
        publisher
            .loan_uninit()
            .map_err(|e| IpcError::messaging(&format!("sending a {}", M::KIND), e))?
            .write_payload(m)
            .send()
            .map_err(|e| IpcError::messaging(&format!("sending a {}", M::KIND), e))?;
        self.sent += 1;
        Ok(())
    }

    fn hold(&mut self, from: usize, m: &M) {
        let b = (m.tick() % 2) as usize;
        self.banks[b][from] = *m;
        self.marks[b][from] = m.tick() + 1;
    }

    /// Drains what arrived, while this agent is at tick `now`: messages of `now - 1` and
    /// `now` are kept, anything else is refused and counted.
    pub fn drain(&mut self, now: u64) -> Result<(), IpcError> {
        let n = self.banks[0].len();
        // one of the two is empty; chained, so no allocation per tick
        let (groups, cells) = match &self.route {
            Route::Groups { subscribers, .. } => (subscribers.as_slice(), None),
            Route::Cells(r) => (&[][..], Some(r.subscribers.values())),
        };
        for sub in groups.iter().chain(cells.into_iter().flatten()) {
            while let Some(s) =
                sub.receive().map_err(|e| IpcError::messaging(&format!("receiving {}s", M::KIND), e))?
            {
                let m: &M = &s;
                let from = m.sender() as usize;
                let b = (m.tick() % 2) as usize;
                if from == self.me as usize {
                    continue; // our own (a subscriber hears its node's publisher), already held
                }
                if from >= n {
                    self.rejected.unknown_robot += 1;
                } else if m.tick() > now || m.tick() + 1 < now {
                    self.rejected.wrong_tick += 1;
                } else if !m.is_well_formed() {
                    self.rejected.non_finite += 1;
                } else if self.marks[b][from] == m.tick() + 1 {
                    self.rejected.duplicate += 1;
                } else {
                    self.received += 1;
                    self.banks[b][from] = *m;
                    self.marks[b][from] = m.tick() + 1;
                }
            }
        }
        Ok(())
    }

    /// The messages of tick `tick`, one per sender that sent one, in robot-id order.
    pub fn of_tick(&mut self, tick: u64) -> &[M] {
        let b = (tick % 2) as usize;
        if self.marks[b].iter().all(|&k| k == tick + 1) {
            return &self.banks[b];
        }
        self.scratch.clear();
        let present = self.marks[b].iter().map(|&k| k == tick + 1);
        self.scratch.extend(self.banks[b].iter().zip(present).filter(|(_, p)| *p).map(|(m, _)| *m));
        &self.scratch
    }
}
