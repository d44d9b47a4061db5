//! Outputs never clobber what they should not (issue 14, item 1): a device, a directory or
//! a link at an output path is refused with exit 2 before any work, a name planted in a
//! shared folder cannot redirect a write, a missing or unwritable folder is refused up
//! front, and a full disk fails naming the cause and leaves no temporary file.

use std::os::unix::fs::{symlink, FileTypeExt};
use std::path::Path;
use std::process::{Command, Output};

use crate::support::{swarm, swarm_bin};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A whole run (900 s): a check made only after it would show, since its summary would
/// be printed, and here nothing may be.
const RUN: [&str; 4] = ["run", "--transport", "inproc", "--out"];

/// The folder's entries, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn assert_refused_before_running(o: &Output, flag: &str, path: &Path, says: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{flag} {}: {err}", path.display());
    assert!(
        err.contains(flag) && err.contains(s(path)) && err.contains(says),
        "{flag} {}: {err}",
        path.display()
    );
    assert!(o.stdout.is_empty(), "refused before the run: {}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn run_out_refuses_devices_folders_links_and_bad_folders_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let link = dir.path().join("link.json");
    symlink(&victim, &link).unwrap();
    let file = dir.path().join("somefile");
    std::fs::write(&file, "").unwrap();
    for (path, says) in [
        (Path::new("/dev/null").to_path_buf(), "a character device"),
        ("/dev/full".into(), "a character device"),
        (dir.path().to_path_buf(), "a directory"),
        (link.clone(), "symbolic link"),
        (dir.path().join("missing/out.json"), "does not exist"),
        (file.join("out.json"), "is not a folder"),
        // root ignores permission bits; /proc takes no new file even from root
        ("/proc/out.json".into(), "cannot create a file in /proc"),
    ] {
        let mut args = RUN.to_vec();
        args.push(s(&path));
        assert_refused_before_running(&swarm(&args), "--out", &path, says);
    }
    for dev in ["/dev/null", "/dev/full"] {
        let t = std::fs::metadata(dev).unwrap().file_type();
        assert!(t.is_char_device(), "{dev} is still a character device");
    }
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert_eq!(std::fs::read_link(&link).unwrap(), victim, "the link itself is left alone");
    assert_eq!(names(dir.path()), ["link.json", "somefile", "victim"], "nothing created");
}

#[test]
fn a_planted_temporary_name_cannot_redirect_the_results() {
    // The old scheme wrote `<stem>.<pid>.tmp`: plant that name as a link to a victim, in the
    // very process that becomes `swarm` (exec keeps the pid).
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let out = dir.path().join("out.json");
    let script = format!(
        "ln -s {victim} {dir}/out.$$.tmp && exec {swarm} run --transport inproc --duration 30 -q --out {out}",
        victim = s(&victim),
        dir = s(dir.path()),
        swarm = s(&swarm_bin()),
        out = s(&out)
    );
    let o = Command::new("sh").args(["-c", &script]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious", "the victim is untouched");
    let meta = std::fs::symlink_metadata(&out).unwrap();
    assert!(meta.is_file(), "the results are a regular file, not the planted link");
    assert!(std::fs::read_to_string(&out).unwrap().contains("total_resources"));
}

#[test]
fn record_and_every_other_output_refuse_a_link_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let rec = dir.path().join("run.mcap");
    let o = swarm(&["run", "-q", "--robots", "3", "--duration", "5", "--record", s(&rec)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = dir.path().join("somefile");
    std::fs::write(&file, "").unwrap();
    let link = |name: &str| {
        let p = dir.path().join(name);
        symlink(&victim, &p).unwrap();
        p
    };
    let (mcap, png, html, json) = (link("l.mcap"), link("l.png"), link("l.html"), link("l.json"));
    let cases: Vec<(Vec<&str>, &str, &Path, &str)> = vec![
        (vec!["run", "--duration", "900", "--record", s(&mcap)], "--record", &mcap, "symbolic link"),
        (vec!["render", s(&rec), "--out", s(&png)], "--out", &png, "symbolic link"),
        (vec!["replay", s(&rec), "--html", s(&html)], "--html", &html, "symbolic link"),
        (
            vec!["replay", s(&rec), "--html", "/dev/full"],
            "--html",
            Path::new("/dev/full"),
            "character device",
        ),
        (vec!["learn-y", "--seeds", "1001", "--out", s(&json)], "--out", &json, "symbolic link"),
        (
            vec!["reproduce", "aapd-deltas", "--replicates", "1", "--duration", "10", "--out", s(&file)],
            "--out",
            &file,
            "not a folder",
        ),
        (
            vec!["scale", "--robots", "5", "--seeds", "1", "--no-trade-off", "--out", "/proc/swarm-scale"],
            "--out",
            Path::new("/proc"),
            "cannot create a file in /proc",
        ),
    ];
    for (args, flag, path, says) in cases {
        let o = swarm(&args);
        assert_refused_before_running(&o, flag, path, says);
    }
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
}

/// `sh -c script` in a mount namespace of its own (where a tmpfs can be mounted without
/// touching the machine's mounts); `Err` says why not where this machine does not allow it.
/// The script ends with an `echo`, so only unshare or the mount fail it.
fn in_own_mount_namespace(script: &str) -> Result<Output, String> {
    match Command::new("unshare").args(["-m", "sh", "-c", script]).output() {
        Err(e) => Err(format!("unshare cannot run: {e}")),
        Ok(o) if !o.status.success() => Err(format!("unshare -m or mount refused: {}", stderr(&o).trim())),
        Ok(o) => Ok(o),
    }
}

#[test]
fn a_full_disk_fails_naming_the_cause_and_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = s(dir.path());
    let bin = swarm_bin();
    let swarm = s(&bin);
    let script = format!(
        "mount -t tmpfs -o size=64k tmpfs {d} || exit 1
         dd if=/dev/zero of={d}/fill bs=1k 2>/dev/null
         {swarm} run --transport inproc --duration 30 -q --out {d}/out.json; echo \"out rc=$?\"
         {swarm} run --duration 30 -q --record {d}/run.mcap; echo \"record rc=$?\"
         echo \"left: $(ls -A {d})\""
    );
    let o = match in_own_mount_namespace(&script) {
        Ok(o) => o,
        Err(why) => {
            eprintln!("skipped: no private tmpfs to fill here ({why})");
            return;
        }
    };
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    for (flag, file) in [("out", "out.json"), ("record", "run.mcap")] {
        assert!(out.contains(&format!("{flag} rc=1")), "--{flag} into a full disk exits 1: {out} {err}");
        let line =
            err.lines().find(|l| l.contains(file)).unwrap_or_else(|| panic!("--{flag} names {file}: {err}"));
        assert!(line.contains("No space left on device"), "{line}");
    }
    assert!(out.contains("left: fill\n"), "no temporary or empty file is left: {out}");
}
