//! What a run of N robots needs of the machine, and the check that it has it before
//! anything is started: memory, free shared memory and files in /dev/shm, and open
//! descriptors. Each estimate is one formula fitted to measured runs, lying above every
//! measurement, so that it can be refit when the data plane changes.
//!
//! The estimates of /dev/shm and descriptors are fitted to runs of the default scenario
//! under `global` exchange: the pages touched in /dev/shm (tmpfs allocates on first
//! write) were 1.1, 3.0, 13.9 and 48.2 MB at N = 10, 20, 50 and 100, and 5.1 and 25.0 MB
//! at N = 20 and 50 with the AAPD detector's windows (347 MB at N = 200,
//! docs/COMMUNICATION.md); they did not grow with the run's length. Every agent
//! subscribes to every other's beacons, so the memory grows as N^2. Those formulas lie
//! 10-70 % above every measurement. What iceoryx2 reserves (the segments' sizes) is
//! several times more, but untouched pages cost nothing. The memory of the processes and
//! /dev/shm together is fitted in [`memory_need`].

use std::path::{Path, PathBuf};

use swarm_protocol::scenario::{DetectorKind, MAX_ROBOTS};
use swarm_protocol::Scenario;

use super::error::{Bytes, IpcError};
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

/// Bytes of memory (RAM) a run of `robots` takes at its peak, all its processes and the
/// pages they touch in /dev/shm together, with or without behavioural windows (the AAPD
/// detector): per pair of robots 60 KiB (144 KiB with windows), per robot 8 MiB (14 MiB),
/// and 32 MiB for the orchestrator and the world.
///
/// Fitted to the peak usage of a fresh memory cgroup holding the run (cgroup v1's
/// `memory.max_usage_in_bytes`, `scripts/memory-fit.sh`), GPF in the open arena scaled by
/// sqrt(N / 10), 900 s under `local` exchange, which takes the most: 141, 485, 1,313 and
/// 3,662 MB at N = 20, 50, 100 and 200, and 251, 909, 2,610 and 7,594 MB with windows.
/// Local grows with the run's length (a robot opens the services of the cells it enters:
/// at N = 100, 981 MB after 60 s, 1,313 after 900 s) and global does not (60 s: 89, 316,
/// 859, 2,500 MB, 146, 585, 1,723, 5,341 with windows; N = 300: 4,778 global, 5,531
/// local); the paper's arena takes less (N = 100, 300 s: at most 858 MB, 1,724 with
/// windows). The sum of the processes' PSS was up to 15 % below the cgroup's peak. The
/// formula lies 13-60 % above every measurement.
pub fn memory_need(robots: usize, windows: bool) -> u64 {
    let n = robots as u64;
    let (per_pair, per_robot): (u64, u64) = if windows { (144 << 10, 14 << 20) } else { (60 << 10, 8 << 20) };
    n * (n * per_pair + per_robot) + (32 << 20)
}

/// The most robots (up to the scenario's limit) whose `need` fits in `room`.
fn most_robots(room: u64, need: impl Fn(usize) -> u64) -> usize {
    (1..=MAX_ROBOTS as usize).take_while(|&n| need(n) <= room).last().unwrap_or(0)
}

/// Refuses a run of `scenario` this machine cannot hold, with the numbers: the memory it
/// would take, the descriptors of the world process, and the space and files of
/// /dev/shm, in that order. Call it after [`super::launcher::raise_fd_limit`], before
/// anything is started.
pub fn check(scenario: &Scenario) -> Result<(), IpcError> {
    let robots = scenario.trial.robots as usize;
    let windows = has_windows(scenario);
    let memory = |n| memory_need(n, windows);
    if let Some((room, why)) = memory_room().filter(|(room, _)| *room < memory(robots)) {
        let (need, fits) = (memory(robots), most_robots(room, memory));
        return Err(IpcError::MemoryShort { robots, need, room, why, fits });
    }
    let (limit, hard) = fd_limit();
    let need = descriptors_need(robots);
    if limit < need {
        let fits = most_robots(limit, descriptors_need);
        return Err(IpcError::FdLimit { limit, hard, robots, need, fits });
    }
    if let Some((free, total, files)) = shm_free() {
        let need = shared_memory_need(robots, windows);
        if free < need {
            let fits = most_robots(free, |n| shared_memory_need(n, windows));
            return Err(IpcError::ShmExhausted { dir: SHM_DIR.into(), free, total, robots, need, fits });
        }
        let need = files_need(robots, windows);
        // a file system without an inode limit reports 0 of them
        if files > 0 && files < need {
            let fits = most_robots(files, |n| files_need(n, windows));
            return Err(IpcError::ShmFiles { dir: SHM_DIR.into(), free: files, robots, need, fits });
        }
    }
    Ok(())
}

/// This process's memory cgroup: the folders from its own up to the hierarchy's root, own
/// first, of cgroup v1's memory controller or else of cgroup v2 (at their usual mount
/// points), and whether it is v1; `None` where neither is there.
fn memory_cgroup() -> Option<(Vec<PathBuf>, bool)> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let v1 = own.lines().find_map(|l| l.split_once(":memory:")).map(|(_, p)| ("/sys/fs/cgroup/memory", p));
    let v2 = own.lines().find_map(|l| l.strip_prefix("0::")).map(|p| ("/sys/fs/cgroup", p));
    let marker = |root: &str, v1: bool| match v1 {
        true => Path::new(root).join("memory.usage_in_bytes"),
        false => Path::new(root).join("cgroup.controllers"),
    };
    let ((root, path), v1) = [(v1, true), (v2, false)]
        .into_iter()
        .find_map(|(c, is_v1)| c.filter(|(root, _)| marker(root, is_v1).exists()).map(|c| (c, is_v1)))?;
    let root = Path::new(root);
    let mut dirs = vec![root.join(path.trim().trim_start_matches('/'))];
    while let Some(up) = dirs.last().and_then(|d| d.parent()).filter(|d| d.starts_with(root)) {
        dirs.push(up.to_path_buf());
    }
    Some((dirs, v1))
}

/// A number from a cgroup file: the whole file (`memory.max`: `max` is none), or the
/// value of its line `key` (`memory.stat`, `memory.events`).
fn cgroup_value(dir: &Path, file: &str, key: Option<&str>) -> Option<u64> {
    let text = std::fs::read_to_string(dir.join(file)).ok()?;
    let value = match key {
        None => text.trim(),
        Some(k) => text.lines().find_map(|l| l.strip_prefix(k)?.strip_prefix(' '))?,
    };
    value.trim().parse().ok()
}

/// Processes the kernel's out-of-memory killer has killed in this process's memory
/// cgroup (the `oom_kill` count of cgroup v1's `memory.oom_control` or v2's
/// `memory.events`), or where there is none, in the whole machine since boot (`oom_kill`
/// of /proc/vmstat, Linux 4.13 on), if known. Compared before and after a run, it tells
/// an OOM kill (no memory for N) from a SIGKILL a user sent; the cgroup's count keeps a
/// run in another cgroup that ran out of memory from being blamed here.
pub fn oom_kills() -> Option<u64> {
    let cgroup = memory_cgroup().and_then(|(dirs, v1)| {
        let file = if v1 { "memory.oom_control" } else { "memory.events" };
        cgroup_value(&dirs[0], file, Some("oom_kill"))
    });
    cgroup.or_else(|| cgroup_value(Path::new("/proc"), "vmstat", Some("oom_kill")))
}

/// Bytes of memory available to new processes (`MemAvailable` of /proc/meminfo), if known.
pub fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb = text.lines().find_map(|l| l.strip_prefix("MemAvailable:"))?;
    kb.trim().trim_end_matches("kB").trim().parse::<u64>().ok().map(|k| k * 1024)
}

/// The tightest memory limit of this process's cgroup and its ancestors: (its folder, the
/// limit, the usage, the inactive file cache), the one with the least room, if any has a
/// limit. The inactive file cache counts as room: the kernel reclaims it before it kills.
pub fn cgroup_memory() -> Option<(PathBuf, u64, u64, u64)> {
    let (dirs, v1) = memory_cgroup()?;
    let [limit, usage, inactive] = match v1 {
        true => ["memory.limit_in_bytes", "memory.usage_in_bytes", "total_inactive_file"],
        false => ["memory.max", "memory.current", "inactive_file"],
    };
    dirs.into_iter()
        .filter_map(|d| {
            // v1 writes "no limit" as a number near 2^63
            let limit = cgroup_value(&d, limit, None).filter(|&l| l < 1 << 60)?;
            let usage = cgroup_value(&d, usage, None)?;
            let inactive = cgroup_value(&d, "memory.stat", Some(inactive)).unwrap_or(0);
            Some((d, limit, usage, inactive))
        })
        .min_by_key(|(_, limit, usage, inactive)| (limit + inactive).saturating_sub(*usage))
}

/// What the machine can give a run now, and what sets it, said with the numbers: the
/// least of `MemAvailable` and the room under the tightest memory cgroup limit
/// ([`cgroup_memory`]); `None` if neither is known.
pub fn memory_room() -> Option<(u64, String)> {
    let machine = mem_available().map(|m| (m, format!("the machine has {} available", Bytes(m))));
    let cgroup = cgroup_memory().map(|(dir, limit, usage, inactive)| {
        let room = (limit + inactive).saturating_sub(usage);
        let why = format!(
            "the memory cgroup {} allows {} and {} of it is in use{}, which leaves {}",
            dir.display(),
            Bytes(limit),
            Bytes(usage),
            if inactive > 0 {
                format!(" ({} of that reclaimable cache)", Bytes(inactive))
            } else {
                String::new()
            },
            Bytes(room)
        );
        (room, why)
    });
    [machine, cgroup].into_iter().flatten().min_by_key(|(room, _)| *room)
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
    let fits = most_robots(free, |n| shared_memory_need(n, windows));
    format!("; {}", IpcError::ShmExhausted { dir: SHM_DIR.into(), free, total, robots, need, fits })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_memory_estimate_lies_above_every_measured_peak() {
        // (N, MB without windows, MB with windows): local exchange, 900 s, the arena scaled
        for (n, plain, windows) in [(20, 141, 251), (50, 485, 909), (100, 1313, 2610), (200, 3662, 7594)] {
            assert!(memory_need(n, false) > plain * 1_000_000, "N = {n}");
            assert!(memory_need(n, true) > windows * 1_000_000, "N = {n} with windows");
            assert!(memory_need(n, false) < plain * 1_700_000, "N = {n}: not too far above");
        }
    }

    #[test]
    fn the_most_robots_that_fit_inverts_the_estimate() {
        assert_eq!(most_robots(descriptors_need(57), descriptors_need), 57);
        assert_eq!(most_robots(descriptors_need(57) - 1, descriptors_need), 56);
        assert_eq!(most_robots(64, descriptors_need), 0);
        assert_eq!(most_robots(u64::MAX, descriptors_need), MAX_ROBOTS as usize);
        let room = 21 << 30;
        let n = most_robots(room, |n| memory_need(n, true));
        assert!(memory_need(n, true) <= room && memory_need(n + 1, true) > room, "{n}");
    }

    #[test]
    fn cgroup_files_are_read_whole_or_by_key() {
        let dir = std::env::temp_dir().join(format!("swarm-cgroup-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("memory.max"), "268435456\n").unwrap();
        std::fs::write(dir.join("memory.high"), "max\n").unwrap();
        let stat = "inactive_file_x 7\ninactive_file 4096\nactive_file 8192\n";
        std::fs::write(dir.join("memory.stat"), stat).unwrap();
        assert_eq!(cgroup_value(&dir, "memory.max", None), Some(268_435_456));
        assert_eq!(cgroup_value(&dir, "memory.high", None), None);
        assert_eq!(cgroup_value(&dir, "memory.stat", Some("inactive_file")), Some(4096));
        assert_eq!(cgroup_value(&dir, "memory.stat", Some("oom_kill")), None);
        assert_eq!(cgroup_value(&dir, "missing", None), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_room_is_at_most_what_the_machine_has_available() {
        let (room, why) = memory_room().expect("Linux has /proc/meminfo");
        assert!(room <= mem_available().unwrap(), "{why}");
        assert!(why.contains("available") || why.contains("memory cgroup"), "{why}");
    }
}
