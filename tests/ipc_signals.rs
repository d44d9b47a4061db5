//! Stops, signals, odd pacing and failed starts with real processes and real signals:
//! a SIGSTOP and SIGCONT is no death, a paced world honours a stop and its orchestrator's
//! death at once, whatever the factor, and an agent that never starts fails the run
//! instead of passing as an idle robot. Every run must leave nothing behind.

use std::collections::BTreeMap;
use std::io::Write;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::time::{Duration, Instant};

use swarm_orchestrator::ipc::control::{read_frame, write_frame, Handoff, STOP_BYTE};
use swarm_orchestrator::ipc::figures::WorldReport;
use swarm_orchestrator::ipc::services::clean_up_run;

use crate::support::*;

/// A pace the CLI accepts whose first tick (1/6 s simulated) lasts 167 s: far past the
/// hang guards, so only a sliced pacing sleep can end it in time.
const SLOW: &str = "0.01";
/// The hang guard of a run told to stop: generous, the machine is shared.
const GUARD: Duration = Duration::from_secs(20);

/// Starts `swarm run` with `args`.
fn start(args: &[&str]) -> Child {
    Command::new(swarm_bin())
        .arg("run")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The world's pid (if it exists yet) and the agents' pids by robot, of the run whose
/// orchestrator is `pid`.
fn processes(pid: u32) -> (Option<u32>, BTreeMap<u32, u32>) {
    let kids = children_of(pid);
    let world = kids.iter().find(|(_, c)| c.iter().any(|a| a == "__world")).map(|k| k.0);
    let agents = kids
        .iter()
        .filter(|(_, c)| c.iter().any(|a| a == "__agent"))
        .map(|(p, c)| (c.last().unwrap().parse().unwrap(), *p))
        .collect();
    (world, agents)
}

fn signal(pid: u32, sig: libc::c_int) {
    // SAFETY: a plain syscall, to a process of this test's own run.
    unsafe { libc::kill(pid as libc::pid_t, sig) };
}

/// Polls `f` every millisecond until it holds; panics after `limit`.
fn wait_until(limit: Duration, what: &str, mut f: impl FnMut() -> bool) {
    let deadline = Instant::now() + limit;
    while !f() {
        assert!(Instant::now() < deadline, "timed out waiting until {what}");
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// True while process `pid` sleeps in `nanosleep`: a world in its pacing sleep (no
/// other wait of the tick loop sleeps). From the kernel's wait channel, or, where that
/// reads 0, the number of the system call it is in.
fn pacing(pid: u32) -> bool {
    let read = |f: &str| std::fs::read_to_string(format!("/proc/{pid}/{f}")).unwrap_or_default();
    let sleeps: &[&str] = if cfg!(target_arch = "aarch64") { &["101", "115"] } else { &["35", "230"] };
    read("wchan").contains("nanosleep") || sleeps.contains(&read("syscall").split(' ').next().unwrap_or(""))
}

/// The run id of the world `pid`, from the names of the run's files it holds open.
fn run_id_of(pid: u32) -> Option<String> {
    let shape = swarm_orchestrator::ipc::names::run_prefix("\u{1}");
    let (before, after) = shape.split_once('\u{1}').unwrap();
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd")).ok()?;
    fds.flatten().find_map(|fd| {
        let target = std::fs::read_link(fd.path()).ok()?.to_string_lossy().into_owned();
        let rest = &target[target.find(before)? + before.len()..];
        Some(rest[..rest.find(after)?].to_string())
    })
}

/// A run's processes, killed (if still there) and its files removed when dropped: a
/// failing test leaves nothing behind either. The orchestrator (or, handed off by the
/// test, the world and the agents) are `children`; the orchestrator's children `pids`.
struct Leash {
    children: Vec<Child>,
    pids: Vec<u32>,
    run_id: Option<String>,
}

impl Leash {
    fn of(child: Child) -> Self {
        Self { children: vec![child], pids: Vec::new(), run_id: None }
    }

    /// Notes the world's and the agents' pids, and the run id once the world holds the
    /// run's files.
    fn note(&mut self, world: Option<u32>, agents: &BTreeMap<u32, u32>) {
        for p in agents.values().copied().chain(world) {
            if !self.pids.contains(&p) {
                self.pids.push(p);
            }
        }
        if self.run_id.is_none() {
            self.run_id = world.and_then(run_id_of);
        }
    }

    /// True once every process of the run has exited (and the test's own are reaped).
    fn all_gone(&mut self) -> bool {
        self.children.iter_mut().all(|c| c.try_wait().unwrap().is_some())
            && self.pids.iter().all(|p| !exists(*p))
    }
}

impl Drop for Leash {
    fn drop(&mut self) {
        for c in &mut self.children {
            let _ = c.kill();
            let _ = c.wait();
        }
        let bin = swarm_bin().display().to_string();
        for p in &self.pids {
            // only a process of this binary (a pid is not reused within a test)
            if std::fs::read_to_string(format!("/proc/{p}/cmdline")).is_ok_and(|c| c.starts_with(&bin)) {
                signal(*p, libc::SIGKILL);
            }
        }
        if let Some(id) = &self.run_id {
            let deadline = Instant::now() + Duration::from_secs(5);
            while self.pids.iter().any(|p| exists(*p)) && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(10));
            }
            clean_up_run(id);
        }
    }
}

/// Waits for the orchestrator `child` at most `limit` (its output read meanwhile): (exit
/// code, stdout, stderr). A hang panics, and the leash then kills what is left.
fn finish(child: &mut Child, limit: Duration) -> (Option<i32>, String, String) {
    finish_within(child, limit, |_| {})
}

/// Nothing of run `run_id` is left, and none of `pids` is alive.
fn assert_clean(run_id: &str, pids: &[u32]) {
    let deadline = Instant::now() + Duration::from_secs(5);
    while pids.iter().any(|p| exists(*p)) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(leftovers(run_id).is_empty(), "run {run_id} left {:?}", leftovers(run_id));
    assert!(pids.iter().all(|p| !exists(*p)), "a process of run {run_id} is still there");
}

#[test]
fn brief_stops_of_agents_and_of_the_world_leave_the_trial_equal_to_inproc() {
    let dir = scratch("sig-stops");
    let (ipc, inproc) = (dir.join("ipc.json"), dir.join("inproc.json"));
    // 540 ticks paced at 8x: at least 11 s of wall time; the stops below take about 3.5
    let trial = ["--robots", "5", "--duration", "90", "--seed", "7"];
    // a generous timeout: this test is about interrupted waits, not about slow machines
    let paced = ["--max-speed", "8", "--agent-timeout-ms", "60000", "--out", ipc.to_str().unwrap()];
    let mut leash = Leash::of(start(&[&trial[..], &paced[..]].concat()));
    let orchestrator = leash.children[0].id();
    let (mut world, mut agents) = (None, BTreeMap::new());
    wait_until(GUARD, "the run is under way", || {
        (world, agents) = processes(orchestrator);
        agents.len() == 5 && world.is_some_and(pacing)
    });
    leash.note(world, &agents);
    let world = world.unwrap();
    let pause = |pid: u32, ms: u64| {
        signal(pid, libc::SIGSTOP);
        std::thread::sleep(Duration::from_millis(ms));
        signal(pid, libc::SIGCONT);
        std::thread::sleep(Duration::from_millis(100));
    };
    for (robot, ms) in [(1, 50), (2, 300), (3, 1000)] {
        pause(agents[&robot], ms);
    }
    pause(world, 300);
    for _ in 0..5 {
        pause(agents[&4], 50);
    }
    assert!(exists(world), "the stops landed before the run ended");
    let (code, stdout, stderr) = finish(&mut leash.children[0], Duration::from_secs(60));
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let ipc = read_report(&ipc);
    let c = ipc.communication.as_ref().unwrap();
    assert!(c.deaths.is_empty() && !c.interrupted, "{:?}", c.deaths);
    assert_clean(&c.run_id, &leash.pids);
    let o = swarm(
        &[&["run"], &trial[..], &["--transport", "inproc", "--out", inproc.to_str().unwrap()]].concat(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(ipc.results.to_json(), read_report(&inproc).results.to_json());
    std::fs::remove_dir_all(dir).unwrap();
}

/// Starts a run of `n` robots whose agents `stop` are stopped the moment they exist,
/// before they can say hello; `kill` is killed once the agent after it exists (the
/// orchestrator spawns them in order, so it has handed it its scenario by then).
fn start_with_stopped_agents(n: usize, stop: &[u32], kill: Option<u32>, extra: &[&str]) -> Leash {
    let _alone = exclusive();
    let robots = n.to_string();
    let mut leash = Leash::of(start(&[&["--robots", &robots, "--duration", "20"], extra].concat()));
    let orchestrator = leash.children[0].id();
    let mut stopped = Vec::new();
    let mut killed = kill.is_none();
    wait_until(GUARD, "every process of the run exists", || {
        let (world, agents) = processes(orchestrator);
        for (robot, pid) in &agents {
            if stop.contains(robot) && !stopped.contains(robot) {
                signal(*pid, libc::SIGSTOP);
                stopped.push(*robot);
            }
        }
        if let Some(k) = kill.filter(|k| !killed && agents.contains_key(&(k + 1))) {
            signal(agents[&k], libc::SIGKILL);
            killed = true;
        }
        leash.note(world, &agents);
        // pids noted: every agent has been seen (a killed one is soon reaped)
        killed && leash.pids.len() == n + 1 && leash.run_id.is_some()
    });
    leash
}

#[test]
fn an_agent_that_never_says_hello_fails_the_run_naming_it() {
    // An agent starts in milliseconds: on a busy machine this test may stop it only
    // after its first ticks, and the run then ends well, robot 3 timed out. Such a try
    // did not test what this test is for, so it tries again (the run's files are gone
    // either way).
    let (_leash, code, stdout, stderr) = (0..3)
        .map(|_| {
            let mut leash = start_with_stopped_agents(5, &[3], None, &[]);
            let (code, stdout, stderr) = finish(&mut leash.children[0], Duration::from_secs(60));
            assert_clean(leash.run_id.as_ref().unwrap(), &leash.pids);
            (leash, code, stdout, stderr)
        })
        .find(|(_, code, _, _)| *code != Some(0))
        .expect("in three tries the agent was never stopped before its first ticks");
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    // (if this test was too slow to stop it before its hello, it fails at tick 0)
    assert!(stderr.contains("1 of 5 agents") && stderr.contains("robot 3;"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn an_agent_killed_before_its_first_command_fails_the_run_naming_it() {
    let mut leash = start_with_stopped_agents(5, &[0], Some(0), &[]);
    let (code, stdout, stderr) = finish(&mut leash.children[0], Duration::from_secs(60));
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    // killed before its node existed (it never said hello) or after (it died before)
    assert!(stderr.contains("1 of 5 agents") && stderr.contains("robot 0;"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_clean(leash.run_id.as_ref().unwrap(), &leash.pids);
}

#[test]
fn ctrl_c_during_the_start_lists_every_agent_that_did_not_start() {
    // Every agent is stopped the moment this test sees it, before its hello: on a fast
    // machine an agent can say hello first, and is then rightly not listed. Each attempt
    // must name only agents of the run, and one of a few must have stopped all four.
    let mut seen = Vec::new();
    for attempt in 0..4 {
        let listed = interrupt_a_start_of_stopped_agents(attempt);
        if listed == "4 of 4 agents had not started: robots 0, 1, 2, 3" {
            return;
        }
        seen.push(listed);
    }
    panic!("no start of four stopped agents was listed whole: {seen:?}");
}

/// Starts a run of four agents, each stopped as soon as it exists (one killed), sends
/// the orchestrator SIGINT, checks what an interrupted start must do (exit 130, no
/// results, nothing written, nothing left behind, a list of the agents that had not
/// started, none of them twice) and returns that list, as the error names it.
fn interrupt_a_start_of_stopped_agents(attempt: u32) -> String {
    let dir = scratch(&format!("sig-start-int-{attempt}"));
    let out = dir.join("r.json");
    let mut leash = start_with_stopped_agents(4, &[0, 1, 2, 3], Some(1), &["--out", out.to_str().unwrap()]);
    signal(leash.children[0].id(), libc::SIGINT);
    let (code, stdout, stderr) = finish(&mut leash.children[0], GUARD);
    let wrote = out.exists();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(code, Some(130), "{stdout}{stderr}");
    assert!(stderr.contains("no results"), "{stderr}");
    assert!(!wrote, "a run without a tick wrote {}", out.display());
    assert_clean(leash.run_id.as_ref().unwrap(), &leash.pids);
    let at = stderr.find(" of 4 agents had not started: robots ").expect("the agents that had not started");
    let listed = stderr[at - 1..].split(')').next().unwrap().to_string();
    let robots: Vec<&str> = listed.rsplit("robots ").next().unwrap().split(", ").collect();
    let mut distinct = robots.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert!(robots.iter().all(|r| ["0", "1", "2", "3"].contains(r)), "{stderr}");
    assert_eq!(
        (distinct.len(), listed[..1].parse::<usize>().ok()),
        (robots.len(), Some(robots.len())),
        "{stderr}"
    );
    listed
}

/// Starts a run of three robots paced at [`SLOW`] and waits until the world sleeps off
/// its first tick.
fn start_slow(extra: &[&str]) -> Leash {
    let mut leash =
        Leash::of(start(&[&["--robots", "3", "--duration", "60", "--max-speed", SLOW], extra].concat()));
    let orchestrator = leash.children[0].id();
    wait_until(GUARD, "the world paces its first tick", || {
        let (world, agents) = processes(orchestrator);
        leash.note(world, &agents);
        agents.len() == 3 && leash.run_id.is_some() && world.is_some_and(pacing)
    });
    leash
}

#[test]
fn ctrl_c_ends_a_slowly_paced_run_at_once_with_partial_results() {
    let dir = scratch("sig-slow-int");
    let out = dir.join("r.json");
    let mut leash = start_slow(&["--out", out.to_str().unwrap()]);
    signal(leash.children[0].id(), libc::SIGINT);
    let (code, stdout, stderr) = finish(&mut leash.children[0], GUARD);
    assert_eq!(code, Some(130), "{stdout}{stderr}");
    let r = read_report(&out);
    let c = r.communication.as_ref().unwrap();
    assert!(c.interrupted && r.results.ticks == 1 && c.deaths.is_empty(), "{c:?}");
    assert_clean(&c.run_id, &leash.pids);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_killed_orchestrator_of_a_slowly_paced_run_leaves_nothing_behind() {
    let mut leash = start_slow(&[]);
    let run_id = leash.run_id.clone().unwrap();
    signal(leash.children[0].id(), libc::SIGKILL);
    // the world and the agents read end of file on their stdin; the world cleans up once
    // the agents have gone
    wait_until(GUARD, "the world and the agents exited and cleaned up", || {
        leash.all_gone() && leftovers(&run_id).is_empty()
    });
}

/// A run the test hands off itself, as the orchestrator would: the world and `n` agents
/// (its children), with a pacing factor the CLI need not accept; the children's stdins.
fn hand_off(n: u32, max_speed: f64) -> (Leash, Vec<ChildStdin>) {
    let mut s = swarm_protocol::Scenario::default();
    s.trial.robots = n;
    s.trial.duration_s = 60.0;
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().subsec_nanos();
    let run_id = format!("{:x}h{nanos:08x}", std::process::id());
    let mut h = Handoff::new(&run_id, 1, &s, 60_000);
    h.max_speed = max_speed;
    let mut leash = Leash { children: Vec::new(), pids: Vec::new(), run_id: Some(run_id) };
    let mut stdins = Vec::new();
    let roles = std::iter::once(vec!["__world".to_string()])
        .chain((0..n).map(|r| vec!["__agent".to_string(), r.to_string()]));
    for args in roles {
        let mut c = Command::new(swarm_bin())
            .args(&args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdin = c.stdin.take().unwrap();
        write_frame(&mut stdin, &h).unwrap();
        stdins.push(stdin);
        leash.children.push(c);
    }
    (leash, stdins)
}

#[test]
fn any_pacing_factor_neither_panics_nor_outlasts_a_stop_or_an_orchestrator_gone() {
    // 1e-300: a tick period past `Duration`'s range (it made the world panic); asked to
    // stop, the world ends its first tick's sleep and reports partial results
    // A world still opening its services sleeps between tries as a paced one does: a
    // stop sent then ends the run before the agents' hellos. That start is tried again
    // (the Leash dropped kills and cleans it up), up to four times.
    let (mut leash, stdins, report) = (1..=4)
        .find_map(|attempt| {
            let (mut leash, mut stdins) = hand_off(3, 1e-300);
            let world = leash.children[0].id();
            wait_until(GUARD, "the world paces (or has exited)", || {
                pacing(world) || leash.children[0].try_wait().unwrap().is_some()
            });
            let _ = stdins[0].write_all(&[STOP_BYTE]).and_then(|_| stdins[0].flush());
            let report: WorldReport =
                read_frame(leash.children[0].stdout.as_mut().unwrap()).expect("the world reports");
            let too_early =
                report.deaths.len() == 3 && report.deaths.iter().all(|d| d.cause == "never started");
            (!too_early || attempt == 4).then_some((leash, stdins, report))
        })
        .unwrap();
    assert!(report.interrupted && report.ticks == 1 && report.deaths.is_empty(), "{:?}", report.deaths);
    // the world asked the agents to exit: they all do, on their own
    wait_until(GUARD, "every process exited", || leash.all_gone());
    assert!(leash.children.iter_mut().all(|c| c.wait().unwrap().success()));
    drop(stdins);
    assert!(clean_up_run(leash.run_id.as_ref().unwrap()).is_empty());

    // 1e-20: a period of 500 years; with its orchestrator gone (end of file on every
    // stdin), the world ends its sleep, the agents exit, and the world cleans up
    let (mut leash, stdins) = hand_off(3, 1e-20);
    let world = leash.children[0].id();
    wait_until(GUARD, "the world paces", || pacing(world));
    drop(stdins);
    let run_id = leash.run_id.clone().unwrap();
    wait_until(GUARD, "the world and the agents exited and cleaned up", || {
        leash.all_gone() && leftovers(&run_id).is_empty()
    });
}
