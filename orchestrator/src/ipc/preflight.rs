//! What a run of N robots needs of the machine, and the check that it has it before
//! anything is started: free shared memory and files in /dev/shm, and open descriptors.
//!
//! The estimates are fitted to runs measured on the project's machine (default scenario,
//! `global` exchange, which needs more than `local`): the pages touched in /dev/shm
//! (tmpfs allocates on first write) were 1.1, 3.0, 13.9 and 48.2 MB at N = 10, 20, 50
//! and 100, and 5.1 and 25.0 MB at N = 20 and 50 with the AAPD detector's windows
//! (347 MB at N = 200, docs/COMMUNICATION.md); they did not grow with the run's length.
//! Every agent subscribes to every other's beacons, so the memory grows as N^2. The
//! formulas below lie 10-70 % above every measurement. What iceoryx2 reserves (the
//! segments' sizes) is several times more, but untouched pages cost nothing.

use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::Scenario;

use super::error::IpcError;
use super::private::SHM_DIR;

/// Bytes of /dev/shm a run of `robots` touches, with or without behavioural windows
/// (the AAPD detector): per pair of robots 5 KiB (9 KiB with windows; measured 4.2 and
/// 8.2), per robot 100 KiB (measured 70-93), and 1 MiB for the world.
pub fn shared_memory_need(robots: usize, windows: bool) -> u64 {
    let n = robots as u64;
    let per_pair: u64 = if windows { 9 << 10 } else { 5 << 10 };
    n * (n * per_pair + (100 << 10)) + (1 << 20)
}

/// Files (inodes) of /dev/shm a run of `robots` holds: measured 489, 1,202, 4,781 and
/// 15,140 at N = 10, 20, 50 and 100, and 1,814 and 8,102 at N = 20 and 50 with windows.
pub fn files_need(robots: usize, windows: bool) -> u64 {
    let n = robots as u64;
    let per_pair_x4: u64 = if windows { 10 } else { 5 };
    n * n * per_pair_x4 / 4 + 50 * n + 100
}

/// Open descriptors the world process holds in a run of `robots`, the most of any
/// process of the run: measured 15.2 per agent plus about 20 (170, 322, 778 and 1,537 at
/// N = 10, 20, 50 and 100). An agent holds about 3 per robot of the swarm (7 with
/// windows), the orchestrator 2 per agent.
pub fn descriptors_need(robots: usize) -> u64 {
    16 * robots as u64 + 64
}

/// Whether the run of `scenario` sends behavioural windows.
pub fn has_windows(scenario: &Scenario) -> bool {
    scenario.detector.kind == DetectorKind::Aapd
}

/// Free bytes and size of the shared-memory file system, and the files it can still
/// hold; `None` where it cannot be read (no /dev/shm).
pub fn shm_free() -> Option<(u64, u64, u64)> {
    let path = std::ffi::CString::new(SHM_DIR).ok()?;
    // SAFETY: a plain syscall writing into a local struct.
    let mut s: libc::statvfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statvfs(path.as_ptr(), &mut s) } != 0 {
        return None;
    }
    let unit = s.f_frsize as u64;
    Some((s.f_bavail as u64 * unit, s.f_blocks as u64 * unit, s.f_favail as u64))
}

/// The open-file limit of this process: (soft, hard).
pub fn fd_limit() -> (u64, u64) {
    let mut r = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: a plain syscall writing into a local struct.
    if unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut r) } != 0 {
        return (u64::MAX, u64::MAX);
    }
    (r.rlim_cur, r.rlim_max)
}

/// Refuses a run of `scenario` this machine cannot hold, with the numbers: call it after
/// [`super::launcher::raise_fd_limit`], before anything is started.
pub fn check(scenario: &Scenario) -> Result<(), IpcError> {
    let robots = scenario.trial.robots as usize;
    let windows = has_windows(scenario);
    let (limit, hard) = fd_limit();
    let need = descriptors_need(robots);
    if limit < need {
        return Err(IpcError::FdLimit { limit, hard, robots, need });
    }
    if let Some((free, total, files)) = shm_free() {
        let need = shared_memory_need(robots, windows);
        if free < need {
            return Err(IpcError::ShmExhausted { dir: SHM_DIR.into(), free, total, robots, need });
        }
        let need = files_need(robots, windows);
        // a file system without an inode limit reports 0 of them
        if files > 0 && files < need {
            return Err(IpcError::ShmFiles { dir: SHM_DIR.into(), free: files, robots, need });
        }
    }
    Ok(())
}

/// Processes the kernel's out-of-memory killer has killed in this process's memory
/// cgroup (the `oom_kill` count of cgroup v1's `memory.oom_control` or v2's
/// `memory.events`), or where there is none, in the whole machine since boot (`oom_kill`
/// of /proc/vmstat, Linux 4.13 on), if known. Compared before and after a run, it tells
/// an OOM kill (no memory for N) from a SIGKILL a user sent; the cgroup's count keeps a
/// run in another cgroup that ran out of memory from being blamed here.
pub fn oom_kills() -> Option<u64> {
    let count = |path: &str| -> Option<u64> {
        let text = std::fs::read_to_string(path).ok()?;
        text.lines().find_map(|l| l.strip_prefix("oom_kill ")).and_then(|v| v.trim().parse().ok())
    };
    let own = std::fs::read_to_string("/proc/self/cgroup").unwrap_or_default();
    let cgroup = own.lines().find_map(|l| match l.split_once(":memory:") {
        Some((_, p)) => count(&format!("/sys/fs/cgroup/memory{p}/memory.oom_control")),
        None => l.strip_prefix("0::").and_then(|p| count(&format!("/sys/fs/cgroup{p}/memory.events"))),
    });
    cgroup.or_else(|| count("/proc/vmstat"))
}

/// Bytes of memory available to new processes (`MemAvailable` of /proc/meminfo), if known.
pub fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb = text.lines().find_map(|l| l.strip_prefix("MemAvailable:"))?;
    kb.trim().trim_end_matches("kB").trim().parse::<u64>().ok().map(|k| k * 1024)
}

/// Why a process of a run of `robots` probably failed, if /dev/shm is (nearly) full now,
/// with its leading "; ": a SIGBUS on a tmpfs page, or a segment that could not be
/// created.
pub fn shm_cause(robots: usize, windows: bool, min_free: Option<u64>) -> String {
    let Some((free, total, _)) = shm_free() else { return String::new() };
    let free = min_free.map_or(free, |m| m.min(free));
    // nearly full: less than a robot's share, or than 2 % of it
    let full = free < (shared_memory_need(1, windows)).max(total / 50);
    if !full {
        return String::new();
    }
    let need = shared_memory_need(robots, windows);
    format!("; {}", IpcError::ShmExhausted { dir: SHM_DIR.into(), free, total, robots, need })
}
