//! Which boards cross which boundary: from one tick's radios, the robots each domain's
//! robots heard. A board of tick `t` is read at `t + 1` by the robots whose radio of
//! `t` heard its robot, so it crosses to a domain exactly when some robot there heard
//! it, and nowhere else.
//!
//! ```
//! use swarm_bridge::route::Routes;
//! use swarm_orchestrator::ipc::domain::Domains;
//! use swarm_protocol::Radio;
//! let domains = Domains::round_robin(4, 2); // 0, 2 in domain 0; 1, 3 in domain 1
//! let mut r = Routes::new(&domains);
//! let mut heard = Radio::default();
//! heard.insert(1);
//! r.heard_by(2, &heard); // robot 2 (domain 0) heard robot 1 (domain 1)
//! assert!(r.needs(0, 1) && !r.needs(0, 3) && !r.needs(1, 0));
//! assert!(r.exports(1).hears(1) && !r.exports(1).hears(3));
//! ```

use swarm_orchestrator::ipc::domain::Domains;
use swarm_protocol::{Radio, RobotId};

/// The robots the robots of each domain heard in one tick.
#[derive(Clone, Debug, PartialEq)]
pub struct Routes {
    domains: Domains,
    /// By domain, the union of its robots' radios.
    heard: Vec<Radio>,
    /// By domain, some robot of it heard everyone (`global` exchange).
    everyone: Vec<bool>,
}

impl Routes {
    /// No robot heard yet.
    pub fn new(domains: &Domains) -> Self {
        let k = domains.count as usize;
        Self { domains: domains.clone(), heard: vec![Radio::default(); k], everyone: vec![false; k] }
    }

    /// Forgets every radio (a new tick).
    pub fn clear(&mut self) {
        self.heard.fill(Radio::default());
        self.everyone.fill(false);
    }

    /// Robot `robot`'s radio of the tick.
    pub fn heard_by(&mut self, robot: RobotId, radio: &Radio) {
        let d = self.domains.of(robot) as usize;
        if radio.everyone != 0 {
            self.everyone[d] = true;
            return;
        }
        for (w, r) in self.heard[d].words.iter_mut().zip(&radio.words) {
            *w |= r;
        }
    }

    /// Some robot of domain `d` heard robot `j`: its board goes to `d`.
    pub fn needs(&self, d: u32, j: RobotId) -> bool {
        self.everyone[d as usize] || self.heard[d as usize].hears(j)
    }

    /// The robots of domain `d` some robot of another domain heard: the boards `d`'s
    /// gateway sends out.
    pub fn exports(&self, d: u32) -> Radio {
        let mut out = Radio::default();
        let of = &self.domains.of_robot;
        for j in (0..of.len() as RobotId).filter(|&j| of[j as usize] == d) {
            if (0..self.domains.count).any(|e| e != d && self.needs(e, j)) {
                out.insert(j);
            }
        }
        out
    }
}
