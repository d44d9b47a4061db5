//! A domain on "another host": the world's host runs `swarm run --remote-domains 1
//! --listen ENDPOINT`, and domain 1's gateway is started by hand with `swarm gateway
//! --connect ENDPOINT --domain 1`, which starts that domain's agents itself. Here both
//! are on this machine, over loopback TCP, as separate process trees.

use std::process::{Command, Stdio};

use swarm_orchestrator::ipc::domain::{free_loopback_port, Domains};
use swarm_orchestrator::RunReport;

use crate::support::*;

const SCENARIO: [&str; 16] = [
    "--robots",
    "8",
    "--algorithm",
    "lpf",
    "--arena",
    "constrained",
    "--degrade-all",
    "0.05:0.3",
    "--detector",
    "aapd",
    "--exchange",
    "local",
    "--duration",
    "60",
    "--seed",
    "7",
];

#[test]
fn a_hand_started_gateway_runs_its_domain_and_the_trial_equals_inproc() {
    let dir = scratch("remote-domain");
    let (split, one) = (dir.join("split.json"), dir.join("inproc.json"));
    let endpoint = format!("tcp/127.0.0.1:{}", free_loopback_port().unwrap());
    let world = Command::new(swarm_bin())
        .args(["run", "-q", "--domains", "2", "--remote-domains", "1", "--listen", &endpoint])
        .args(SCENARIO)
        .args(["--out", split.to_str().unwrap()])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    // started after the world's host, as a person on the other host would
    let gateway = Command::new(swarm_bin())
        .args(["gateway", "--connect", &endpoint, "--domain", "1", "--wait", "120"])
        .output()
        .unwrap();
    let world = world.wait_with_output().unwrap();
    assert!(gateway.status.success(), "gateway: {}", String::from_utf8_lossy(&gateway.stderr));
    assert!(world.status.success(), "world's host: {:?}", world.status);
    let said = String::from_utf8_lossy(&gateway.stdout);
    assert!(said.contains("gateway of domain 1: 4 robots"), "{said}");
    let out = swarm(
        &["run", "-q", "--transport", "inproc", "--out", one.to_str().unwrap()]
            .iter()
            .chain(SCENARIO.iter())
            .copied()
            .collect::<Vec<_>>(),
    );
    assert!(out.status.success());
    let r: RunReport = read_report(&split);
    assert_eq!(r.results, read_report(&one).results, "the split trial is the one-process trial");
    let c = r.communication.unwrap();
    assert!(c.deaths.is_empty(), "{:?}", c.deaths);
    // the other host's agents reported through its gateway and the world's
    let agents = c.processes.iter().filter(|p| p.role.starts_with("agent")).count();
    assert_eq!(agents, 8, "{:?}", c.processes);
    let g1 = c.gateways.iter().find(|g| g.domain == 1).expect("domain 1's gateway reported");
    assert!(!g1.lost && g1.robots == 4 && g1.sent.iter().any(|l| l.kind == "window" && l.messages > 0));
    for d in 0..2 {
        let id = Domains::run_id_of(&c.run_id, d);
        assert!(leftovers(&id).is_empty(), "domain {d} left {:?}", leftovers(&id));
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_gateway_offered_no_run_says_where_it_waited_and_fails() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_loopback_port().unwrap());
    let out = swarm(&["gateway", "--connect", &endpoint, "--domain", "1", "--wait", "1"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&endpoint) && err.contains("--remote-domains 1"), "{err}");
}

#[test]
fn a_run_in_one_domain_starts_no_gateway_and_reports_none() {
    let dir = scratch("one-domain");
    let out = dir.join("one.json");
    let run = swarm(&[
        "run",
        "-q",
        "--robots",
        "4",
        "--duration",
        "5",
        "--domains",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    // the results file of a run in one domain is what it was before domains existed
    assert!(!text.contains("\"gateways\""), "{text}");
    let c = read_report(&out).communication.unwrap();
    assert!(c.processes.iter().all(|p| !p.role.starts_with("gateway")), "{:?}", c.processes);
    assert_eq!(c.processes.len(), 2 + 4, "the orchestrator, the world and 4 agents: {:?}", c.processes);
    std::fs::remove_dir_all(dir).unwrap();
}
