//! Trust and loud failure of the ipc transport, with the real binary: a run's files are
//! its user's alone (another user can open none of them), and a machine that cannot
//! hold a run (a tiny /dev/shm, a low descriptor limit, too little memory), an agent that
//! crashes or a Ctrl-C while the agents start never pass as results and leave nothing
//! behind.

use std::os::unix::fs::MetadataExt;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use swarm_orchestrator::ipc::names;

use crate::support::*;

/// `swarm run` of `robots` robots for 240 simulated seconds at 60x real time (about 4 s),
/// writing its results to `out`.
fn start(robots: u32, out: &std::path::Path) -> Child {
    Command::new(swarm_bin())
        .args(["run", "--robots", &robots.to_string(), "--duration", "240", "--max-speed", "60"])
        .args(["--out", out.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The pids of the run's world and of `agents` agents once that many exist.
fn wait_for(child: &mut Child, agents: usize) -> Vec<u32> {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            let _ = std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err);
            panic!("the run ended early ({status}): {err}");
        }
        let kids = children_of(child.id());
        let world = kids.iter().any(|(_, c)| c.iter().any(|a| a == "__world"));
        let found: Vec<u32> =
            kids.iter().filter(|(_, c)| c.iter().any(|a| a == "__agent")).map(|k| k.0).collect();
        if world && found.len() >= agents {
            return kids.iter().map(|k| k.0).collect();
        }
        assert!(Instant::now() < deadline, "the run did not start");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn agent_pid(child: &Child, robot: u32) -> u32 {
    let kids = children_of(child.id());
    kids.iter()
        .find(|(_, c)| c.len() >= 2 && c[c.len() - 2] == "__agent" && c[c.len() - 1] == robot.to_string())
        .unwrap()
        .0
}

fn signal(pid: u32, sig: libc::c_int) {
    // SAFETY: a plain syscall.
    assert_eq!(unsafe { libc::kill(pid as libc::pid_t, sig) }, 0);
}

/// Waits for the run's end, at most `bound` (a hang guard, not a timing assertion).
fn finish_within(mut child: Child, bound: Duration) -> (Option<i32>, String) {
    let deadline = Instant::now() + bound;
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the run did not end within {bound:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr))
}

/// Entries of orchestrator `pid`'s runs (ids `<pid hex>r...`) in /dev/shm or this
/// user's directory there.
fn files_of_orchestrator(pid: u32) -> Vec<PathBuf> {
    let prefix = format!("sw_{pid:x}r");
    let user = swarm_orchestrator::ipc::private::user_dir();
    [PathBuf::from("/dev/shm"), user]
        .iter()
        .flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten())
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .collect()
}

/// The id of orchestrator `pid`'s run, from its files.
fn run_id_of(pid: u32) -> String {
    let name = files_of_orchestrator(pid)[0].file_name().unwrap().to_string_lossy().into_owned();
    name["sw_".len()..].split('_').next().unwrap().to_string()
}

fn assert_gone(pids: &[u32], orchestrator: u32) {
    for p in pids {
        assert!(!exists(*p), "process {p} is still there");
    }
    assert!(files_of_orchestrator(orchestrator).is_empty(), "{:?}", files_of_orchestrator(orchestrator));
}

#[test]
fn every_file_of_a_run_is_its_users_alone_and_another_user_can_open_none() {
    let dir = scratch("trust-modes");
    let mut child = start(5, &dir.join("r.json"));
    let orchestrator = child.id();
    let pids = wait_for(&mut child, 5);
    std::thread::sleep(Duration::from_millis(1000)); // every port exists
    let run_id = run_id_of(child.id());
    let user = swarm_orchestrator::ipc::private::user_dir();
    let mut files = leftovers(&run_id);
    files.push(user.clone());
    let uid = unsafe { libc::geteuid() };
    let mut wrong = Vec::new();
    for f in &files {
        let Ok(m) = std::fs::symlink_metadata(f) else { continue }; // a port closed meanwhile
        let mode = m.mode() & 0o7777;
        let ok = if m.is_dir() { mode == 0o700 } else { mode == 0o600 || mode == 0o400 };
        if !ok || m.uid() != uid {
            wrong.push(format!("{} {mode:04o} uid {}", f.display(), m.uid()));
        }
    }
    assert!(wrong.is_empty(), "not owner-only: {wrong:#?}");
    // the root with the names of nodes and services is not in /dev/shm itself
    let in_shm = |f: &&PathBuf| f.parent() == Some(std::path::Path::new("/dev/shm")) && **f != user;
    assert!(files.iter().filter(in_shm).all(|f| f.is_file()), "{files:?}");
    // every robot's board and channel, and the world's doorbell, are among them
    let found: Vec<String> =
        files.iter().filter_map(|f| f.file_name()).map(|n| n.to_string_lossy().into()).collect();
    let prefix = swarm_orchestrator::ipc::names::run_prefix(&run_id);
    for r in 0..5 {
        for name in [names::peer_board(&prefix, r), names::channel(&prefix, r)] {
            assert!(found.contains(&name), "{name} not in {found:?}");
        }
    }
    assert!(found.contains(&names::world_bell(&prefix)), "{found:?}");

    // A second user (nobody) can neither list the run's directories nor open, read,
    // write or truncate any of its files.
    let script = r#"for f; do
        if [ -d "$f" ]; then ls "$f" >/dev/null 2>&1 && echo "LISTED $f"
        else
          (exec 3<"$f") 2>/dev/null && echo "READ $f"
          (exec 3>>"$f") 2>/dev/null && echo "WROTE $f"
        fi
    done; echo done"#;
    let o = Command::new("setpriv")
        .args(["--reuid=65534", "--regid=65534", "--clear-groups", "sh", "-c", script, "sh"])
        .args(&files)
        .output();
    match o {
        Ok(o) if o.status.success() => {
            let out = String::from_utf8_lossy(&o.stdout);
            assert_eq!(out.trim(), "done", "another user got in:\n{out}");
        }
        other => eprintln!("skipped the second user's part: setpriv failed: {other:?}"),
    }
    signal(child.id(), libc::SIGINT);
    let (code, text) = finish_within(child, Duration::from_secs(20));
    assert_eq!(code, Some(130), "{text}");
    assert_gone(&pids, orchestrator);
    assert!(leftovers(&run_id).is_empty(), "{:?}", leftovers(&run_id));
    std::fs::remove_dir_all(dir).unwrap();
}

/// Runs `swarm run --robots 20` in a mount namespace whose /dev/shm is a tmpfs of
/// `size`, optionally past the check before spawning; returns its exit status, its
/// stderr and what its /dev/shm held afterwards. `None` if a mount namespace cannot be
/// made here.
fn in_tiny_shm(size: &str, skip_check: bool) -> Option<(i32, String, String)> {
    let dir = scratch(&format!("trust-shm-{size}-{skip_check}"));
    let err = dir.join("err");
    let script = format!(
        "mount -t tmpfs -o size={size} tmpfs /dev/shm || exit 99
         {} \"$0\" run --robots 20 --duration 10 --quiet 2>\"$1\"
         echo \"rc=$?\"; find /dev/shm -mindepth 1 -not -name sw-u0",
        if skip_check { "SWARM_IPC_SKIP_PREFLIGHT=1" } else { "" }
    );
    let o =
        Command::new("unshare").args(["--mount", "sh", "-c", &script]).arg(swarm_bin()).arg(&err).output();
    let text = std::fs::read_to_string(&err).unwrap_or_default();
    std::fs::remove_dir_all(&dir).unwrap();
    let o = o.ok()?;
    if o.status.code() != Some(0) {
        eprintln!(
            "skipped: cannot mount a tmpfs in a mount namespace: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        return None;
    }
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let mut lines = out.lines();
    let rc = lines.next()?.strip_prefix("rc=")?.parse().ok()?;
    let last = text.lines().last().unwrap_or_default().to_string();
    Some((rc, last, lines.collect::<Vec<_>>().join("\n")))
}

#[test]
fn a_tiny_dev_shm_is_refused_up_front_and_a_run_out_of_it_fails_loudly() {
    // N = 20 touches about 0.4 MB of /dev/shm
    for size in ["256k", "128k"] {
        let Some((rc, err, left)) = in_tiny_shm(size, false) else { return };
        assert_eq!(rc, 2, "{size}: {err}");
        assert!(
            err.contains("shared memory exhausted") && err.contains("N = 20 needs about"),
            "{size}: {err}"
        );
        assert!(err.contains("`--transport inproc`"), "{size}: {err}");
        assert!(left.is_empty(), "{size}: left {left}");
        // past the check, the run runs out of shared memory: never an exit 0 with an
        // idle result, the cause named, nothing left
        let (rc, err, left) = in_tiny_shm(size, true).unwrap();
        assert!(rc != 0 && rc != 130, "{size}: exit {rc}: {err}");
        assert!(err.contains("shared memory"), "{size}: {err}");
        assert!(left.is_empty(), "{size}: left {left}");
    }
}

#[test]
fn a_descriptor_limit_too_low_for_n_is_refused_up_front_naming_both() {
    let o = Command::new("sh")
        .args([
            "-c",
            "ulimit -n 64 && exec \"$0\" run --robots 10 --duration 10",
            &swarm_bin().to_string_lossy(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("open-file limit too low: 64") && err.contains("N = 10"), "{err}");
    // 2 N + 64 descriptors: not even N = 1 fits in 64
    let need = swarm_orchestrator::ipc::preflight::descriptors_need(10);
    assert!(
        err.contains(&format!("ulimit -n {need}")) && err.contains("not even one robot fits over ipc"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn an_agent_killed_by_sigbus_fails_the_run_naming_the_signal() {
    let dir = scratch("trust-bus");
    let out = dir.join("r.json");
    let mut child = start(5, &out);
    let pids = wait_for(&mut child, 5);
    std::thread::sleep(Duration::from_millis(500));
    let orchestrator = child.id();
    // Rust's runtime catches the first SIGBUS (its stack-overflow handler), puts back the
    // default action and returns, which interrupts the agent's wait; the second kills it.
    let agent = agent_pid(&child, 2);
    signal(agent, libc::SIGBUS);
    std::thread::sleep(Duration::from_millis(100));
    // SAFETY: a plain syscall; the agent may have ended on the first one already.
    unsafe { libc::kill(agent as libc::pid_t, libc::SIGBUS) };
    let (code, text) = finish_within(child, Duration::from_secs(20));
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("error: agent of robot 2"), "{text}");
    // named as the signal, or (while the agents treat an interrupted wait as fatal) as the
    // agent's error exit the first one caused
    assert!(text.contains("SIGBUS") || text.contains("exited with status 1"), "{text}");
    assert!(!out.exists(), "a failed run wrote results");
    assert_gone(&pids, orchestrator);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ctrl_c_while_many_agents_start_stops_the_run_and_leaves_nothing() {
    let dir = scratch("trust-int");
    let out = dir.join("r.json");
    // N = 300 would take gigabytes had it run; the check up front is not what this tests
    let mut child = Command::new(swarm_bin())
        .args(["run", "--robots", "300", "--arena-scale", "2", "--duration", "10"])
        .args(["--out", out.to_str().unwrap()])
        .env(swarm_orchestrator::ipc::launcher::SKIP_PREFLIGHT_ENV, "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let orchestrator = child.id();
    let pids = wait_for(&mut child, 1);
    signal(orchestrator, libc::SIGINT);
    let (code, text) = finish_within(child, Duration::from_secs(20));
    assert_eq!(code, Some(130), "{text}");
    assert!(text.contains("interrupted"), "{text}");
    // no tick had run: there are no results to write
    assert!(!out.exists(), "results of a run that never started were written");
    assert_gone(&pids, orchestrator);
    std::fs::remove_dir_all(dir).unwrap();
}

/// A fresh memory cgroup (v1) below this process's own, limited to `bytes`; `None` where
/// none can be made (no memory controller mounted, or no right to make one).
fn memory_cgroup(name: &str, bytes: u64) -> Option<PathBuf> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = own.lines().find_map(|l| l.split_once(":memory:").map(|(_, p)| p.to_string()))?;
    let dir = PathBuf::from("/sys/fs/cgroup/memory").join(path.trim_start_matches('/')).join(name);
    let _ = std::fs::remove_dir(&dir);
    std::fs::create_dir(&dir).ok()?;
    let limited = std::fs::write(dir.join("memory.limit_in_bytes"), bytes.to_string()).is_ok();
    // without swap accounting there is no memsw file: the limit above is the whole limit
    let _ = std::fs::write(dir.join("memory.memsw.limit_in_bytes"), bytes.to_string());
    if !limited {
        let _ = std::fs::remove_dir(&dir);
        return None;
    }
    Some(dir)
}

#[test]
fn a_run_ended_by_the_out_of_memory_killer_fails_naming_it() {
    // N = 100 takes about 165 MB (agents, world and /dev/shm); the cgroup allows 120 MB,
    // and the check up front is skipped so that the run grows into the limit
    let Some(cg) = memory_cgroup(&format!("swarm-test-{}", std::process::id()), 120 << 20) else {
        eprintln!("skipped: cannot make a memory cgroup (v1) here");
        return;
    };
    let procs = cg.join("cgroup.procs");
    let o = Command::new("sh")
        .args(["-c", "echo $$ > \"$1\" && exec \"$0\" run --quiet --robots 100 --duration 30"])
        .env(swarm_orchestrator::ipc::launcher::SKIP_PREFLIGHT_ENV, "1")
        .arg(swarm_bin())
        .arg(&procs)
        .output()
        .unwrap();
    let removed = std::fs::remove_dir(&cg);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("out-of-memory killer") && err.contains("N = 100 needs more memory"), "{err}");
    let run_id = err.split("of run ").nth(1).and_then(|r| r.split_whitespace().next()).expect("a run id");
    assert!(leftovers(run_id).is_empty(), "{:?}", leftovers(run_id));
    removed.unwrap();
}

#[test]
fn a_run_too_large_for_its_memory_cgroup_is_refused_up_front_and_starts_no_process() {
    // N = 1000 takes gigabytes; the cgroup allows 256 MB
    let limit = 256u64 << 20;
    let Some(cg) = memory_cgroup(&format!("swarm-test-refuse-{}", std::process::id()), limit) else {
        eprintln!("skipped: cannot make a memory cgroup (v1) here");
        return;
    };
    let mut child = Command::new("sh")
        .args(["-c", "echo $$ > \"$1\" && exec \"$0\" run --robots 1000 --arena-scale 10 --duration 60"])
        .arg(swarm_bin())
        .arg(cg.join("cgroup.procs"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // every child the orchestrator (the shell, exec'd) starts while it runs
    let mut started = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(20); // a hang guard
    while child.try_wait().unwrap().is_none() && Instant::now() < deadline {
        started.extend(children_of(child.id()).into_iter().map(|(_, cmd)| cmd.join(" ")));
        std::thread::sleep(Duration::from_millis(1));
    }
    let orchestrator = child.id();
    let (code, err) = finish_within(child, Duration::from_secs(1));
    let peak: u64 =
        std::fs::read_to_string(cg.join("memory.max_usage_in_bytes")).unwrap().trim().parse().unwrap();
    let removed = std::fs::remove_dir(&cg);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: not enough memory: N = 1000 needs about"), "{err}");
    assert!(err.contains(&format!("the memory cgroup {} allows 268.4 MB", cg.display())), "{err}");
    assert!(err.contains("run fewer robots (at most about") && err.contains("`--transport inproc`"), "{err}");
    assert!(started.is_empty(), "processes were started: {started:?}");
    assert!(files_of_orchestrator(orchestrator).is_empty(), "{:?}", files_of_orchestrator(orchestrator));
    // the orchestrator alone: a world and agents would have filled the cgroup
    assert!(peak < limit / 2, "peak {peak} of {limit}");
    removed.unwrap();
}
