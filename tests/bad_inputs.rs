//! Every bad input refused: each line of `tests/data/bad_inputs.tsv` (its header says the
//! format) goes through the real `swarm` binary, several at once, each under a hang guard
//! and an address-space guard. Every case must exit 2 before any work starts, with a
//! message that names what is wrong (the line's expected text), no panic, no hang, and
//! nothing left behind (no file of its run in /dev/shm, no process: every case carries a
//! marker in its environment, which its children inherit).
//!
//! The test prints the counts the README quotes:
//! `cargo test --release -p swarm-cli --test system bad_inputs -- --nocapture`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::support::{repo_root, scratch, swarm_bin};

/// A case still running after this is a hang: it is killed, with its process group.
const HANG_GUARD: Duration = Duration::from_secs(20);
/// Cases run at once (most exit in milliseconds, at parse time).
const WORKERS: usize = 4;
/// Address space of a case: one that allocates without bound (reading /dev/zero) fails
/// here instead of taking the machine's memory.
const MEMORY_GUARD: u64 = 2 << 30;

/// One line of the corpus.
struct Case {
    line: usize,
    expect: Vec<String>,
    args: Vec<String>,
    bodies: [String; 2],
}

/// What one case did.
struct Ran {
    pid: u32,
    code: Option<i32>,
    signal: Option<i32>,
    hung: bool,
    stderr: String,
    args: Vec<String>,
}

/// The environment variable that marks the processes of a case: `<test pid>:<line>`.
const MARKER: &str = "SWARM_BAD_INPUT";

/// The processes whose environment holds `MARKER=<prefix>...`, but not this one.
fn marked(prefix: &str) -> Vec<u32> {
    let needle = format!("{MARKER}={prefix}");
    let me = std::process::id();
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(env) = std::fs::read(e.path().join("environ")) else { continue };
        if pid != me && env.split(|b| *b == 0).any(|v| v.starts_with(needle.as_bytes())) {
            out.push(pid);
        }
    }
    out
}

fn kill(pid: u32) {
    // SAFETY: a plain syscall; `pid` is a process this test started (it carries its marker).
    unsafe { libc::kill(pid as i32, libc::SIGKILL) };
}

fn corpus() -> Vec<Case> {
    let path = repo_root().join("tests/data/bad_inputs.tsv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut cases = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split('\t').collect();
        let col = |k: usize| cols.get(k).copied().unwrap_or("");
        cases.push(Case {
            line: i + 1,
            expect: col(0).split("&&").map(str::to_owned).collect(),
            args: split_args(col(1)),
            bodies: [unescape(col(2)), unescape(col(3))],
        });
    }
    cases
}

/// Splits on spaces; `'...'` is one argument, possibly empty or with spaces.
fn split_args(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = s.trim_start();
    while !rest.is_empty() {
        let (arg, next) = match rest.strip_prefix('\'') {
            Some(q) => {
                let end = q.find('\'').expect("a closing quote");
                (&q[..end], &q[end + 1..])
            }
            None => rest.split_at(rest.find(' ').unwrap_or(rest.len())),
        };
        out.push(arg.to_owned());
        rest = next.trim_start();
    }
    out
}

/// `\n`, `\t` and `\\` in a body.
fn unescape(s: &str) -> String {
    let mut out = String::new();
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        match (c, c == '\\') {
            (_, true) => match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some(o) => out.push(o),
                None => out.push('\\'),
            },
            (c, false) => out.push(c),
        }
    }
    out
}

/// The shared fixtures, by placeholder.
struct Fixtures(Vec<(&'static str, PathBuf)>);

impl Fixtures {
    fn make(dir: &Path) -> Self {
        let fx = dir.join("fixtures");
        std::fs::create_dir_all(fx.join("dir")).unwrap();
        let fifo = std::ffi::CString::new(fx.join("fifo").to_str().unwrap()).unwrap();
        // SAFETY: a plain syscall on a valid C string.
        assert_eq!(unsafe { libc::mkfifo(fifo.as_ptr(), 0o600) }, 0, "mkfifo");
        std::fs::write(fx.join("empty"), "").unwrap();
        std::fs::write(fx.join("binary"), [0xff, 0xfe, 0x00, 0x80]).unwrap();
        std::fs::write(fx.join("garbage"), "this is no scenario, no repertoire and no recording\n").unwrap();
        let line = "# a comment line, so the file is valid TOML however long it is\n";
        let limit = swarm_protocol::Scenario::MAX_TOML_BYTES as usize;
        let mut big = line.repeat(limit / line.len() + 1);
        big.truncate(limit);
        big.push('\n');
        std::fs::write(fx.join("big.toml"), big).unwrap();
        // Sparse: the size is what is refused, and nothing is written.
        let sparse =
            |name: &str, len: u64| std::fs::File::create(fx.join(name)).unwrap().set_len(len).unwrap();
        sparse("big-y.json", swarm_agent::detector::learned::MAX_FILE_BYTES + 1);
        sparse("big.mcap", swarm_viz::record::reader::MAX_RECORDING_BYTES + 1);
        std::os::unix::fs::symlink(fx.join("nothing"), fx.join("dangling")).unwrap();
        std::os::unix::fs::symlink(fx.join("loop"), fx.join("loop")).unwrap();
        Fixtures(vec![
            ("@DIR", fx.join("dir")),
            ("@FIFO", fx.join("fifo")),
            ("@MISSING", fx.join("missing.toml")),
            ("@EMPTY", fx.join("empty")),
            ("@BIGTEXT", fx.join("big.toml")),
            ("@BIGY", fx.join("big-y.json")),
            ("@BIGREC", fx.join("big.mcap")),
            ("@BINARY", fx.join("binary")),
            ("@GARBAGE", fx.join("garbage")),
            ("@DANGLING", fx.join("dangling")),
            ("@LOOP", fx.join("loop")),
        ])
    }

    /// `s` with every placeholder replaced (`@FILE2` before its prefix `@FILE`).
    fn subst(&self, s: &str, case_dir: &Path) -> String {
        let mut s = s.replace("@FILE2", case_dir.join("file2").to_str().unwrap());
        s = s.replace("@FILE", case_dir.join("config.toml").to_str().unwrap());
        for (name, path) in &self.0 {
            s = s.replace(name, path.to_str().unwrap());
        }
        s
    }
}

/// The `swarm` binary Cargo built, or the one `SWARM_UNDER_TEST` names (to count how
/// another build, such as one from before a fix, fares on the corpus).
fn binary() -> PathBuf {
    std::env::var_os("SWARM_UNDER_TEST").map_or_else(swarm_bin, PathBuf::from)
}

fn run_case(c: &Case, fx: &Fixtures, dir: &Path) -> Ran {
    use std::os::unix::process::CommandExt;
    let case_dir = dir.join(format!("line-{}", c.line));
    std::fs::create_dir_all(&case_dir).unwrap();
    for (name, body) in [("config.toml", &c.bodies[0]), ("file2", &c.bodies[1])] {
        if !body.is_empty() {
            std::fs::write(case_dir.join(name), fx.subst(body, &case_dir)).unwrap();
        }
    }
    let args: Vec<String> = c.args.iter().map(|a| fx.subst(a, &case_dir)).collect();
    let err_path = case_dir.join("stderr");
    let mut cmd = Command::new(binary());
    cmd.args(&args)
        .env(MARKER, format!("{}:{}:", std::process::id(), c.line))
        .current_dir(&case_dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&err_path).unwrap());
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit { rlim_cur: MEMORY_GUARD, rlim_max: MEMORY_GUARD };
            libc::setrlimit(libc::RLIMIT_AS, &lim);
            Ok(())
        });
    }
    let mut child = cmd.spawn().expect("the swarm binary starts");
    let pid = child.id();
    let started = Instant::now();
    let mut hung = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if started.elapsed() > HANG_GUARD {
            hung = true;
            // The case and its children (which may have groups of their own).
            marked(&format!("{}:{}:", std::process::id(), c.line)).into_iter().for_each(kill);
            break child.wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    use std::os::unix::process::ExitStatusExt;
    let stderr = String::from_utf8_lossy(&std::fs::read(&err_path).unwrap()).into_owned();
    Ran { pid, code: status.code(), signal: status.signal(), hung, stderr, args }
}

/// Files of the runs of `pids` in /dev/shm or the iceoryx2 folder (a run id starts with
/// its orchestrator's pid in hex, see [`run_pid`]), also one folder down (a per-user
/// folder); other runs' folders are not entered.
fn leftovers(pids: &[u32]) -> Vec<PathBuf> {
    let pids: std::collections::HashSet<u32> = pids.iter().copied().collect();
    let mut found = Vec::new();
    let dirs = [PathBuf::from("/dev/shm"), swarm_orchestrator::ipc::services::iceoryx_dir()];
    for d in dirs {
        let mut stack = vec![(d, 0)];
        while let Some((dir, depth)) = stack.pop() {
            for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if run_pid(&name).is_some_and(|pid| pids.contains(&pid)) {
                    found.push(e.path());
                } else if depth < 1 && !name.starts_with("sw_") && e.file_type().is_ok_and(|t| t.is_dir()) {
                    stack.push((e.path(), depth + 1));
                }
            }
        }
    }
    found
}

/// The orchestrator pid in the name of a run's file: `sw_<pid hex>r<6 hex>_...` (see
/// `launcher::new_run_id`), or `sw_pp<pid hex>_...` for the ping-pong of `swarm bench-ipc`.
fn run_pid(name: &str) -> Option<u32> {
    let id = name.strip_prefix("sw_")?.split('_').next()?;
    let pid = match id.strip_prefix("pp") {
        Some(pid) => pid,
        None => {
            let (pid, clock) = id.split_once('r')?;
            (clock.len() == 6 && clock.bytes().all(|b| b.is_ascii_hexdigit())).then_some(pid)?
        }
    };
    u32::from_str_radix(pid, 16).ok()
}

#[test]
fn a_run_file_names_its_orchestrator() {
    assert_eq!(run_pid("sw_1113r1ecbb2_root"), Some(0x1113));
    assert_eq!(run_pid("sw_1113r1ecbb2_9204dd_node.0_10_0.global_mgmt"), Some(0x1113));
    assert_eq!(run_pid("sw_pp14fc_112437a1.dynamic"), Some(0x14fc));
    assert_eq!(run_pid("sw_r1ecbb2_root"), None);
    assert_eq!(run_pid("sw_1113r1ecb_root"), None);
    assert_eq!(run_pid("iceoryx2"), None);
}

/// Why a case is not refused as it should be, if it is not.
fn failure(c: &Case, r: &Ran) -> Option<String> {
    let why = if r.hung {
        "hung (killed after the guard)".to_string()
    } else if r.stderr.contains("panicked") {
        "panicked".into()
    } else if r.code != Some(2) {
        format!("exit status {:?}, signal {:?}", r.code, r.signal)
    } else if r.stderr.trim().is_empty() {
        "nothing on stderr".into()
    } else if let Some(m) = c.expect.iter().find(|m| !r.stderr.contains(m.as_str())) {
        format!("stderr does not name `{m}`")
    } else {
        return None;
    };
    let first = r.stderr.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    Some(format!("line {}: swarm {:?}: {why}; stderr: {first}", c.line, r.args))
}

#[test]
fn every_bad_input_of_the_corpus_exits_2_naming_it_without_panic_hang_or_leftovers() {
    let cases = corpus();
    let dir = scratch("bad-inputs");
    let fx = Fixtures::make(&dir);
    // The cases are expected by placeholder: check the fixtures resolve.
    let expect: Vec<Vec<String>> = cases
        .iter()
        .map(|c| c.expect.iter().map(|m| fx.subst(m, &dir.join(format!("line-{}", c.line)))).collect())
        .collect();
    let cases: Vec<Case> = cases.into_iter().zip(expect).map(|(c, expect)| Case { expect, ..c }).collect();
    let started = Instant::now();
    let next = AtomicUsize::new(0);
    let ran: Mutex<Vec<(usize, Ran)>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..WORKERS {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(c) = cases.get(i) else { break };
                let r = run_case(c, &fx, &dir);
                ran.lock().unwrap().push((i, r));
            });
        }
    });
    let mut ran = ran.into_inner().unwrap();
    ran.sort_by_key(|(i, _)| *i);
    let verdict = report(&cases, &ran, started.elapsed());
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = verdict {
        panic!("{e}");
    }
}

/// Prints the counts and every failure; the verdict.
fn report(cases: &[Case], ran: &[(usize, Ran)], wall: Duration) -> Result<(), String> {
    let pids: Vec<u32> = ran.iter().map(|(_, r)| r.pid).collect();
    // Processes of any case still alive once all have ended: counted, then killed.
    let strays = marked(&format!("{}:", std::process::id()));
    strays.iter().copied().for_each(kill);
    let left = leftovers(&pids);
    let failures: Vec<String> = ran.iter().filter_map(|(i, r)| failure(&cases[*i], r)).collect();
    let count = |f: &dyn Fn(&Ran) -> bool| ran.iter().filter(|(_, r)| f(r)).count();
    let exit2 = count(&|r| r.code == Some(2) && !r.hung);
    let panics = count(&|r| r.stderr.contains("panicked"));
    let hangs = count(&|r| r.hung);
    println!(
        "bad inputs: {} tried, {exit2} refused with exit 2, {} of them naming the offending flag, key or file, \
         {panics} panics, {hangs} hangs, {} leftovers ({} files of their runs, {} processes); {:.1} s",
        ran.len(),
        ran.len() - failures.len(),
        left.len() + strays.len(),
        left.len(),
        strays.len(),
        wall.as_secs_f64()
    );
    for f in &failures {
        println!("  {f}");
    }
    for f in &left {
        println!("  left behind: {}", f.display());
    }
    if failures.is_empty() && left.is_empty() && strays.is_empty() {
        Ok(())
    } else {
        Err(format!("{} of {} bad inputs not refused as they should be", failures.len(), ran.len()))
    }
}

#[test]
fn the_swarm_the_validation_lets_into_the_base_is_the_swarm_the_world_places() {
    use swarm_protocol::scenario::MAX_ROBOTS;
    for (scale, radius, base_height) in
        [(1.0, 0.105, 2.0), (0.5, 0.105, 2.0), (2.0, 0.2, 1.0), (1.0, 0.105, 0.3), (1.3, 0.15, 1.7)]
    {
        let mut s = swarm_protocol::Scenario::default();
        (s.arena.scale, s.robot.radius, s.arena.base_height) = (scale, radius, base_height);
        let fits = s.base_capacity();
        assert!((1..MAX_ROBOTS).contains(&fits), "{fits}");
        s.trial.robots = fits;
        s.validate().unwrap();
        swarm_world::World::new(&s, 1).unwrap();
        s.trial.robots = fits + 1;
        assert_eq!(s.validate().unwrap_err().field, "trial.robots");
        assert!(swarm_world::World::new(&s, 1).is_err(), "the world places {} robots", fits + 1);
    }
}
