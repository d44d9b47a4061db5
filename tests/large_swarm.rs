//! Ten thousand robots in one process, and the limits of the other transport and of
//! local exchange.

use crate::support::*;
use swarm_orchestrator::inproc::Simulation;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};

#[test]
fn ten_thousand_robots_run_in_process_and_keep_the_physics_invariants() {
    let dir = scratch("large-swarm");
    let out = dir.join("results.json");
    let o = swarm(&[
        "run",
        "--transport",
        "inproc",
        "--robots",
        "10000",
        "--arena-scale",
        "31.623",
        "--duration",
        "3",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let report = read_report(&out);
    assert_eq!(report.results.ticks, 18);
    assert_eq!(report.results.robots.len(), 10_000);

    // The same swarm stepped here: every robot in the arena, no overlap, none sensing a
    // robot past the range, and the radio's bits never indexed past their capacity.
    let mut s = scenario(10_000, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.arena.scale = 31.623;
    s.trial.duration_s = 3.0;
    let mut sim = Simulation::new(&s, 1).unwrap();
    sim.keep_observations(true);
    sim.run_to_end();
    let world = sim.world();
    assert_eq!(swarm_world::invariants::violation(world), None);
    let obs = world.observations();
    assert!(obs.iter().all(|o| o.radio.everyone == 1 && o.radio.count == 10_000));
    assert!(obs.iter().all(|o| o.robots().iter().all(|r| r.distance <= s.robot.r_max)));
    assert!(obs.iter().any(|o| o.robot_count > 0), "robots in the base see each other");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_ipc_transport_and_local_exchange_refuse_swarms_past_their_limits() {
    let refused = |args: &[&str], must: &[&str]| {
        let o = swarm(args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        for m in must {
            assert!(stderr.contains(m), "{args:?}: `{m}` not in: {stderr}");
        }
    };
    let ipc = ["trial.robots", "--robots", "[1, 1000] over --transport ipc", "--transport inproc"];
    refused(&["run", "--transport", "ipc", "--robots", "1001", "--arena-scale", "4"], &ipc);
    refused(&["run", "--robots", "1001", "--arena-scale", "4"], &ipc);
    let local = ["trial.robots", "communication.exchange = \"local\"", "[1, 1024]"];
    refused(
        &["run", "--transport", "inproc", "--robots", "1025", "--arena-scale", "4", "--exchange", "local"],
        &local,
    );
    // At the limit, local exchange runs.
    let o = swarm(&[
        "run",
        "--transport",
        "inproc",
        "--robots",
        "1024",
        "--arena-scale",
        "10.12",
        "--exchange",
        "local",
        "--duration",
        "2",
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}
