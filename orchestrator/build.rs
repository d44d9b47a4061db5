//! Records the git commit the runtime is built from (`SWARM_GIT_COMMIT`, "unknown" outside
//! a git checkout), for the provenance of every results file and campaign.
//!
//! Cargo reruns this only when HEAD moves: it watches the HEAD file and the branch ref
//! it names (loose, or in packed-refs), never the working tree.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())?;
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn watch(path: &Path) {
    // a missing path would make Cargo rerun on every build
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let commit =
        git(&["rev-parse", "HEAD"]).filter(|c| c.len() >= 7 && c.bytes().all(|b| b.is_ascii_hexdigit()));
    if commit.is_some() {
        let abs = |p: String| {
            let p = PathBuf::from(p);
            if p.is_absolute() {
                p
            } else {
                Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
            }
        };
        if let Some(dir) = git(&["rev-parse", "--git-dir"]).map(abs) {
            watch(&dir.join("HEAD"));
        }
        if let Some(common) = git(&["rev-parse", "--git-common-dir"]).map(abs) {
            if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
                watch(&common.join(branch));
            }
            watch(&common.join("packed-refs"));
        }
    }
    println!("cargo:rustc-env=SWARM_GIT_COMMIT={}", commit.as_deref().unwrap_or("unknown"));
}
