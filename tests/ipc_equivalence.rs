//! The ipc transport gives the inproc results, byte for byte (the ipc-only
//! `communication` section aside), and refuses malformed messages.

use crate::support::*;
use swarm_protocol::scenario::{
    Algorithm, ArenaKind, DetectorKind, FaultModel, ResolutionPolicy, Suppression,
};

fn assert_same(s: &swarm_protocol::Scenario, seed: u64) -> swarm_orchestrator::RunReport {
    let ipc = ipc_trial(s, seed);
    let c = ipc.communication.as_ref().expect("ipc results carry a communication section");
    assert!(c.deaths.is_empty() && !c.interrupted, "{c:?}");
    assert!(leftovers(&c.run_id).is_empty(), "run {} left {:?}", c.run_id, leftovers(&c.run_id));
    let inproc = trial(s, seed);
    assert!(ipc.results == inproc, "ipc and inproc differ for {:?}", s.trial);
    assert_eq!(ipc.results.to_json(), inproc.to_json());
    ipc
}

#[test]
fn ipc_equals_inproc_for_every_size_algorithm_and_arena() {
    let mut k = 0;
    for n in [5, 10, 20] {
        for alg in [Algorithm::Gpf, Algorithm::Lpf] {
            for arena in [ArenaKind::Open, ArenaKind::Constrained] {
                k += 1;
                // half of them with every coefficient degrading, so degradation runs too
                let faults =
                    if k % 2 == 0 { FaultModel::All { p_min: 0.01, p_max: 0.15 } } else { FaultModel::None };
                let mut s = scenario(n, alg, arena, faults);
                s.trial.duration_s = 20.0;
                let r = assert_same(&s, 100 + k);
                let c = r.communication.unwrap();
                // every robot's observation went out once per tick
                let obs = c.services.iter().filter(|x| x.service.starts_with("swarm/obs/"));
                assert!(obs
                    .filter(|x| x.pattern == swarm_orchestrator::ipc::names::CHANNEL_PATTERN)
                    .all(|x| x.messages == r.results.ticks));
                assert_eq!(c.processes.iter().filter(|p| p.role.starts_with("agent")).count(), n as usize);
                // global exchange: every agent opened every other board at start-up, and only then
                let every = u64::from(n * (n - 1));
                assert_eq!((c.board_opens_at_start_up, c.board_opens), (every, every));
            }
        }
    }
}

#[test]
fn ipc_equals_inproc_with_the_aapd_detector_on() {
    // Behavioural windows travel over iceoryx2: the suppression term, the detections and
    // the resolutions must come out bit for bit as in one process.
    for (n, policy, duration) in
        [(10, ResolutionPolicy::Predictive, 600.0), (5, ResolutionPolicy::Reactive, 300.0)]
    {
        let mut s =
            scenario(n, Algorithm::Gpf, ArenaKind::Open, FaultModel::All { p_min: 0.05, p_max: 0.15 });
        s.detector.kind = DetectorKind::Aapd;
        s.resolution.policy = policy;
        s.trial.duration_s = duration;
        let r = assert_same(&s, 22);
        assert!(!r.results.detections.is_empty(), "the run must exercise detection ({policy:?})");
        let c = r.communication.unwrap();
        let windows = c.services.iter().filter(|x| x.service == "swarm/peer/board/*/window");
        assert!(windows.map(|x| x.messages).sum::<u64>() > 0, "windows went over the boards");
        assert!(c.delivered.windows > 0, "{:?}", c.delivered);
    }
}

#[test]
fn ipc_equals_inproc_with_sensing_and_odometry_noise() {
    // The world draws the noise as it builds observations: both transports carry the
    // same noisy bytes, and the detector sees the same noisy samples.
    let mut s = scenario(5, Algorithm::Gpf, ArenaKind::Open, FaultModel::All { p_min: 0.05, p_max: 0.15 });
    s.detector.kind = DetectorKind::Aapd;
    s.resolution.policy = ResolutionPolicy::Predictive;
    s.noise = swarm_protocol::scenario::NoiseConfig::TURTLEBOT3.scaled(2.0);
    s.trial.duration_s = 120.0;
    let r = assert_same(&s, 31);
    assert!(r.to_json().contains("\"noise\""));
}

#[test]
fn two_runs_at_the_same_time_give_what_each_gives_alone() {
    let mut a = scenario(10, Algorithm::Lpf, ArenaKind::Open, FaultModel::None);
    a.trial.duration_s = 60.0;
    let mut b =
        scenario(10, Algorithm::Gpf, ArenaKind::Constrained, FaultModel::Motor { share: 0.4, p: 0.33 });
    b.trial.duration_s = 60.0;
    let (sa, sb) = (a.clone(), b.clone());
    let ta = std::thread::spawn(move || ipc_trial(&sa, 3));
    let tb = std::thread::spawn(move || ipc_trial(&sb, 4));
    let (ra, rb) = (ta.join().unwrap(), tb.join().unwrap());
    assert_ne!(ra.communication.as_ref().unwrap().run_id, rb.communication.as_ref().unwrap().run_id);
    assert_eq!(ra.results, trial(&a, 3));
    assert_eq!(rb.results, trial(&b, 4));
}

#[test]
fn malformed_commands_and_beacons_are_refused_and_counted_never_applied() {
    // GPF without a detector: its controllers use no beacon, so the trial must stay the
    // inproc one although three beacons of every robot are refused
    let n = 5u32;
    let mut s = scenario(n, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.trial.duration_s = 20.0;
    let opts = swarm_orchestrator::ipc::IpcOptions { inject_bad_at_tick: 30, ..ipc_options() };
    let ipc = swarm_orchestrator::run_trial(&s, 8, &swarm_orchestrator::RunOptions::ipc(opts)).unwrap();
    let mut expected = trial(&s, 8);
    // at tick 30 every agent sent one command each with a wrong tick, an unknown robot id
    // and a non-finite velocity before its real one: the world refused them all
    let r = &mut expected.rejected_messages;
    r.wrong_tick += n as u64;
    r.unknown_robot += n as u64;
    r.non_finite += n as u64;
    assert_eq!(ipc.results.rejected_messages, expected.rejected_messages);
    // ... and at ticks 30, 31 and 32 every agent wrote on its board a beacon claiming
    // another robot, one with a non-finite distance and one claiming a later tick: each
    // other agent refused each of them
    let c = ipc.communication.as_ref().unwrap();
    let b = c.rejected_peer_messages;
    let others = (n * (n - 1)) as u64;
    assert_eq!(
        (b.wrong_tick, b.unknown_robot, b.non_finite, b.duplicate),
        (others, others, others, 0),
        "{b:?}"
    );
    let f = swarm_orchestrator::inproc::run(&s, 8).unwrap().figures();
    assert_eq!(c.delivered.beacons, f.delivered.beacons - 3 * others, "refused beacons are not delivered");
    // nothing of it was applied: the trial is the inproc one
    let mut ipc_plain = ipc.results.clone();
    ipc_plain.rejected_messages = expected.rejected_messages;
    assert_eq!(ipc_plain, expected);
    assert!(leftovers(&c.run_id).is_empty());
}

#[test]
fn the_cli_defaults_to_ipc_and_reports_the_load() {
    let dir = scratch("ipc-cli");
    let out = dir.join("r.json");
    let o = swarm(&["run", "--robots", "3", "--duration", "10", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("wake-ups per tick") && stdout.contains("tick latency p50"), "{stdout}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let c = &v["communication"];
    assert_eq!(c["transport"], "ipc");
    assert!(c["tick_latency"]["p99_us"].as_f64().unwrap() > 0.0);
    assert!(c["processes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["role"] == "world" && p["peak_rss_kb"].as_u64().unwrap() > 0));
    let o = swarm(&[
        "run",
        "--transport",
        "inproc",
        "--robots",
        "3",
        "--duration",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    assert!(v.get("communication").is_none());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ipc_equals_inproc_under_local_exchange_and_delivers_the_same() {
    // The radio filter runs in both transports from the world's marks: a short range
    // (robots drift in and out of it) must still give the inproc trial bit for bit, and
    // both must hand the agents the same beacons and windows. The `heard` suppression
    // weighs each window by how many arrived, which differs per robot and update here.
    let mut s = scenario(10, Algorithm::Lpf, ArenaKind::Open, FaultModel::All { p_min: 0.05, p_max: 0.15 });
    s.detector.kind = DetectorKind::Aapd;
    s.resolution.policy = ResolutionPolicy::Predictive;
    s.trial.duration_s = 320.0;
    s.communication.exchange = swarm_protocol::Exchange::Local;
    s.communication.range_m = 3.0;
    s.detector.suppression = Suppression::Heard;
    let r = assert_same(&s, 31);
    let mut paper = s.clone();
    paper.detector.suppression = Suppression::Sum;
    assert_ne!(trial(&paper, 31), r.results, "heard weighs suppression");
    let figures = swarm_orchestrator::inproc::run(&s, 31).unwrap().figures();
    let c = r.communication.unwrap();
    assert_eq!(c.delivered, figures.delivered);
    // fewer than the 9 others per tick of global exchange, but some
    let global_beacons = 9 * 10 * (r.results.ticks - 1);
    assert!(c.delivered.beacons > 0 && c.delivered.beacons < global_beacons, "{:?}", c.delivered);
    let sent: u64 =
        c.services.iter().filter(|x| x.service == "swarm/peer/board/*/window").map(|x| x.messages).sum();
    assert!(c.delivered.windows > 0 && c.delivered.windows < 9 * sent, "{:?} of {sent} windows", c.delivered);
}

#[test]
fn local_exchange_over_the_boards_gives_the_inproc_trial_with_moves_replacements_and_scaled_arenas() {
    // Under local exchange an agent reads the boards of the robots its radio heard,
    // opening each the first time: every message that reached a robot must still arrive
    // as robots move, T_R replacements appear in the base, and in a scaled arena.
    let mut a = scenario(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::All { p_min: 0.05, p_max: 0.15 });
    a.detector.kind = DetectorKind::Aapd;
    a.resolution.policy = ResolutionPolicy::Reactive;
    a.trial.duration_s = 400.0;
    a.communication.exchange = swarm_protocol::Exchange::Local;
    a.communication.range_m = 2.0;
    let r = assert_same(&a, 41);
    assert!(
        r.results.resolution.replacements > 0,
        "the run must exercise replacements: {:?}",
        r.results.resolution
    );
    // a lost message would not always change the results, but always the deliveries
    let f = swarm_orchestrator::inproc::run(&a, 41).unwrap().figures();
    let c = r.communication.as_ref().unwrap();
    assert_eq!(c.delivered, f.delivered);
    // a 2 m radio hears some of the others: their boards were opened as they were heard
    // (and closed again once unheard for a while, so opened again later)
    assert!(c.board_opens > 0, "{} board opens", c.board_opens);
    // the boards of the robots each radio reached at tick 0 were opened at start-up
    let first: usize = swarm_orchestrator::ipc::first_heard::first_heard(&a, 41).iter().map(Vec::len).sum();
    assert!(first > 0, "no robot heard another at tick 0");
    assert_eq!(c.board_opens_at_start_up, first as u64);
    let mut b = scenario(40, Algorithm::Lpf, ArenaKind::Open, FaultModel::None);
    b.detector.kind = DetectorKind::Aapd;
    b.trial.duration_s = 120.0;
    b.arena.scale = 2.0;
    b.communication.exchange = swarm_protocol::Exchange::Local;
    b.communication.range_m = 3.0;
    let r = assert_same(&b, 42);
    let c = r.communication.unwrap();
    let f = swarm_orchestrator::inproc::run(&b, 42).unwrap().figures();
    assert_eq!(c.delivered, f.delivered);
}

#[test]
fn a_controller_of_ones_own_runs_over_ipc_from_its_own_binary_as_it_runs_in_process() {
    // `cargo test` builds the CLI package's examples beside the `swarm` binary; this one
    // serves the world and agent processes itself with a circling controller, runs the
    // trial both ways and exits 0 only if the results agree
    let exe = swarm_bin().parent().unwrap().join("examples/own_controller");
    assert!(
        exe.exists(),
        "{} was not built: `cargo test` builds it, `cargo test --test system` alone does not \
         (`cargo build --release --examples` first)",
        exe.display()
    );
    let o = std::process::Command::new(&exe).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("ipc: 4 agent processes, 120 ticks"), "{stderr}");
    let r: swarm_orchestrator::TrialResults = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r.scenario.trial.robots, 4);
    // the circling controller, not the paper's: no robot forages, every one moved
    assert_eq!(r.total_resources, 0);
    assert!(r.robots.iter().all(|x| x.energy_used > 0.0), "{:?}", r.robots);
    assert!(r.detections.is_empty());
}
