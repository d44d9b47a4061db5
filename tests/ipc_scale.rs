//! A hundred agent processes.

mod support;

use support::*;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};

#[test]
fn a_hundred_agent_processes_complete_a_short_run() {
    let mut s = scenario(100, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.trial.duration_s = 10.0;
    let r = ipc_trial(&s, 5);
    let c = r.communication.as_ref().unwrap();
    assert!(c.deaths.is_empty(), "{:?}", c.deaths);
    assert_eq!(r.ticks, 60);
    assert_eq!(c.processes.iter().filter(|p| p.role.starts_with("agent")).count(), 100);
    assert!(leftovers(&c.run_id).is_empty());
    assert_eq!(without_communication(&r.to_json()), trial(&s, 5).to_json());
}
