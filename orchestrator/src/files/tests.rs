//! Unit tests of the output files: each refusal, the planted names, and a failed write.

use std::os::unix::fs::{symlink, FileTypeExt, PermissionsExt};
use std::path::Path;

use super::*;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_new_or_regular_target_is_written_whole_and_nothing_else_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    check_output(&out).unwrap();
    write_atomically(&out, b"one").unwrap();
    write_atomically(&out, b"two").unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), b"two");
    assert_eq!(names(dir.path()), ["out.json"], "no temporary or probe file is left");
}

#[test]
fn a_replaced_file_keeps_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    std::fs::write(&out, "old").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
    write_atomically(&out, b"new").unwrap();
    assert_eq!(std::fs::metadata(&out).unwrap().permissions().mode() & 0o777, 0o640);
}

#[test]
fn devices_directories_fifos_and_links_are_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let link = dir.path().join("link.json");
    symlink(&victim, &link).unwrap();
    let dangling = dir.path().join("dangling.json");
    symlink(dir.path().join("nowhere"), &dangling).unwrap();
    let fifo = dir.path().join("fifo");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    for (path, says) in [
        (Path::new("/dev/null"), "a character device"),
        (Path::new("/dev/full"), "a character device"),
        (dir.path(), "a directory"),
        (fifo.as_path(), "a fifo"),
        (link.as_path(), "symbolic link"),
        (dangling.as_path(), "symbolic link"),
    ] {
        for e in [check_output(path).unwrap_err(), write_atomically(path, b"x").unwrap_err()] {
            assert!(e.is_refusal(), "{e}");
            assert!(e.to_string().contains(says), "{}: {e}", path.display());
            assert!(e.to_string().contains(path.to_str().unwrap()), "{e}");
        }
        assert!(open_append(path).is_err(), "{}", path.display());
    }
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
    assert!(!dir.path().join("nowhere").exists(), "a dangling link is not followed either");
}

#[test]
fn a_planted_temporary_name_is_never_opened() {
    // the old scheme's name, `<stem>.<pid>.tmp`, planted as a link to a victim
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "precious").unwrap();
    symlink(&victim, dir.path().join(format!("out.{}.tmp", std::process::id()))).unwrap();
    write_atomically(&dir.path().join("out.json"), b"{}").unwrap();
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
}

#[test]
fn a_missing_or_unwritable_folder_is_refused_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("somefile");
    std::fs::write(&file, "").unwrap();
    for (path, says) in [
        (dir.path().join("missing/out.json"), "does not exist"),
        (file.join("out.json"), "is not a folder"),
        ("/proc/out.json".into(), "cannot create a file in /proc"),
    ] {
        let e = check_output(&path).unwrap_err();
        assert!(e.is_refusal() && e.to_string().contains(says), "{}: {e}", path.display());
    }
    // a folder to create: missing parents are fine, a file or /proc on the way is not
    check_output_dir(&dir.path().join("a/b/c")).unwrap();
    assert!(!dir.path().join("a").exists(), "the check creates nothing");
    assert!(check_output_dir(&file.join("sub")).unwrap_err().to_string().contains("not a folder"));
    assert!(check_output_dir(&file).unwrap_err().to_string().contains("not a folder"));
    assert!(check_output_dir(Path::new("/proc/campaign")).is_err());
    let link = dir.path().join("linked");
    symlink(dir.path(), &link).unwrap();
    assert!(check_output_dir(&link).unwrap_err().to_string().contains("symbolic link"));
}

#[test]
fn a_write_that_fails_names_the_cause_and_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frame.png");
    let mut staged = Staged::new(&out).unwrap();
    assert!(staged.path().to_string_lossy().ends_with(".png"), "writers that read the extension see it");
    assert_eq!(staged.path().parent(), Some(dir.path()));
    std::io::Write::write_all(staged.file(), b"half").unwrap();
    drop(staged); // the writer failed: nothing is committed
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
    let e = OutputError::write(&out)(std::io::Error::from_raw_os_error(libc::ENOSPC));
    assert!(!e.is_refusal());
    assert!(e.to_string().contains("No space left on device"), "{e}");
    assert!(e.to_string().contains("frame.png"), "{e}");
}

#[test]
fn an_append_log_is_created_then_appended_to() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("trials.csv");
    for line in ["a\n", "b\n"] {
        std::io::Write::write_all(&mut open_append(&log).unwrap(), line.as_bytes()).unwrap();
    }
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "a\nb\n");
}
