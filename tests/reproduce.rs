//! `swarm reproduce` and `swarm merge` end to end, on tiny campaigns (short trials).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::{scratch, swarm, swarm_bin};
use swarm_studies::campaign::report::CLAIMS;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("trials.csv"))
        .unwrap_or_default()
        .lines()
        .skip(1)
        .filter(|l| swarm_studies::campaign::store::TrialRow::parse(l).is_some())
        .map(String::from)
        .collect()
}

/// Every output file of a campaign folder, relative, sorted.
fn outputs(dir: &Path) -> Vec<String> {
    let mut v = vec!["trials.csv".to_string(), "REPORT.md".to_string()];
    for sub in ["tables", "figures"] {
        let mut names: Vec<String> = std::fs::read_dir(dir.join(sub))
            .unwrap()
            .map(|e| format!("{sub}/{}", e.unwrap().file_name().to_str().unwrap()))
            .collect();
        names.sort();
        v.extend(names);
    }
    v
}

fn assert_same_outputs(a: &Path, b: &Path) {
    let (fa, fb) = (outputs(a), outputs(b));
    assert_eq!(fa, fb, "the same files");
    for f in fa {
        let (x, y) = (std::fs::read(a.join(&f)).unwrap(), std::fs::read(b.join(&f)).unwrap());
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
}

fn ok(args: &[&str]) -> String {
    let out = swarm(args);
    assert!(out.status.success(), "swarm {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count()
}

#[test]
fn a_tiny_campaign_writes_every_table_figure_and_claim() {
    let dir = scratch("reproduce-all");
    let out = dir.join("out");
    ok(&["reproduce", "all", "--replicates", "2", "--duration", "20", "--out", s(&out), "--no-progress"]);
    // 84 Table Bases scenarios, 216 of the sweep, 24 AAPD per suppression (the paper's
    // sum and the best variant), 120 of aapd-sizes; 2 seeds each.
    assert_eq!(rows(&out).len(), (84 + 216 + 48 + 120) * 2);
    let t = out.join("tables");
    assert_eq!(lines(&t.join("table-bases.csv")), 1 + 84);
    assert_eq!(lines(&t.join("d0-sweep.csv")), 1 + 216);
    assert_eq!(lines(&t.join("table-aapd.csv")), 1 + 12);
    assert_eq!(lines(&t.join("table-aapd-heard.csv")), 1 + 12);
    assert_eq!(lines(&t.join("aapd-deltas.csv")), 1 + 2);
    assert_eq!(lines(&t.join("aapd-deltas-heard.csv")), 1 + 2);
    // 3 variants x (16 global setups + 4 local).
    assert_eq!(lines(&t.join("aapd-sizes.csv")), 1 + 60);
    let bases = std::fs::read_to_string(t.join("table-bases.md")).unwrap();
    for label in ["GPF open N=5", "LPF constrained N=20", "| motor-60 |", "| sensor-20 |"] {
        assert!(bases.contains(label), "table-bases.md lacks {label}");
    }
    for stem in ["d0-sweep", "aapd-deltas", "aapd-compare", "aapd-sizes"] {
        let png = std::fs::read(out.join(format!("figures/{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png is a PNG");
        let svg = std::fs::read_to_string(out.join(format!("figures/{stem}.svg"))).unwrap();
        assert!(svg.trim_start().starts_with("<svg") || svg.starts_with("<?xml"), "{stem}.svg is SVG");
        assert!(svg.trim_end().ends_with("</svg>"));
    }
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    for claim in CLAIMS {
        assert!(report.contains(claim), "REPORT.md lacks the claim {claim:?}");
    }
    for link in [
        "figures/d0-sweep.png",
        "figures/aapd-deltas.png",
        "figures/aapd-compare.png",
        "figures/aapd-sizes.png",
    ] {
        assert!(report.contains(link), "REPORT.md does not embed {link}");
    }
    // every CSV loads in Python with numeric columns numeric, the key in columns
    let trials = out.join("trials.csv");
    crate::tidy::assert_tidy_csv(
        &trials,
        &["robots", "seed", "total_resources", "detections", "replacements"],
    );
    let text = std::fs::read_to_string(&trials).unwrap();
    assert!(text.starts_with("key,experiment,algorithm,arena,robots,variant,d0,seed,"), "{}", &text[..200]);
    assert!(
        text.contains("\nd0/lpf-constrained-n10/tp/0.1,d0,lpf,constrained,10,tp,0.1,1,"),
        "the key in columns"
    );
    for (table, numeric) in [
        ("table-bases", &["robots", "ours_R", "paper_R", "ours_R_star", "paper_R_star", "trials"][..]),
        ("d0-sweep", &["robots", "d0", "median_resources_per_robot", "median_total"]),
        ("table-aapd", &["robots", "median_T_P", "best_d0", "ours_vs_T_R_pct", "paper_vs_best_T_R_star_pct"]),
        ("table-aapd-heard", &["ours_vs_T_R_pct", "paper_vs_T_R_pct"]),
        ("aapd-deltas", &["detections", "q1", "median", "q3", "paper_median"]),
        ("aapd-deltas-heard", &["q1", "median"]),
        ("aapd-sizes", &["robots", "motor_q1", "sensor_median", "false_per_10_robot_hours"]),
    ] {
        crate::tidy::assert_tidy_csv(&t.join(format!("{table}.csv")), numeric);
    }
    // A rerun finds everything done.
    let again =
        ok(&["reproduce", "all", "--replicates", "2", "--duration", "20", "--out", s(&out), "--no-progress"]);
    assert!(again.starts_with("0 trials run, 936 already on record"), "{again}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// The paper's sum flags every healthy robot of a five-robot swarm at its first update
/// (50 s; the sensor repertoire at least, since under LPF `X_M` needs all five free to
/// move); both normalised variants flag none, in any algorithm or arena.
#[test]
fn aapd_sizes_shows_the_papers_sum_failing_at_five_robots_and_the_normalised_variants_not() {
    let dir = scratch("reproduce-sizes");
    let out = dir.join("out");
    ok(&[
        "reproduce",
        "aapd-sizes",
        "--replicates",
        "1",
        "--duration",
        "60",
        "--out",
        s(&out),
        "--no-progress",
    ]);
    let csv = std::fs::read_to_string(out.join("tables/aapd-sizes.csv")).unwrap();
    let mut header = csv.lines().next().unwrap().split(',');
    let col = |name: &str| header.clone().position(|h| h == name).unwrap();
    let (variant, exchange, robots, detections) =
        (col("suppression"), col("exchange"), col("robots"), col("fault_free_detections"));
    header.next();
    let mut checked = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[robots] != "5" || f[exchange] != "global" {
            continue;
        }
        let n: u64 = f[detections].parse().unwrap();
        match f[variant] {
            "sum" => assert!((5..=10).contains(&n), "{line}"),
            _ => assert_eq!(n, 0, "{line}"),
        }
        checked += 1;
    }
    assert_eq!(checked, 3 * 4, "every variant in every algorithm and arena at N = 5");
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("the detector across swarm sizes"), "REPORT.md explains the sum's scaling");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_killed_campaign_resumes_where_it_stopped_and_ends_as_an_uninterrupted_one() {
    let dir = scratch("reproduce-resume");
    let (killed, whole) = (dir.join("killed"), dir.join("whole"));
    let args = |out: &Path| -> Vec<String> {
        [
            "reproduce",
            "table-bases",
            "d0-sweep",
            "--replicates",
            "2",
            "--duration",
            "90",
            "--jobs",
            "1",
            "--no-progress",
            "--out",
            s(out),
        ]
        .iter()
        .map(|a| a.to_string())
        .collect()
    };
    let total = (84 + 216) * 2;
    let mut child = Command::new(swarm_bin())
        .args(args(&killed))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while rows(&killed).len() < 40 {
        assert!(started.elapsed() < Duration::from_secs(60), "the campaign never got going");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    let before = rows(&killed);
    assert!(before.len() < total, "the campaign finished before it was killed; make it longer");
    let out = Command::new(swarm_bin()).args(args(&killed)).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    let want = format!("{} trials run, {} already on record, 0 failed", total - before.len(), before.len());
    assert!(stdout.starts_with(&want), "expected {want:?}, got {stdout:?}");
    let after = rows(&killed);
    assert_eq!(after.len(), total);
    for row in &before {
        assert!(after.contains(row), "a finished trial changed: {row}");
    }
    let out = Command::new(swarm_bin()).args(args(&whole)).output().unwrap();
    assert!(out.status.success());
    assert_same_outputs(&killed, &whole);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn merged_shards_equal_an_unsharded_run() {
    let dir = scratch("reproduce-shards");
    let common = [
        "table-bases",
        "aapd-deltas",
        "--replicates",
        "2",
        "--duration",
        "30",
        "--no-progress",
        "--jobs",
        "1",
    ];
    let whole = dir.join("whole");
    let mut args: Vec<&str> = vec!["reproduce"];
    args.extend(common);
    args.extend(["--out", s(&whole)]);
    ok(&args);
    let shards: Vec<_> = (1..=3).map(|k| dir.join(format!("shard{k}"))).collect();
    let mut sizes = 0;
    for (k, shard) in shards.iter().enumerate() {
        let spec = format!("{}/3", k + 1);
        let mut args: Vec<&str> = vec!["reproduce"];
        args.extend(common);
        args.extend(["--shard", &spec, "--out", s(shard)]);
        let stdout = ok(&args);
        assert!(stdout.contains("swarm merge"), "{stdout}");
        assert!(!shard.join("REPORT.md").exists(), "a shard writes only its trials");
        sizes += rows(shard).len();
    }
    assert_eq!(sizes, (84 + 2) * 2, "the shards are disjoint and cover the campaign");
    let merged = dir.join("merged");
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(shards.iter().map(|p| s(p)));
    args.extend(["--out", s(&merged)]);
    ok(&args);
    assert_same_outputs(&merged, &whole);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_campaign_input_exits_2() {
    let dir = scratch("reproduce-bad");
    let out = dir.join("o");
    for (args, says) in [
        (vec!["--transport", "tcp"], "inproc"),
        (vec!["--replicates", "0"], "--replicates"),
        (vec!["--replicates", "1001"], "learning"),
        (vec!["--jobs", "0"], "--jobs"),
        (vec!["--duration", "-1"], "duration"),
        (vec!["--shard", "4/3"], "K/N"),
    ] {
        let mut a = vec!["reproduce", "table-bases", "--out", s(&out)];
        a.extend(&args);
        let r = swarm(&a);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // A folder of another trial length is refused rather than mixed.
    ok(&[
        "reproduce",
        "aapd-deltas",
        "--replicates",
        "1",
        "--duration",
        "10",
        "--out",
        s(&out),
        "--no-progress",
    ]);
    let r = swarm(&["reproduce", "aapd-deltas", "--replicates", "1", "--duration", "20", "--out", s(&out)]);
    assert_eq!(r.status.code(), Some(2));
    let r = swarm(&["merge", s(&dir.join("nothing")), "--out", s(&dir.join("m"))]);
    assert_eq!(r.status.code(), Some(2));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_campaign_over_ipc_gives_the_inproc_campaign() {
    // The AAPD deltas experiment: N = 10 with the detector's windows on the bus.
    let dir = scratch("reproduce-ipc");
    let (a, b) = (dir.join("inproc"), dir.join("ipc"));
    for (out, transport) in [(&a, "inproc"), (&b, "ipc")] {
        ok(&[
            "reproduce",
            "aapd-deltas",
            "--replicates",
            "1",
            "--duration",
            "60",
            "--jobs",
            "1",
            "--transport",
            transport,
            "--out",
            s(out),
            "--no-progress",
        ]);
    }
    assert_same_outputs(&a, &b);
    std::fs::remove_dir_all(dir).unwrap();
}
