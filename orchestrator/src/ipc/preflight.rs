//! What a run of N robots needs of the machine, and the check that it has it before
//! anything is started: memory, free shared memory and files in /dev/shm, and open
//! descriptors. Each estimate is one formula fitted to measured runs, lying above every
//! measurement, so that it can be refit when the data plane changes.
//!
//! Fitted to runs of GPF in the open arena scaled by sqrt(N / 10), with beacons and
//! windows on the peer boards ([`super::board`]). Under `global` exchange every agent
//! maps every other robot's board at start-up, so what grows as N^2 is a mapping per
//! (agent, board) (its page-table entries; no file, no descriptor) and, with the AAPD
//! detector, the windows each agent keeps. Under `local` an agent maps only the boards
//! of the robots it has heard, which grows with the run's length, not with N. What
//! iceoryx2 reserves (the segments' sizes) is more than what is touched, but untouched
//! tmpfs pages cost nothing.

use std::path::{Path, PathBuf};

use swarm_protocol::scenario::MAX_ROBOTS;
use swarm_protocol::Scenario;

use super::error::{Bytes, IpcError};
use super::private::SHM_DIR;

/// Bytes of /dev/shm a run of `robots` touches: 64 KiB per robot and 1 MiB. Measured
/// (AAPD): 0.7 and 3.3 MB at N = 20 and 100 (global), 33.0 MB at N = 1000 (local, 60 s).
pub fn shared_memory_need(robots: usize) -> u64 {
    robots as u64 * (64 << 10) + (1 << 20)
}

/// Files (inodes) of /dev/shm a run of `robots` holds, under either exchange: 8 per
/// robot and 300 (measured 6 per robot and 6: 1,206 and 6,006 at N = 200 and 1000).
/// A robot's are its board, its channel and its node's four files; reading a board
/// makes none.
pub fn files_need(robots: usize) -> u64 {
    robots as u64 * 8 + 300
}

/// Open descriptors the orchestrator holds in a run of `robots`, the most of any
/// process of the run: 2 per robot (an agent's stdin and stdout) and 64 (measured 407
/// at N = 200). The world and an agent hold about 10 each: a board's, channel's or
/// doorbell's descriptor is closed once it is mapped.
pub fn descriptors_need(robots: usize) -> u64 {
    robots as u64 * 2 + 64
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
/// pages they touch in /dev/shm together: `N (N p + r) + 16 MiB`, `p` = 4 KiB per board
/// an agent reads and `r` = 2 MiB per robot, whatever the exchange and whether windows
/// travel (an agent is lent the windows on the boards, it copies none).
///
/// Fitted to the peak usage of a fresh memory cgroup holding the run (cgroup v1's
/// `memory.max_usage_in_bytes`, `scripts/memory-fit.sh`), GPF in the open arena scaled by
/// sqrt(N / 10), 120 s: at N = 20, 100 and 200, global 34, 165 and 371 MB (33, 163 and
/// 357 with windows), local 34, 163 and 357 MB (32, 160 and 341 with windows); N = 1000,
/// global without windows, 60 s: 3,056 MB; local with windows, 240 s: 3,284 MB (before
/// the windows were lent); global with windows, 60 s: 3,056 MB (12,666 MB when each
/// agent copied every window). Under local a robot opens more boards the longer the run,
/// so its `p` is twice what it reads at 240 s. The formula lies 62-103 % above every
/// measurement.
pub fn memory_need(robots: usize) -> u64 {
    let n = robots as u64;
    n * (n * (4 << 10) + (2 << 20)) + (16 << 20)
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
    if let Some((room, why)) = memory_room().filter(|(room, _)| *room < memory_need(robots)) {
        let (need, fits) = (memory_need(robots), most_robots(room, memory_need));
        return Err(IpcError::MemoryShort { robots, need, room, why, fits });
    }
    let (limit, hard) = fd_limit();
    let need = descriptors_need(robots);
    if limit < need {
        let fits = most_robots(limit, descriptors_need);
        return Err(IpcError::FdLimit { limit, hard, robots, need, fits });
    }
    if let Some((free, total, files)) = shm_free() {
        let need = shared_memory_need(robots);
        if free < need {
            let fits = most_robots(free, shared_memory_need);
            return Err(IpcError::ShmExhausted { dir: SHM_DIR.into(), free, total, robots, need, fits });
        }
        let need = files_need(robots);
        // a file system without an inode limit reports 0 of them
        if files > 0 && files < need {
            let fits = most_robots(files, files_need);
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
    least_room(mem_available(), cgroup_memory())
}

/// The least of the machine's available memory and a cgroup's room (its limit plus its
/// reclaimable cache, less its usage), with why: [`memory_room`] of numbers read once.
fn least_room(available: Option<u64>, cgroup: Option<(PathBuf, u64, u64, u64)>) -> Option<(u64, String)> {
    let machine = available.map(|m| (m, format!("the machine has {} available", Bytes(m))));
    let cgroup = cgroup.map(|(dir, limit, usage, inactive)| {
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
pub fn shm_cause(robots: usize, min_free: Option<u64>) -> String {
    let Some((free, total, _)) = shm_free() else { return String::new() };
    let free = min_free.map_or(free, |m| m.min(free));
    // nearly full: less than a robot's share, or than 2 % of it
    let full = free < shared_memory_need(1).max(total / 50);
    if !full {
        return String::new();
    }
    let need = shared_memory_need(robots);
    let fits = most_robots(free, shared_memory_need);
    format!("; {}", IpcError::ShmExhausted { dir: SHM_DIR.into(), free, total, robots, need, fits })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_memory_estimate_lies_above_every_measured_peak() {
        // (N, global, local, MB without windows, MB with windows): 120 s, the arena scaled
        let measured = [(20, 34, 34, 33, 32), (100, 165, 163, 163, 160), (200, 371, 357, 357, 341)];
        for (n, global, local, global_w, local_w) in measured {
            for (mb, windows, everyone) in
                [(global, false, true), (local, false, false), (global_w, true, true), (local_w, true, false)]
            {
                let need = memory_need(n);
                assert!(need > mb * 1_000_000 && need < mb * 2_100_000, "N = {n}, {windows} {everyone}");
            }
        }
        for (mb, windows, everyone) in [(3_284, true, false), (3_056, true, true), (3_056, false, true)] {
            let n1000 = memory_need(1000);
            assert!(n1000 > mb * 1_000_000 && n1000 < mb * 2_100_000, "N = 1000, {windows} {everyone}");
        }
    }

    #[test]
    fn the_most_robots_that_fit_inverts_the_estimate() {
        assert_eq!(most_robots(descriptors_need(57), descriptors_need), 57);
        assert_eq!(most_robots(descriptors_need(57) - 1, descriptors_need), 56);
        assert_eq!(most_robots(64, descriptors_need), 0);
        assert_eq!(most_robots(u64::MAX, descriptors_need), MAX_ROBOTS as usize);
        let room = 21 << 30;
        let n = most_robots(room, memory_need);
        assert!(memory_need(n) <= room && memory_need(n + 1) > room, "{n}");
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
    fn the_room_is_the_least_of_the_machine_and_the_cgroup() {
        let gb = 1u64 << 30;
        let cgroup = |limit, usage, inactive| Some((PathBuf::from("/cg"), limit, usage, inactive));
        let (room, why) = least_room(Some(24 * gb), cgroup(8 * gb, 3 * gb, 0)).unwrap();
        assert_eq!(room, 5 * gb);
        assert!(why.starts_with("the memory cgroup /cg allows") && !why.contains("cache"), "{why}");
        let (room, why) = least_room(Some(2 * gb), cgroup(8 * gb, 3 * gb, gb)).unwrap();
        assert_eq!(room, 2 * gb);
        assert!(why.contains("the machine has") && why.contains("available"), "{why}");
        let (room, why) = least_room(None, cgroup(8 * gb, 7 * gb, 2 * gb)).unwrap();
        assert_eq!(room, 3 * gb);
        assert!(why.contains("reclaimable cache"), "{why}");
        assert_eq!(least_room(None, cgroup(gb, 2 * gb, 0)).unwrap().0, 0);
        assert_eq!(least_room(None, None), None);
        // read live, the room is known on Linux and says what set it
        let (_, why) = memory_room().expect("Linux has /proc/meminfo");
        assert!(why.contains("available") || why.contains("memory cgroup"), "{why}");
    }
}
