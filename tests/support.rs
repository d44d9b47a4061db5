//! Helpers shared by the whole-system tests.

use std::path::PathBuf;
use std::process::{Command, Output};

use swarm_orchestrator::{run_trial, RunOptions, RunReport, TrialResults};
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};
use swarm_protocol::Scenario;

/// The `swarm` binary Cargo built for these tests.
pub fn swarm_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_swarm"))
}

/// The repository's root folder.
pub fn repo_root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// Runs `swarm` with `args` and returns its output.
pub fn swarm(args: &[&str]) -> Output {
    Command::new(swarm_bin()).args(args).output().expect("the swarm binary runs")
}

/// A scratch directory of this test, emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default scenario with the few fields the tests vary.
pub fn scenario(robots: u32, algorithm: Algorithm, arena: ArenaKind, faults: FaultModel) -> Scenario {
    let mut s = Scenario::default();
    s.trial.robots = robots;
    s.trial.algorithm = algorithm;
    s.trial.arena = arena;
    s.degradation.faults = faults;
    s
}

/// Runs one in-process trial.
pub fn trial(s: &Scenario, seed: u64) -> TrialResults {
    run_trial(s, seed, &RunOptions::inproc()).expect("trial runs").results
}

/// The median of a pool of counts (as the paper pools every slot of every replicate).
pub fn pooled_median(pool: &[u32]) -> f64 {
    swarm_orchestrator::results::median(pool).expect("non-empty pool")
}

/// Runs one trial over the ipc transport (a generous agent timeout: the tests share
/// two cores, and an equivalence test must not lose an agent to a slow scheduler).
pub fn ipc_trial(s: &Scenario, seed: u64) -> RunReport {
    run_trial(s, seed, &RunOptions::ipc(ipc_options())).expect("ipc trial runs")
}

/// ipc options for tests: the `swarm` binary Cargo built, a generous agent timeout.
pub fn ipc_options() -> swarm_orchestrator::ipc::IpcOptions {
    swarm_orchestrator::ipc::IpcOptions {
        agent_timeout_ms: 60_000,
        exe: Some(swarm_bin()),
        ..Default::default()
    }
}

/// The run report `swarm run --out` wrote to `path`.
pub fn read_report(path: &std::path::Path) -> RunReport {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Files of the ipc run `run_id` still in /dev/shm or under its iceoryx2 root.
pub fn leftovers(run_id: &str) -> Vec<PathBuf> {
    swarm_orchestrator::ipc::services::leftovers(run_id)
}

/// The children of process `pid`: (pid, command line).
pub fn children_of(pid: u32) -> Vec<(u32, Vec<String>)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(child) = e.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else { continue };
        let Some(rest) = stat.rfind(')').map(|i| &stat[i + 2..]) else { continue };
        if rest.split_whitespace().nth(1).and_then(|p| p.parse::<u32>().ok()) == Some(pid) {
            let cmd = std::fs::read_to_string(e.path().join("cmdline")).unwrap_or_default();
            out.push((child, cmd.split('\0').filter(|s| !s.is_empty()).map(String::from).collect()));
        }
    }
    out
}

/// True while process `pid` exists (a zombie counts).
pub fn exists(pid: u32) -> bool {
    std::path::Path::new(&format!("/proc/{pid}")).exists()
}

/// Held by a test that starts hundreds of processes and by the tests that race a run's
/// start-up (stopping an agent before its hello): with a thousand agent processes on the
/// machine, reading /proc once takes longer than a small run's whole start.
pub fn exclusive() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// Waits for `child` at most `limit`, its output read meanwhile: (exit code, stdout,
/// stderr). On a hang `on_hang` runs (to kill what is left of the run) and the test
/// panics.
pub fn finish_within(
    child: &mut std::process::Child,
    limit: std::time::Duration,
    on_hang: impl FnOnce(&mut std::process::Child),
) -> (Option<i32>, String, String) {
    use std::io::Read;
    let read = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = r.read_to_string(&mut s);
            s
        })
    };
    let out = read(Box::new(child.stdout.take().unwrap()));
    let err = read(Box::new(child.stderr.take().unwrap()));
    let deadline = std::time::Instant::now() + limit;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if std::time::Instant::now() > deadline {
            on_hang(child);
            panic!("the run did not end within {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    (status.code(), out.join().unwrap(), err.join().unwrap())
}
