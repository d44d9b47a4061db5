//! `swarm merge` checks that its folders are the complete shards of one campaign (issue 14,
//! item 5): a shard given twice, a missing shard, malformed rows and mixed versions are
//! refused with exit 2 naming the file and line; `--allow-partial` writes the report
//! anyway and its first line says how many trials are missing.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::support::swarm;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The tiny campaign: AAPD's deltas (2 scenarios of N = 10), 2 seeds, 10 s trials: 4 trials.
const CAMPAIGN: [&str; 9] =
    ["reproduce", "aapd-deltas", "--replicates", "2", "--duration", "10", "--jobs", "1", "--no-progress"];

fn run_ok(args: &[&str]) -> Output {
    let o = swarm(args);
    assert!(o.status.success(), "swarm {args:?}: {}", stderr(&o));
    o
}

/// The campaign run whole into `dir/whole` and as shards 1/2 and 2/2 into `dir/s1`, `dir/s2`.
fn campaign(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let whole = dir.join("whole");
    let mut args = CAMPAIGN.to_vec();
    args.extend(["--out", s(&whole)]);
    run_ok(&args);
    let shards: Vec<PathBuf> = (1..=2).map(|k| dir.join(format!("s{k}"))).collect();
    for (k, out) in shards.iter().enumerate() {
        let spec = format!("{}/2", k + 1);
        let mut args = CAMPAIGN.to_vec();
        args.extend(["--shard", &spec, "--out", s(out)]);
        run_ok(&args);
    }
    (whole, shards[0].clone(), shards[1].clone())
}

fn merge(dirs: &[&Path], out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["merge"];
    args.extend(dirs.iter().map(|d| s(d)));
    args.extend(["--out", s(out)]);
    args.extend(extra);
    swarm(&args)
}

fn assert_refused(o: &Output, out: &Path, says: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for w in says {
        assert!(err.contains(w), "stderr lacks {w:?}: {err}");
    }
    assert!(!out.exists(), "nothing is written when merge refuses");
}

/// The fields of a CSV line (commas inside double quotes kept; no escaped quotes in
/// trials.csv).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(String::new()),
            c => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

/// A copy of folder `from` with line `line` (from 1) of its `trials.csv` changed by `f`.
fn with_line(from: &Path, to: &Path, line: usize, f: impl FnOnce(&mut Vec<String>)) {
    std::fs::create_dir_all(to).unwrap();
    std::fs::copy(from.join("campaign.json"), to.join("campaign.json")).unwrap();
    let text = std::fs::read_to_string(from.join("trials.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = csv_fields(&lines[line - 1]);
    f(&mut fields);
    let quoted: Vec<String> =
        fields.iter().map(|x| if x.contains(',') { format!("\"{x}\"") } else { x.clone() }).collect();
    lines[line - 1] = quoted.join(",");
    let lines: Vec<String> = lines.into_iter().filter(|l| !l.is_empty()).collect();
    std::fs::write(to.join("trials.csv"), lines.join("\n") + "\n").unwrap();
}

#[test]
fn complete_shards_merge_into_the_unsharded_campaign() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, s1, s2) = campaign(dir.path());
    let out = dir.path().join("merged");
    let o = merge(&[&s2, &s1], &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "no warning: {}", stderr(&o));
    for f in ["trials.csv", "REPORT.md", "tables/aapd-deltas.csv"] {
        let (a, b) = (std::fs::read(whole.join(f)).unwrap(), std::fs::read(out.join(f)).unwrap());
        assert!(a == b, "{f} of the merged shards differs from the unsharded run's");
    }
}

#[test]
fn a_shard_given_twice_or_missing_is_refused_and_allow_partial_says_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, s1, _) = campaign(dir.path());
    let out = dir.path().join("m");
    let twice = format!("{}:7: shard 1/2 is given twice", s(&s1.join("campaign.json")));
    assert_refused(&merge(&[&s1, &s1], &out, &[]), &out, &[&twice]);
    assert_refused(&merge(&[&whole, &whole], &out, &[]), &out, &["trials.csv:2: trial", "is also at"]);
    assert_refused(
        &merge(&[&s1], &out, &[]),
        &out,
        &["2 of 4 trials", "shards not given: 2/2", "--allow-partial"],
    );
    let o = merge(&[&s1], &out, &["--allow-partial"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: 2 of 4 trials"), "{}", stderr(&o));
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    let first = report.lines().next().unwrap();
    assert!(first.contains("2 of 4 trials missing"), "{first}");
}

#[test]
fn malformed_rows_are_refused_naming_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let (_, s1, s2) = campaign(dir.path());
    let out = dir.path().join("m");
    type Edit = Box<dyn FnOnce(&mut Vec<String>)>;
    let cases: Vec<(&str, usize, Edit, &str)> = vec![
        ("no-header", 1, Box::new(|f: &mut Vec<String>| f.clear()), ":1: expected the header"),
        (
            "unknown-key",
            2,
            Box::new(|f: &mut Vec<String>| f[0] = "aapd/gpf-open-n11/tp".into()),
            ":2: unknown trial key",
        ),
        (
            "unknown-column",
            1,
            Box::new(|f: &mut Vec<String>| f.push("colour".into())),
            ":1: expected the header",
        ),
        (
            "short-slots",
            3,
            Box::new(|f: &mut Vec<String>| f[9] = "[0,0,0]".into()),
            ":3: `resources_per_slot` has 3 slots",
        ),
        (
            "short-afflicted",
            2,
            Box::new(|f: &mut Vec<String>| f[10] = "[true]".into()),
            ":2: `afflicted` has 1 slots",
        ),
        (
            "overflow",
            2,
            Box::new(|f: &mut Vec<String>| f[8] = "99999999999".into()),
            ":2: `total_resources` is `99999999999`",
        ),
        (
            "nan-count",
            3,
            Box::new(|f: &mut Vec<String>| f[14] = "NaN".into()),
            ":3: `false_detections` is `NaN`",
        ),
        (
            "nan-delta",
            2,
            Box::new(|f: &mut Vec<String>| f[11] = "[0.5,NaN]".into()),
            ":2: `motor_deltas` is `[0.5,NaN]`: not a JSON array of finite numbers",
        ),
        ("few-fields", 3, Box::new(|f: &mut Vec<String>| f.truncate(10)), ":3: 10 fields, expected 20"),
        ("seed", 2, Box::new(|f: &mut Vec<String>| f[7] = "3".into()), ":2: `seed` is 3: outside 1..=2"),
        (
            "key-column",
            2,
            Box::new(|f: &mut Vec<String>| f[4] = "20".into()),
            ":2: `robots` is `20`, but the key `aapd/gpf-open-n10/tp",
        ),
        (
            "other-shard",
            2,
            Box::new(|f: &mut Vec<String>| f[7] = "1".into()),
            ":2: trial aapd/gpf-open-n10/tp seed 1 belongs to shard 1/2",
        ),
    ];
    for (name, line, edit, says) in cases {
        let bad = dir.path().join(name);
        with_line(&s2, &bad, line, edit);
        let file = format!("{}{says}", s(&bad.join("trials.csv")));
        assert_refused(&merge(&[&s1, &bad], &out, &[]), &out, &[&file]);
    }
}

#[test]
fn shards_of_another_campaign_or_version_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, s1, s2) = campaign(dir.path());
    let out = dir.path().join("m");
    let manifest = std::fs::read_to_string(s2.join("campaign.json")).unwrap();
    for (name, from, to, says) in [
        (
            "version",
            "\"swarm_version\": \"0.1.0\"",
            "\"swarm_version\": \"0.0.9\"",
            ":8: `swarm_version` is 0.0.9",
        ),
        ("commit", "\"git_commit\": \"", "\"git_commit\": \"0ther", ":9: `git_commit` is 0ther"),
        ("replicates", "\"replicates\": 2", "\"replicates\": 3", ":5: `replicates` is 3"),
        ("duration", "\"duration_s\": 10.0", "\"duration_s\": 20.0", ":6: `duration_s` is 20"),
        ("experiments", "\"aapd-deltas\"", "\"table-bases\"", ":2: `experiments` is table-bases"),
    ] {
        assert!(manifest.contains(from), "{manifest}");
        let other = dir.path().join(name);
        std::fs::create_dir_all(&other).unwrap();
        std::fs::write(other.join("campaign.json"), manifest.replace(from, to)).unwrap();
        std::fs::copy(s2.join("trials.csv"), other.join("trials.csv")).unwrap();
        let file = format!("{}{says}", s(&other.join("campaign.json")));
        assert_refused(&merge(&[&s1, &other], &out, &[]), &out, &[&file, "only the shards of one campaign"]);
    }
    // a shard beside the whole campaign: one is sharded, the other not
    assert_refused(&merge(&[&s1, &whole], &out, &[]), &out, &["`shard` is absent (not a shard)"]);
}

#[test]
fn every_manifest_names_the_version_and_commit_and_a_folder_from_before_them_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, s1, _) = campaign(dir.path());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("campaign.json")).unwrap()).unwrap();
    assert_eq!(v["swarm_version"], env!("CARGO_PKG_VERSION"));
    let commit = v["git_commit"].as_str().unwrap();
    assert!(
        commit == "unknown" || (commit.len() == 40 && commit.bytes().all(|b| b.is_ascii_hexdigit())),
        "{commit}"
    );
    // a folder as an older swarm left it: `version`, no commit
    let old = dir.path().join("old");
    std::fs::create_dir_all(&old).unwrap();
    let manifest = std::fs::read_to_string(s1.join("campaign.json")).unwrap();
    let before: String = manifest
        .lines()
        .filter(|l| !l.contains("\"git_commit\""))
        .map(|l| l.replace("\"swarm_version\"", "\"version\"").replace("\"0.1.0\",", "\"0.1.0\""))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(old.join("campaign.json"), before).unwrap();
    let out = dir.path().join("m");
    assert_refused(
        &merge(&[&s1, &old], &out, &[]),
        &out,
        &["swarm 0.1.0 (commit not recorded)", "new folder"],
    );
    // nor is it resumed
    let mut args = CAMPAIGN.to_vec();
    args.extend(["--shard", "1/2", "--out", s(&old)]);
    let o = swarm(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("swarm 0.1.0 (commit not recorded)"), "{}", stderr(&o));
}
