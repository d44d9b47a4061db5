//! What the gateways of a split run carry equals the load model's prediction
//! (`swarm_bridge::model`), computed from the radios of an in-process run of the same
//! trial: under local exchange only the boards heard across a boundary cross.

use swarm_bridge::model::{bridged, loads, measured};
use swarm_orchestrator::ipc::domain::Domains;
use swarm_orchestrator::ipc::IpcOptions;
use swarm_orchestrator::{run_trial, RunOptions};
use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel};
use swarm_protocol::{Exchange, Radio, Scenario};

use crate::support::*;

/// Every robot's radio at every tick of the in-process trial of `s`.
fn radios(s: &Scenario, seed: u64) -> Vec<Vec<Radio>> {
    let mut sim = swarm_orchestrator::inproc::Simulation::new(s, seed).expect("the trial starts");
    sim.keep_observations(true);
    let mut out = Vec::new();
    while !sim.is_done() {
        out.push(sim.world().observations().iter().map(|o| o.radio).collect());
        sim.step();
    }
    out
}

fn check(s: &Scenario, seed: u64, domains: Domains) {
    let opts = IpcOptions { domains: Some(domains.clone()), ..ipc_options() };
    let r = run_trial(s, seed, &RunOptions::ipc(opts)).expect("the split run completes");
    let c = r.communication.as_ref().expect("an ipc run's figures");
    assert!(c.deaths.is_empty(), "{:?}", c.deaths);
    assert_eq!(r.results, trial(s, seed), "the split run's results are the one-process run's");
    let heard = radios(s, seed);
    let model = bridged(s, &domains, |t| heard[t as usize].clone());
    if s.communication.exchange == Exchange::Local {
        let everyone = vec![Radio { everyone: 1, ..Radio::default() }; s.trial.robots as usize];
        let all = bridged(s, &domains, |_| everyone.clone());
        assert!(model[2] < all[2] / 2, "only boards heard across cross: {} of {}", model[2], all[2]);
    }
    assert_eq!(measured(&c.gateways), model, "frames sent, by kind, against the model");
    // bytes too: every frame of a kind has one size
    let sent: Vec<u64> = (0..6).map(|k| c.gateways.iter().map(|g| g.sent[k].bytes).sum()).collect();
    let want: Vec<u64> = loads(&model).iter().map(|l| l.bytes).collect();
    assert_eq!(sent, want);
    // what one side sent, the other received
    for (k, want) in model.iter().enumerate() {
        let got: u64 = c.gateways.iter().map(|g| g.received[k].messages).sum();
        assert_eq!(got, *want, "kind {k} received");
    }
}

#[test]
fn bridged_frames_equal_the_model_under_local_and_global_exchange() {
    let mut s =
        scenario(12, Algorithm::Lpf, ArenaKind::Constrained, FaultModel::All { p_min: 0.01, p_max: 0.1 });
    s.detector.kind = DetectorKind::Aapd;
    s.trial.duration_s = 110.0;
    // an arena twice as wide: under local exchange robots lose each other, so fewer
    // boards cross than under global
    s.arena.scale = 2.0;
    s.communication.range_m = 2.0;
    for (exchange, k) in [(Exchange::Local, 2), (Exchange::Global, 3)] {
        s.communication.exchange = exchange;
        check(&s, 5, Domains::round_robin(12, k));
    }
    s.communication.exchange = Exchange::Local;
    check(&s, 6, Domains::from_ranges(12, &[(0, 2), (3, 8), (9, 11)]).unwrap());
}
