//! Runs split over several iceoryx2 domains joined by gateways over Zenoh (loopback TCP),
//! with real processes: the trial is the inproc one byte for byte, the gateways carry
//! exactly the observations, commands and stop requests the split implies (and receive
//! what the others sent), a killed gateway loses its domain's robots and the run
//! completes, Ctrl-C stops every domain, and nothing of any domain is left behind. The
//! refused splits (`--domains`, `--domain-of`) are in tests/data/bad_inputs.tsv.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use swarm_orchestrator::ipc::domain::Domains;
use swarm_orchestrator::ipc::figures::Communication;
use swarm_orchestrator::ipc::figures::GatewayReport;
use swarm_orchestrator::ipc::IpcOptions;
use swarm_orchestrator::{run_trial, RunOptions, RunReport};
use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel};
use swarm_protocol::{Exchange, Scenario};

use crate::support::*;

/// Ticks of a supervised run: 240 simulated seconds at 6 Hz.
const TICKS: u64 = 1440;
/// A run asked to end (or whose gateway was killed) that has not ended after this hangs.
const GUARD: Duration = Duration::from_secs(60);

/// Messages and bytes of `kind` a gateway sent (`sent`) or received.
fn load(g: &GatewayReport, sent: bool, kind: &str) -> (u64, u64) {
    let loads = if sent { &g.sent } else { &g.received };
    loads.iter().find(|l| l.kind == kind).map_or((0, 0), |l| (l.messages, l.bytes))
}

/// Over all gateways: messages and bytes of `kind` sent, and received.
fn totals(gs: &[GatewayReport], kind: &str) -> ((u64, u64), (u64, u64)) {
    let sum = |sent| gs.iter().map(|g| load(g, sent, kind)).fold((0, 0), |(m, b), (m2, b2)| (m + m2, b + b2));
    (sum(true), sum(false))
}

/// The gateway of domain `d`.
fn gateway(c: &Communication, d: u32) -> &GatewayReport {
    c.gateways.iter().find(|g| g.domain == d).unwrap_or_else(|| panic!("no report of gateway {d}: {c:?}"))
}

/// Nothing of any of the `k` domains of run `run_id` is left.
fn assert_no_leftovers(run_id: &str, k: u32) {
    for d in 0..k {
        let id = Domains::run_id_of(run_id, d);
        assert!(leftovers(&id).is_empty(), "domain {d} of run {run_id} left {:?}", leftovers(&id));
    }
}

/// Runs `s` split as `domains` and checks it gives the inproc trial byte for byte, with
/// no death, every gateway reporting and none lost, beacons and windows received as sent
/// (some windows among them), and nothing left behind.
fn assert_same_split(s: &Scenario, seed: u64, domains: Domains) -> RunReport {
    let k = domains.count;
    let opts = IpcOptions { domains: Some(domains.clone()), ..ipc_options() };
    let ipc = run_trial(s, seed, &RunOptions::ipc(opts)).expect("split ipc trial runs");
    let c = ipc.communication.as_ref().expect("ipc results carry a communication section");
    assert!(c.deaths.is_empty() && !c.interrupted, "{:?}", c.deaths);
    assert_no_leftovers(&c.run_id, k);
    assert_eq!(c.gateways.len(), k as usize, "{:?}", c.gateways);
    for d in 0..k {
        let g = gateway(c, d);
        assert!(!g.lost, "gateway {d} lost its peer: {g:?}");
        assert_eq!(g.robots as usize, domains.robots_in(d).len());
    }
    let inproc = trial(s, seed);
    assert!(ipc.results == inproc, "split ipc and inproc differ for {:?} over {domains:?}", s.trial);
    assert_eq!(ipc.results.to_json(), inproc.to_json());
    assert_crossings(s, &domains, &ipc);
    ipc
}

/// What crossed the gateways of a run with no death: every observation of a robot outside
/// domain 0 once per tick, every command (the hello too) once, one stop request per
/// remote robot, each kind in frames of one size; every beacon and window received as
/// sent, summed over the domains, and windows among them once the detector published.
fn assert_crossings(s: &Scenario, domains: &Domains, r: &RunReport) {
    let c = r.communication.as_ref().unwrap();
    let (t, n) = (r.results.ticks, s.trial.robots as u64);
    assert_eq!(t, s.ticks());
    let n0 = domains.robots_in(0).len() as u64;
    let size = swarm_bridge::wire::frame_sizes();
    let g0 = gateway(c, 0);
    assert_eq!(load(g0, true, "observation"), (t * (n - n0), t * (n - n0) * size[0]), "{g0:?}");
    assert_eq!(load(g0, true, "stop"), (n - n0, (n - n0) * size[4]), "{g0:?}");
    assert_eq!(load(g0, true, "command").0, 0, "the world's gateway sends no command: {g0:?}");
    assert_eq!(load(g0, false, "command"), ((t + 1) * (n - n0), (t + 1) * (n - n0) * size[1]));
    for d in 1..domains.count {
        let g = gateway(c, d);
        let nd = domains.robots_in(d).len() as u64;
        assert_eq!(load(g, true, "command"), ((t + 1) * nd, (t + 1) * nd * size[1]), "{g:?}");
        assert_eq!(load(g, false, "observation"), (t * nd, t * nd * size[0]), "{g:?}");
        assert_eq!(load(g, false, "stop"), (nd, nd * size[4]), "{g:?}");
        assert_eq!(load(g, true, "observation").0 + load(g, true, "stop").0, 0, "{g:?}");
    }
    for kind in ["beacon", "window"] {
        let (sent, received) = totals(&c.gateways, kind);
        assert_eq!(sent, received, "{kind} frames sent and received over all gateways: {:?}", c.gateways);
    }
    let rounds = swarm_studies::scale::model::window_ticks(s).into_iter().filter(|&w| w + 1 < t).count();
    assert!(rounds > 0, "the run is too short for a window round");
    let (windows, _) = totals(&c.gateways, "window");
    assert!(windows.0 > 0, "windows crossed the domains: {:?}", c.gateways);
    let (beacons, _) = totals(&c.gateways, "beacon");
    assert!(beacons.0 > 0, "beacons crossed the domains: {:?}", c.gateways);
}

/// A degrading swarm (every coefficient) with the AAPD detector on.
fn degrading(n: u32, alg: Algorithm, arena: ArenaKind, exchange: Exchange, duration_s: f64) -> Scenario {
    let mut s = scenario(n, alg, arena, FaultModel::All { p_min: 0.05, p_max: 0.15 });
    s.detector.kind = DetectorKind::Aapd;
    s.trial.duration_s = duration_s;
    s.communication.exchange = exchange;
    if exchange == Exchange::Local {
        s.communication.range_m = 3.0;
    }
    s
}

#[test]
fn gpf_over_two_domains_equals_inproc_under_global_and_local_exchange() {
    let s = degrading(10, Algorithm::Gpf, ArenaKind::Open, Exchange::Global, 90.0);
    assert_same_split(&s, 51, Domains::round_robin(10, 2));
    // uneven ranges, as `--domain-of 0-7,8-11` gives
    let s = degrading(12, Algorithm::Gpf, ArenaKind::Open, Exchange::Local, 90.0);
    let r = assert_same_split(&s, 52, Domains::from_ranges(12, &[(0, 7), (8, 11)]).unwrap());
    let f = swarm_orchestrator::inproc::run(&s, 52).unwrap().figures();
    assert_eq!(
        r.communication.unwrap().delivered,
        f.delivered,
        "every message reached whom it reached inproc"
    );
}

#[test]
fn lpf_in_the_constrained_arena_over_three_and_two_domains_equals_inproc() {
    let s = degrading(15, Algorithm::Lpf, ArenaKind::Constrained, Exchange::Global, 90.0);
    let r = assert_same_split(&s, 53, Domains::round_robin(15, 3));
    assert!(r.results.robots.iter().any(|x| x.energy_used > 0.0));
    // domain 0 holds only the world and two agents
    let s = degrading(14, Algorithm::Lpf, ArenaKind::Constrained, Exchange::Local, 90.0);
    let r = assert_same_split(&s, 54, Domains::from_ranges(14, &[(0, 1), (2, 13)]).unwrap());
    let f = swarm_orchestrator::inproc::run(&s, 54).unwrap().figures();
    assert_eq!(r.communication.unwrap().delivered, f.delivered);
}

/// Starts `swarm run` over 6 robots in 2 domains, paced to 60x real time (about 4 s of
/// wall time), writing its results to `out`.
fn start(out: &std::path::Path, extra: &[&str]) -> Child {
    Command::new(swarm_bin())
        .args(["run", "--robots", "6", "--domains", "2", "--duration", "240", "--max-speed", "60"])
        .args(["--out", out.to_str().unwrap()])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The processes of a running split run: the world's pid, the gateways' by domain, the
/// agents' by robot.
struct Procs {
    world: u32,
    gateways: Vec<u32>,
    agents: Vec<u32>,
}

impl Procs {
    fn all(&self) -> Vec<u32> {
        let mut v = vec![self.world];
        v.extend(&self.gateways);
        v.extend(&self.agents);
        v
    }
}

/// The pids of `child`'s children run with argument `arg`, by the argument after it.
fn kids_with(kids: &[(u32, Vec<String>)], arg: &str) -> Vec<u32> {
    let mut v: Vec<(u32, u32)> = kids
        .iter()
        .filter_map(|(p, c)| {
            let at = c.iter().position(|a| a == arg)?;
            Some((c.get(at + 1)?.parse().ok()?, *p))
        })
        .collect();
    v.sort();
    v.into_iter().map(|x| x.1).collect()
}

/// Waits until the world, both gateways and the six agents of the run exist, then lets
/// it run a second.
fn running(child: &Child) -> Procs {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let kids = children_of(child.id());
        let world = kids.iter().find(|(_, c)| c.iter().any(|a| a == "__world")).map(|k| k.0);
        let gateways = kids_with(&kids, "__gateway");
        let agents = kids_with(&kids, "__agent");
        if let (Some(world), 2, 6) = (world, gateways.len(), agents.len()) {
            std::thread::sleep(Duration::from_millis(1000));
            return Procs { world, gateways, agents };
        }
        assert!(Instant::now() < deadline, "the run did not start: {kids:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn signal(pid: u32, sig: libc::c_int) {
    // SAFETY: a plain syscall, to a process of this test's own run.
    assert_eq!(unsafe { libc::kill(pid as libc::pid_t, sig) }, 0);
}

/// Waits for `child` (its output read meanwhile) at most [`GUARD`], killing what is left
/// of the run on a hang: (exit code, stdout, stderr).
fn finish(mut child: Child, procs: &Procs) -> (Option<i32>, String, String) {
    finish_within(&mut child, GUARD, |child| {
        let _ = child.kill();
        let bin = swarm_bin().display().to_string();
        for p in procs.all() {
            // only a process of this binary (a pid is not reused within a test)
            let cmd = std::fs::read_to_string(format!("/proc/{p}/cmdline")).unwrap_or_default();
            if cmd.starts_with(&bin) {
                // SAFETY: a plain syscall, to a process of this test's own run.
                unsafe { libc::kill(p as libc::pid_t, libc::SIGKILL) };
            }
        }
        let _ = child.wait();
    })
}

/// Nothing of either domain of run `run_id` is left, and none of `pids` is alive.
fn assert_clean(run_id: &str, pids: &[u32]) {
    let deadline = Instant::now() + Duration::from_secs(5);
    while pids.iter().any(|p| exists(*p)) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_no_leftovers(run_id, 2);
    let alive: Vec<u32> = pids.iter().copied().filter(|p| exists(*p)).collect();
    assert!(alive.is_empty(), "processes {alive:?} of run {run_id} are still there");
}

/// Kills the gateway of `domain` of a running 2-domain run of 6 robots, and checks the
/// run completes with the robots of domain 1 lost and the others alive.
fn killed_gateway_loses_domain_one(domain: usize, name: &str) {
    let dir = scratch(name);
    let out = dir.join("r.json");
    let child = start(&out, &[]);
    let procs = running(&child);
    signal(procs.gateways[domain], libc::SIGKILL);
    let (code, stdout, stderr) = finish(child, &procs);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let r = read_report(&out);
    assert_eq!(r.results.ticks, TICKS, "the run completed");
    let c = r.communication.as_ref().unwrap();
    let mut lost: Vec<u32> = c.deaths.iter().map(|d| d.robot).collect();
    lost.sort();
    assert_eq!(lost, vec![1, 3, 5], "{:?}", c.deaths);
    for d in &c.deaths {
        assert_eq!(d.cause, "domain lost", "{:?}", c.deaths);
        assert!(d.tick > 0 && d.tick < TICKS, "{:?}", c.deaths);
    }
    // the gateway that survived reports its domain's peer as lost; the killed one nothing
    assert_eq!(c.gateways.len(), 1, "{:?}", c.gateways);
    let g = &c.gateways[0];
    assert!(g.domain as usize != domain && g.lost, "{g:?}");
    assert_clean(&c.run_id, &procs.all());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_killed_domain_gateway_loses_its_robots_and_the_run_completes() {
    killed_gateway_loses_domain_one(1, "dom-kill-1");
}

#[test]
fn a_killed_world_gateway_loses_the_other_domains_robots_and_the_run_completes() {
    killed_gateway_loses_domain_one(0, "dom-kill-0");
}

#[test]
fn ctrl_c_stops_every_domain_with_partial_results_and_leaves_nothing() {
    let dir = scratch("dom-int");
    let out = dir.join("r.json");
    let child = start(&out, &[]);
    let procs = running(&child);
    signal(child.id(), libc::SIGINT);
    let (code, stdout, stderr) = finish(child, &procs);
    assert_eq!(code, Some(130), "{stdout}{stderr}");
    let r = read_report(&out);
    let c = r.communication.as_ref().unwrap();
    assert!(c.interrupted, "{c:?}");
    assert!(r.results.ticks > 0 && r.results.ticks < TICKS, "{}", r.results.ticks);
    assert!(stdout.contains("the results are partial"), "{stdout}");
    assert!(c.deaths.iter().all(|d| d.cause != "domain lost"), "no domain was lost: {:?}", c.deaths);
    assert_clean(&c.run_id, &procs.all());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_hundred_agents_over_two_domains_all_take_part_and_give_the_inproc_trial() {
    let _alone = exclusive();
    let dir = scratch("dom-100");
    let (ipc, inproc) = (dir.join("ipc.json"), dir.join("inproc.json"));
    let args = ["run", "--robots", "100", "--arena-scale", "3.16", "--duration", "10", "--seed", "9"];
    let o = Command::new(swarm_bin())
        .args(args)
        .args(["--domains", "2", "--out", ipc.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let o = Command::new(swarm_bin())
        .args(args)
        .args(["--transport", "inproc", "--out", inproc.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (r, expected) = (read_report(&ipc), read_report(&inproc));
    let c = r.communication.as_ref().unwrap();
    assert!(c.deaths.is_empty() && !c.interrupted, "{:?}", c.deaths);
    assert_eq!(c.processes.iter().filter(|p| p.role.starts_with("agent")).count(), 100);
    assert_eq!(r.results.ticks, 60);
    let robots: Vec<u32> = (0..2).map(|d| gateway(c, d).robots).collect();
    assert_eq!(robots, vec![50, 50]);
    assert_eq!(load(gateway(c, 0), true, "observation").0, 60 * 50);
    assert_no_leftovers(&c.run_id, 2);
    assert!(r.results == expected.results, "100 robots over two domains differ from inproc");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_cli_splits_a_run_as_domain_of_says() {
    let dir = scratch("dom-of");
    let out = dir.join("r.json");
    let args = ["run", "--robots", "5", "--duration", "20", "--detector", "aapd", "--domain-of", "0-2,3-4"];
    let o = swarm(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let r = read_report(&out);
    let c = r.communication.as_ref().unwrap();
    assert!(c.deaths.is_empty(), "{:?}", c.deaths);
    let robots: Vec<u32> = (0..2).map(|d| gateway(c, d).robots).collect();
    assert_eq!(robots, vec![3, 2]);
    // robots 3 and 4 are the remote ones
    assert_eq!(load(gateway(c, 0), true, "observation").0, 2 * r.results.ticks);
    assert_no_leftovers(&c.run_id, 2);
    // the results name their scenario and seed: the same trial in one process
    assert_eq!(r.results, trial(&r.results.scenario, r.results.seed));
    std::fs::remove_dir_all(dir).unwrap();
}
