//! Tidy outputs (issue 13, item 3): every CSV the project writes loads with Python's `csv`
//! module with numeric columns numeric (no `-`, `--` or `+450` placeholders, no float
//! noise such as `0.5275000000000001`, lists as JSON arrays); `swarm run --csv` and
//! `swarm export --csv` give one row per robot and per robot per tick; `--out -` writes
//! standard output; the results JSON reads per robot as the README's `pd.json_normalize`
//! one-liner expects, and names the version and commit that wrote it.

use std::path::Path;

use crate::support::*;

/// Checks `path` with Python's csv module: at least one row; every row as long as the
/// header; a column whose filled cells hold any number holds only numbers (an empty cell
/// is a missing value); each of `numeric` is such a column; no float cell carries more
/// than 10 significant digits; every cell that opens with `[` is a JSON array.
pub fn assert_tidy_csv(path: &Path, numeric: &[&str]) {
    const CHECK: &str = r#"
import csv, json, re, sys
path, numeric = sys.argv[1], [c for c in sys.argv[2].split(",") if c]
with open(path, newline="") as f:
    rows = list(csv.reader(f))
header, body = rows[0], rows[1:]
problems = []
if not body:
    problems.append("no rows")
NUM = re.compile(r"^-?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?$")
for i, r in enumerate(body):
    if len(r) != len(header):
        problems.append(f"row {i + 2}: {len(r)} cells, header has {len(header)}")
for j, col in enumerate(header):
    cells = [r[j] for r in body if j < len(r) and r[j] != ""]
    nums = [c for c in cells if NUM.match(c)]
    others = sorted(set(cells) - set(nums))
    if (nums or col in numeric) and others:
        problems.append(f"column {col}: numbers mixed with {others[:3]}")
    for c in nums:
        if "." in c and len(re.sub(r"[^0-9]", "", c.split("e")[0].split("E")[0]).strip("0")) > 10:
            problems.append(f"column {col}: float noise {c}")
            break
    for c in cells:
        if c.startswith("["):
            try:
                assert isinstance(json.loads(c), list)
            except Exception:
                problems.append(f"column {col}: {c[:40]} is not a JSON array")
                break
missing = [c for c in numeric if c not in header]
if missing:
    problems.append(f"no columns {missing}")
print("\n".join(problems))
sys.exit(1 if problems else 0)
"#;
    let o = std::process::Command::new("python3")
        .args(["-c", CHECK, path.to_str().unwrap(), &numeric.join(",")])
        .output()
        .expect("python3 runs (scripts/install-test-deps.sh installs it)");
    assert!(
        o.status.success(),
        "{} is not tidy:\n{}{}",
        path.display(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn ok(args: &[&str]) -> std::process::Output {
    let o = swarm(args);
    assert!(o.status.success(), "swarm {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn the_checker_refuses_placeholders_noise_and_packed_lists() {
    let dir = scratch("tidy-checker");
    for (name, text) in [
        ("dash.csv", "a,b\n1,x\n-,y\n"),
        ("plus.csv", "a\n+450\n3\n"),
        ("noise.csv", "a\n0.5275000000000001\n"),
        ("packed.csv", "a\n\"0.445 0.8625\"\n"),
        ("short.csv", "a,b\n1\n"),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let r = std::panic::catch_unwind(|| assert_tidy_csv(&p, &["a"]));
        assert!(r.is_err(), "{name} passed the check");
    }
    let good = dir.join("good.csv");
    std::fs::write(&good, "a,b,c\n1,x,\"[1,2]\"\n,y,\"[]\"\n2.5,z,\"[0.1]\"\n").unwrap();
    assert_tidy_csv(&good, &["a"]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn run_writes_one_csv_row_per_robot_and_the_json_reads_per_robot() {
    let dir = scratch("tidy-run");
    let (csv, json) = (dir.join("robots.csv"), dir.join("r.json"));
    let args = [
        "run",
        "--transport",
        "inproc",
        "--robots",
        "4",
        "--duration",
        "30",
        "--degrade-all",
        "0.05:0.15",
        "--detector",
        "ideal",
        "--resolution",
        "predictive",
        "--seed",
        "2",
    ];
    let mut a = args.to_vec();
    a.extend(["--csv", s(&csv), "--out", s(&json)]);
    let o = ok(&a);
    assert!(String::from_utf8_lossy(&o.stdout).contains("per-robot table written to"));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("GPF, open arena, N=4"),
        "the summary names the setup"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 4);
    assert!(text.starts_with("seed,slot,resources,afflicted,d_l,d_r,d_s,"), "{text}");
    assert_tidy_csv(
        &csv,
        &["seed", "slot", "resources", "d_l", "d_r", "d_s", "energy_used", "motor_failed_at_s"],
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    // pd.json_normalize(results, record_path="robots", meta=["seed", ...]): robots is a
    // list of flat records with nested objects (which json_normalize flattens)
    let robots = v["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 4);
    for (i, r) in robots.iter().enumerate() {
        assert_eq!(r["slot"], i as u64);
        assert!(r["final_coefficients"]["d_l"].is_number() && r["resources"].is_number(), "{r}");
        let line = text.lines().nth(i + 1).unwrap();
        assert!(line.starts_with(&format!("2,{i},{},", r["resources"])), "{line} vs {r}");
    }
    for meta in ["seed", "total_resources", "swarm_version", "git_commit"] {
        assert!(v[meta].is_number() || v[meta].is_string(), "{meta}: {}", v[meta]);
    }
    assert_eq!(v["swarm_version"], env!("CARGO_PKG_VERSION"));
    // --out - and --csv - write standard output; the summary goes to stderr
    let mut a = args.to_vec();
    a.extend(["--out", "-"]);
    let o = ok(&a);
    let piped: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is the results JSON");
    assert_eq!(piped, v);
    assert!(String::from_utf8_lossy(&o.stderr).contains("total"), "the summary is on stderr");
    let mut a = args.to_vec();
    a.extend(["--csv", "-", "-q"]);
    assert_eq!(String::from_utf8(ok(&a).stdout).unwrap(), text);
    let mut a = args.to_vec();
    a.extend(["--csv", "-", "--out", "-"]);
    let o = swarm(&a);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("already writes standard output"));
    assert!(!Path::new("-").exists(), "no file named -");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn export_writes_one_row_per_robot_per_tick_and_dash_is_stdout_or_refused() {
    let dir = scratch("tidy-export");
    let (mcap, csv) = (dir.join("r.mcap"), dir.join("ticks.csv"));
    ok(&["run", "-q", "--robots", "3", "--duration", "5", "--record", s(&mcap)]);
    ok(&["export", s(&mcap), "--csv", s(&csv)]);
    let text = std::fs::read_to_string(&csv).unwrap();
    // 5 s of 1/6 s ticks, and the frame before the first tick
    let rows = text.lines().count() - 1;
    assert!(rows == 3 * 30 || rows == 3 * 31, "{rows} rows");
    assert!(text.starts_with("tick,t,slot,state,x,y,theta,"), "{text}");
    assert_tidy_csv(
        &csv,
        &["tick", "t", "slot", "x", "y", "theta", "v", "omega", "d_l", "d_r", "d_s", "range"],
    );
    let o = ok(&["export", s(&mcap), "--csv", "-"]);
    assert_eq!(String::from_utf8(o.stdout).unwrap(), text);
    // replay to standard output; --html still works; render and folders refuse -
    let o = ok(&["replay", s(&mcap), "--out", "-"]);
    assert!(String::from_utf8_lossy(&o.stdout).trim_start().starts_with("<!"), "an HTML page");
    ok(&["replay", s(&mcap), "--html", s(&dir.join("r.html"))]);
    assert!(dir.join("r.html").is_file());
    for args in [
        vec!["render", s(&mcap), "--out", "-"],
        vec!["run", "--record", "-"],
        vec!["reproduce", "table-bases", "--out", "-"],
        vec!["merge", s(&dir), "--out", "-"],
        vec!["scale", "--out", "-"],
    ] {
        let o = swarm(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("got - (standard output)"), "{args:?}");
    }
    assert!(!Path::new("-").exists(), "no file named -");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn quiet_and_no_progress_are_global_and_completions_and_man_print() {
    // -q and --no-progress before or after the subcommand
    for args in [
        vec!["-q", "run", "--transport", "inproc", "--robots", "2", "--duration", "5"],
        vec!["run", "--transport", "inproc", "--robots", "2", "--duration", "5", "-q", "--no-progress"],
    ] {
        let out = String::from_utf8(ok(&args).stdout).unwrap();
        assert_eq!(out.lines().count(), 1, "{args:?}: {out}");
    }
    let help = String::from_utf8(ok(&["reproduce", "--help"]).stdout).unwrap();
    assert!(help.contains("--no-progress") && help.contains("--quiet"), "{help}");
    for shell in ["bash", "zsh", "fish"] {
        let o = ok(&["completions", shell]);
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(text.contains("reproduce") && text.contains("no-progress"), "{shell}");
        if shell == "bash" {
            let top = text.lines().find(|l| l.contains("opts=\"-")).unwrap();
            assert!(
                top.contains("export") && !top.contains("__world"),
                "hidden subcommands not offered: {top}"
            );
        }
    }
    let man = String::from_utf8(ok(&["man"]).stdout).unwrap();
    assert!(man.starts_with(".ie") || man.contains(".TH swarm"), "{}", &man[..80.min(man.len())]);
    for sub in ["swarm run", "swarm reproduce", "swarm merge", "\\-\\-transport"] {
        assert!(man.contains(sub), "the man page lacks {sub}");
    }
    let o = swarm(&["completions", "tcsh"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_committed_campaign_and_study_csvs_are_tidy() {
    let root = repo_root();
    let mut files = vec![root.join("docs/results/trials.csv")];
    for dir in ["docs/results/tables", "docs/communication"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "csv") {
                files.push(p);
            }
        }
    }
    assert!(files.len() >= 10, "{files:?}");
    for f in files {
        assert_tidy_csv(&f, &[]);
    }
}

#[test]
fn off_a_terminal_progress_is_a_plain_line_with_an_eta_unless_turned_off() {
    // stderr is a pipe here, as in a Slurm log; the interval is shortened for the test
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "--robots", "2", "--duration", "20"];
        args.extend(extra);
        let o = std::process::Command::new(swarm_bin())
            .args(&args)
            .env("SWARM_PROGRESS_EVERY_S", "0")
            .output()
            .unwrap();
        assert!(o.status.success());
        String::from_utf8(o.stderr).unwrap()
    };
    // in process, and over ipc, where the world process runs the ticks and reports them
    for transport in ["inproc", "ipc"] {
        let err = run(&["--transport", transport]);
        let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("progress: ")).collect();
        assert!(lines.len() >= 100, "{transport}: a line per tick at interval 0: {err}");
        assert!(
            lines[0].starts_with("progress: 1/120 ticks (1%),") && lines[0].contains("ETA"),
            "{}",
            lines[0]
        );
        assert!(lines.last().unwrap().starts_with("progress: 120/120 ticks (100%)"), "{transport}: {err}");
        for off in ["--no-progress", "-q"] {
            assert!(!run(&["--transport", transport, off]).contains("progress: "), "{transport} {off}");
        }
    }
    // a campaign too
    let dir = scratch("tidy-progress");
    let o = std::process::Command::new(swarm_bin())
        .args(["reproduce", "aapd-deltas", "--seeds", "1..=1", "--duration", "5", "--out", s(&dir.join("c"))])
        .env("SWARM_PROGRESS_EVERY_S", "0")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("progress: 2/2 trials (100%)"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::remove_dir_all(dir).unwrap();
}
