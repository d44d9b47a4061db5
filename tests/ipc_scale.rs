//! A hundred, two hundred and a thousand agent processes (one after the other, in one
//! test: together they would need more memory than a CI machine has).

use crate::support::*;
use swarm_orchestrator::ipc::preflight::files_need;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};

#[test]
fn a_hundred_then_two_hundred_then_a_thousand_agent_processes_complete_a_short_run() {
    let _alone = exclusive();
    let mut s = scenario(100, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.trial.duration_s = 10.0;
    let r = ipc_trial(&s, 5);
    let c = r.communication.as_ref().unwrap();
    assert!(c.deaths.is_empty(), "{:?}", c.deaths);
    assert_eq!(r.results.ticks, 60);
    assert_eq!(c.processes.iter().filter(|p| p.role.starts_with("agent")).count(), 100);
    assert!(leftovers(&c.run_id).is_empty());
    assert_eq!(r.results, trial(&s, 5));

    // Two hundred, with local exchange (each agent reads its neighbours' boards), in an arena scaled to keep
    // the paper's density.
    let mut s = scenario(200, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.trial.duration_s = 51.0; // windows go out at tick 299
    s.arena.scale = (200.0f64 / 10.0).sqrt();
    s.detector.kind = swarm_protocol::scenario::DetectorKind::Aapd;
    s.communication.exchange = swarm_protocol::Exchange::Local;
    s.communication.range_m = 5.0;
    let r = ipc_trial(&s, 6);
    let c = r.communication.as_ref().unwrap();
    assert!(c.deaths.is_empty(), "{:?}", c.deaths);
    assert_eq!(c.processes.iter().filter(|p| p.role.starts_with("agent")).count(), 200);
    assert!(c.shared_memory.allocated_bytes > 0);
    // reading a board makes no file: the files are what the preflight expects of N alone
    let most = files_need(200);
    assert!(c.shared_memory.files > 0 && c.shared_memory.files <= most, "{} files", c.shared_memory.files);
    let windows = c.services.iter().find(|x| x.service == "swarm/peer/board/*/window");
    assert_eq!(windows.map(|w| w.messages), Some(200), "{:?}", c.services);
    assert!(leftovers(&c.run_id).is_empty());
    assert_eq!(r.results, trial(&s, 6));

    // A thousand under local exchange: every agent starts, takes part and reads the boards
    // of its neighbours only (under global exchange it would open 999 each)
    let mut s = scenario(1000, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.trial.duration_s = 5.0;
    s.arena.scale = 10.0;
    s.communication.exchange = swarm_protocol::Exchange::Local;
    s.communication.range_m = 5.0;
    let r = ipc_trial(&s, 7);
    let c = r.communication.as_ref().unwrap();
    assert!(c.deaths.is_empty(), "{:?}", c.deaths);
    assert_eq!(c.processes.iter().filter(|p| p.role.starts_with("agent")).count(), 1000);
    assert!(c.board_opens > 0 && c.board_opens < 1000 * 999 / 4, "{} board opens", c.board_opens);
    // those its radio reached at tick 0 (the crowded base) before the first tick
    let first: usize = swarm_orchestrator::ipc::first_heard::first_heard(&s, 7).iter().map(Vec::len).sum();
    assert!(first > 1000, "{first} robots heard at tick 0");
    assert_eq!(c.board_opens_at_start_up, first as u64);
    let most = files_need(1000);
    assert!(c.shared_memory.files <= most, "{} files, {} board opens", c.shared_memory.files, c.board_opens);
    assert!(leftovers(&c.run_id).is_empty());
    assert_eq!(r.results, trial(&s, 7));
}
