//! Supervision with real processes and real signals: a killed agent, a stopped agent,
//! a killed world, Ctrl-C. Each run must end as described and leave nothing behind.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::*;

/// Ticks of a supervised run: 240 simulated seconds.
const TICKS: u64 = 1440;

/// Starts `swarm run` (5 robots, paced to 60x real time so the run lasts ~4 s of wall
/// time) writing its results to `out`.
fn start(out: &std::path::Path, extra: &[&str]) -> Child {
    Command::new(swarm_bin())
        .args([
            "run",
            "--robots",
            "5",
            "--duration",
            "240",
            "--max-speed",
            "60",
            "--out",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the run's world and all five agents exist and it has run a while (start-up
/// takes well under a second even on a loaded machine);
/// returns the world's pid and the agents' pids by robot.
fn running(child: &Child) -> (u32, Vec<u32>) {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let kids = children_of(child.id());
        let world = kids.iter().find(|(_, c)| c.iter().any(|a| a == "__world")).map(|k| k.0);
        let mut agents: Vec<(u32, u32)> = kids
            .iter()
            .filter(|(_, c)| c.iter().any(|a| a == "__agent"))
            .map(|(p, c)| (c.last().unwrap().parse().unwrap(), *p))
            .collect();
        agents.sort();
        if let (Some(w), 5) = (world, agents.len()) {
            std::thread::sleep(Duration::from_millis(1000));
            return (w, agents.into_iter().map(|a| a.1).collect());
        }
        assert!(Instant::now() < deadline, "the run did not start");
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn signal(pid: u32, sig: libc::c_int) {
    // SAFETY: a plain syscall.
    assert_eq!(unsafe { libc::kill(pid as libc::pid_t, sig) }, 0);
}

fn finish(child: Child) -> (Option<i32>, String, String) {
    let o = child.wait_with_output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

fn results(out: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out).unwrap()).unwrap()
}

fn assert_clean(run_id: &str, pids: &[u32]) {
    assert!(leftovers(run_id).is_empty(), "run {run_id} left {:?}", leftovers(run_id));
    for p in pids {
        assert!(!exists(*p), "process {p} of run {run_id} is still there");
    }
}

#[test]
fn a_killed_agent_is_found_dead_not_timed_out_and_the_run_completes() {
    let dir = scratch("sup-kill");
    let out = dir.join("r.json");
    let child = start(&out, &[]);
    let (world, agents) = running(&child);
    signal(agents[2], libc::SIGKILL);
    let (code, stdout, stderr) = finish(child);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let v = results(&out);
    let c = &v["communication"];
    assert_eq!(v["ticks"], TICKS, "the run completed");
    let deaths = c["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 1, "{deaths:?}");
    assert_eq!(deaths[0]["robot"], 2);
    assert_eq!(deaths[0]["cause"], "exited");
    let tick = deaths[0]["tick"].as_u64().unwrap();
    assert!(tick > 0 && tick < TICKS);
    // `exited`, not `timeout`: the node sweep found it dead before the agent timeout ran
    // out (how long that took is wall time, which a loaded machine stretches: not tested)
    // the robot stood still from then on: a missing command every tick
    assert!(v["rejected_messages"]["missing"].as_u64().unwrap() >= TICKS - tick);
    assert!(stdout.contains("agent of robot 2 exited at tick"), "{stdout}");
    let mut pids = agents.clone();
    pids.push(world);
    assert_clean(c["run_id"].as_str().unwrap(), &pids);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_stopped_agent_is_dead_after_the_timeout_and_the_run_completes() {
    let dir = scratch("sup-stop");
    let out = dir.join("r.json");
    let child = start(&out, &["--agent-timeout-ms", "1000"]);
    let (world, agents) = running(&child);
    signal(agents[3], libc::SIGSTOP);
    let (code, stdout, stderr) = finish(child);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let v = results(&out);
    let c = &v["communication"];
    assert_eq!(v["ticks"], TICKS);
    let deaths = c["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 1, "{deaths:?}");
    assert_eq!(deaths[0]["robot"], 3);
    assert_eq!(deaths[0]["cause"], "timeout");
    let max = c["tick_latency"]["max_us"].as_f64().unwrap();
    assert!((1e6..3e6).contains(&max), "the stalled tick took {max} us");
    let mut pids = agents.clone();
    pids.push(world);
    assert_clean(c["run_id"].as_str().unwrap(), &pids);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_killed_world_stops_every_agent_and_the_run_fails_clearly() {
    let dir = scratch("sup-world");
    let out = dir.join("r.json");
    let child = start(&out, &[]);
    let (world, agents) = running(&child);
    signal(world, libc::SIGKILL);
    let (code, stdout, stderr) = finish(child);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stderr.contains("the world process of run") && stderr.contains("killed by signal 9"), "{stderr}");
    let run_id = stderr.split("of run ").nth(1).unwrap().split_whitespace().next().unwrap();
    assert!(!out.exists());
    let mut pids = agents.clone();
    pids.push(world);
    assert_clean(run_id, &pids);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ctrl_c_stops_gracefully_and_writes_partial_results() {
    let dir = scratch("sup-int");
    let out = dir.join("r.json");
    let child = start(&out, &[]);
    let (world, agents) = running(&child);
    signal(child.id(), libc::SIGINT);
    let (code, stdout, stderr) = finish(child);
    assert_eq!(code, Some(130), "{stdout}{stderr}");
    let v = results(&out);
    let c = &v["communication"];
    assert_eq!(c["interrupted"], true);
    let ticks = v["ticks"].as_u64().unwrap();
    assert!(ticks > 0 && ticks < TICKS, "{ticks}");
    assert!(stdout.contains("the results are partial"), "{stdout}");
    let mut pids = agents.clone();
    pids.push(world);
    assert_clean(c["run_id"].as_str().unwrap(), &pids);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_killed_orchestrator_leaves_nothing_behind() {
    let dir = scratch("sup-orch");
    let out = dir.join("r.json");
    let child = start(&out, &[]);
    let orchestrator = child.id();
    let (world, agents) = running(&child);
    signal(orchestrator, libc::SIGKILL);
    let _ = finish(child);
    // the world and the agents see end-of-file on their stdin; the world cleans up once
    // the agents have gone
    let prefix = format!("sw_{orchestrator:x}r");
    let mine = || -> Vec<String> {
        std::fs::read_dir("/dev/shm")
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(&prefix))
            .collect()
    };
    let deadline = Instant::now() + Duration::from_secs(10);
    while (exists(world) || agents.iter().any(|a| exists(*a)) || !mine().is_empty())
        && Instant::now() < deadline
    {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(mine().is_empty(), "{:?}", mine());
    assert!(!exists(world) && !agents.iter().any(|a| exists(*a)));
    std::fs::remove_dir_all(dir).unwrap();
}
