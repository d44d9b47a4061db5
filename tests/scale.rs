//! The scaling and communication-load study: the analytic model against real ipc runs,
//! and `swarm scale` end to end.

use crate::support::*;
use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel};
use swarm_protocol::Exchange;
use swarm_studies::scale::measure::compare_ipc;
use swarm_studies::scale::model::{run_model, window_ticks, Hearing};

/// The world's radio marks of a run, from an in-process run of the same trial.
fn hearing(s: &swarm_protocol::Scenario, seed: u64) -> Hearing {
    let figures = swarm_orchestrator::inproc::run(s, seed).unwrap().figures();
    Hearing { others_heard: figures.others_heard }
}

#[test]
fn the_analytic_model_gives_the_measured_counts_exactly() {
    for (exchange, range) in [(Exchange::Global, 5.0), (Exchange::Local, 2.5)] {
        let mut s = scenario(6, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
        s.detector.kind = DetectorKind::Aapd;
        s.trial.duration_s = 110.0; // 660 ticks: windows at ticks 299 and 599
        s.communication.exchange = exchange;
        s.communication.range_m = range;
        assert_eq!(window_ticks(&s), vec![299, 599]);
        let h = if exchange == Exchange::Global { Hearing::global(6, s.ticks()) } else { hearing(&s, 12) };
        let model = run_model(&s, &h);
        let r = ipc_trial(&s, 12);
        let c = r.communication.as_ref().unwrap();
        assert!(c.deaths.is_empty());
        assert_eq!(compare_ipc(&model, c), "", "{exchange:?}");
        // the numbers themselves, for the global run, from the protocol alone
        if exchange == Exchange::Global {
            assert_eq!(model.observations.messages, 6 * 660);
            assert_eq!(model.commands.messages, 6 * 661);
            assert_eq!(model.beacons_delivered.messages, 6 * 5 * 659);
            assert_eq!(model.windows_delivered.messages, 2 * 6 * 5);
            assert_eq!(c.delivered.windows, 60);
        } else {
            // a 2.5 m radio in a 10 m arena hears fewer than all the others
            assert!(c.delivered.beacons < 6 * 5 * 659 && c.delivered.beacons > 0, "{:?}", c.delivered);
        }
        // bytes follow from the sizes
        let window_bytes = c.services.iter().filter(|x| x.service == "swarm/peer/board/*/window");
        assert_eq!(window_bytes.map(|x| x.bytes).sum::<u64>(), model.windows.bytes);
        assert_eq!(model.windows.bytes, 12 * std::mem::size_of::<swarm_protocol::BehaviouralWindow>() as u64);
        assert!(c.shared_memory.allocated_bytes > 0 && c.shared_memory.resident_bytes > 0);
        // (touched can exceed reserved: tmpfs counts whole pages of small files)
    }
}

/// Every CSV of the study loads in Python with numeric columns numeric.
fn assert_tidy_study_csvs(out: &std::path::Path, trade: &str) {
    for (f, numeric) in [
        ("scale.csv", &["n", "seed", "range_m", "real_time_factor", "tick_p50_us", "wall_s"][..]),
        ("trade-off.csv", &["n", "arena_scale", "motor_delta_median", "false_per_robot_hour", "trials"]),
        ("policy-trials.csv", &["seed", "total_resources", "detections"]),
    ] {
        crate::tidy::assert_tidy_csv(&out.join(f), numeric);
    }
    assert!(!trade.contains(" 0.") && trade.contains("\"["), "lists are JSON arrays: {trade}");
}

#[test]
fn the_study_command_produces_every_output_and_resumes() {
    let dir = scratch("scale");
    let out = dir.join("study");
    let doc = dir.join("docs").join("COMMUNICATION.md");
    let args = [
        "scale",
        "--robots",
        "3,5",
        "--seeds",
        "1",
        "--duration",
        "60",
        "--range",
        "3",
        "--trade-off-robots",
        "5",
        "--trade-off-seeds",
        "1",
        "--trade-off-duration",
        "120",
        "--out",
        out.to_str().unwrap(),
        "--doc",
        doc.to_str().unwrap(),
        "--no-progress",
    ];
    let o = swarm(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("8 grid points (8 with the model's counts exact)"), "{stdout}");
    for f in
        ["scale.csv", "trade-off.csv", "scale.md", "scale.png", "scale.svg", "trade-off.png", "trade-off.svg"]
    {
        let p = out.join(f);
        assert!(
            std::fs::metadata(&p).map(|m| m.len() > 100).unwrap_or(false),
            "{} missing or empty",
            p.display()
        );
    }
    image::open(out.join("scale.png")).expect("a PNG");
    // 2 sizes x 2 transports x 2 policies, one seed each
    let csv = std::fs::read_to_string(out.join("scale.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8, "{csv}");
    assert!(csv.lines().skip(1).all(|l| l.contains(",true,")), "every row agrees with the model: {csv}");
    let trade = std::fs::read_to_string(out.join("trade-off.csv")).unwrap();
    // 2 policies x 2 suppression variants (the paper's sum, heard)
    assert_eq!(trade.lines().count(), 1 + 4, "{trade}");
    assert!(trade.contains("local-3m heard"), "{trade}");
    assert_tidy_study_csvs(&out, &trade);
    let md = std::fs::read_to_string(&doc).unwrap();
    for needle in [
        "## Findings",
        "## Trade-off",
        "## Growth exponents",
        "## Model against measurement",
        "swarm scale --robots 3,5",
    ] {
        assert!(md.contains(needle), "COMMUNICATION.md lacks {needle}");
    }
    // figures are linked relative to the document, never by this machine's paths
    assert!(md.contains("](../study/scale.png)"), "{md}");
    assert!(!md.contains(&format!("]({}", dir.to_str().unwrap())), "{md}");

    // a rerun finds every point on record and runs none
    let before = std::fs::read_to_string(out.join("points.jsonl")).unwrap();
    let o = swarm(&args);
    assert!(o.status.success());
    assert_eq!(std::fs::read_to_string(out.join("points.jsonl")).unwrap(), before);

    // bad input names the flag and the accepted range, and runs nothing
    let o = swarm(&["scale", "--robots", "0,5", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--robots") && err.contains("[1, 10000]"), "{err}");
    let o = swarm(&["scale", "--range", "-1", "--out", out.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--range"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_interrupted_study_keeps_every_finished_point_and_a_rerun_finishes_it() {
    use std::os::unix::process::ExitStatusExt;
    let dir = scratch("scale-interrupt");
    let out = dir.join("study");
    let args = [
        "scale",
        "--robots",
        "5",
        "--transport",
        "ipc",
        "--exchange",
        "global",
        "--seeds",
        "24",
        "--duration",
        "60",
        "--no-trade-off",
        "--no-progress",
        "--out",
        out.to_str().unwrap(),
    ];
    let store = out.join("points.jsonl");
    let lines = || std::fs::read_to_string(&store).map(|s| s.lines().count()).unwrap_or(0);
    let mut child = std::process::Command::new(swarm_bin())
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while lines() < 2 && start.elapsed() < std::time::Duration::from_secs(120) {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // SAFETY: a plain kill(2) of our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    // stopped in order during an ipc trial (130), or by the default action between them
    assert!(status.code() == Some(130) || status.signal() == Some(libc::SIGINT), "{status:?}");
    let kept = lines();
    assert!((2..24).contains(&kept), "{kept} points kept of 24");
    let text = std::fs::read_to_string(&store).unwrap();
    assert!(
        text.lines().all(|l| serde_json::from_str::<serde_json::Value>(l).is_ok()),
        "a torn line: {text}"
    );
    // the rerun runs only what is missing
    let o = swarm(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&store).unwrap();
    let mut seeds: Vec<u64> = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["seed"].as_u64().unwrap())
        .collect();
    seeds.sort_unstable();
    assert_eq!(seeds, (1..=24).collect::<Vec<u64>>());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_in_process_grid_runs_past_what_ipc_runs() {
    let dir = scratch("scale-inproc-large");
    let out = dir.join("study");
    let o = swarm(&[
        "scale",
        "--transport",
        "inproc",
        "--robots",
        "1500",
        "--exchange",
        "global",
        "--seeds",
        "1",
        "--duration",
        "1",
        "--no-trade-off",
        "--no-progress",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("points.jsonl")).unwrap();
    let points: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(points.len(), 1, "{text}");
    let p = &points[0];
    assert_eq!(
        (p["n"].as_u64(), p["transport"].as_str(), p["ticks"].as_u64()),
        (Some(1500), Some("inproc"), Some(6))
    );
    let rtf = p["real_time_factor"].as_f64().unwrap();
    assert!(rtf.is_finite() && rtf > 0.0, "{rtf}");
    // everyone hears everyone, and the deliveries are the model's
    assert_eq!(p["neighbours"].as_f64(), Some(1499.0));
    assert_eq!(p["model_exact"].as_bool(), Some(true), "{p}");
    let csv = std::fs::read_to_string(out.join("scale.csv")).unwrap();
    assert!(csv.lines().nth(1).is_some_and(|l| l.starts_with("inproc,global,,1500,1,")), "{csv}");
    let md = std::fs::read_to_string(out.join("COMMUNICATION.md")).unwrap();
    assert!(md.contains("Largest swarm in process: N = 1500."), "{md}");
    assert!(
        !md.contains("ipc runs") && !md.contains("agent processes"),
        "no ipc finding without ipc points: {md}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// A point of `swarm scale --domains 1,2`'s record: over 2 domains, its gateways' frames
/// and every other count the model's, its results the in-process trial's, and it sits
/// beside its run in one domain.
fn assert_split_point(p: &serde_json::Value) {
    let s = &p["split"];
    assert_eq!(s["domains"].as_u64(), Some(2));
    assert_eq!(s["model_exact"].as_bool(), Some(true), "the gateways' frames are the model's: {p}");
    assert_eq!(p["model_exact"].as_bool(), Some(true), "{p}");
    assert_eq!(p["equals_inproc"].as_bool(), Some(true), "{p}");
    assert_eq!(s["bridged"], s["model"]);
    let bridged = s["bridged"]["bytes"].as_u64().unwrap();
    let parts = s["boards"]["bytes"].as_u64().unwrap() + s["control"]["bytes"].as_u64().unwrap();
    assert!(bridged > 0 && parts > 0 && parts < bridged, "{s}");
    assert_eq!(s["gateways"].as_array().map(Vec::len), Some(2), "{s}");
    let one = &s["one_domain"];
    assert!(one["tick_p50_us"].as_f64().is_some_and(|x| x > 0.0), "beside its one-domain run: {s}");
    let added = s["added_tick_p50_us"].as_f64().unwrap();
    let want = p["tick_p50_us"].as_f64().unwrap() - one["tick_p50_us"].as_f64().unwrap();
    assert!((added - want).abs() < 1e-9, "{s}");
}

#[test]
fn a_study_over_domains_puts_each_split_run_beside_its_run_in_one_domain() {
    let dir = scratch("scale-domains");
    let out = dir.join("study");
    let doc = out.join("COMMUNICATION.md");
    let args = |domains: &'static str| {
        let mut a = vec!["scale", "--robots", "6", "--transport", "ipc", "--exchange", "global,local"];
        a.extend([
            "--range",
            "3",
            "--seeds",
            "1",
            "--duration",
            "10",
            "--no-trade-off",
            "--domains",
            domains,
        ]);
        a.extend(["--out", out.to_str().unwrap(), "--doc", doc.to_str().unwrap(), "--no-progress"]);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |domains| {
        let a = args(domains);
        let o = swarm(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run("1,2");
    let text = std::fs::read_to_string(out.join("points.jsonl")).unwrap();
    let points: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    // each policy's one-domain run, then its run over 2 domains
    assert_eq!(points.len(), 4, "{text}");
    let split: Vec<&serde_json::Value> = points.iter().filter(|p| p.get("split").is_some()).collect();
    assert_eq!(split.len(), 2, "{text}");
    split.iter().for_each(|p| assert_split_point(p));
    // the one-domain grid's outputs hold the one-domain runs only; the split runs have theirs
    let scale_csv = std::fs::read_to_string(out.join("scale.csv")).unwrap();
    assert_eq!(scale_csv.lines().count(), 1 + 2, "{scale_csv}");
    let domains_csv = std::fs::read_to_string(out.join("domains.csv")).unwrap();
    assert_eq!(domains_csv.lines().count(), 1 + 2, "{domains_csv}");
    crate::tidy::assert_tidy_csv(
        &out.join("domains.csv"),
        &["n", "domains", "bridged_bytes", "added_tick_p50_us"],
    );
    let md = std::fs::read_to_string(&doc).unwrap();
    for needle in [
        "## Across domains",
        "equal the load model's in 2 of 2 split runs; the results of 2 of them equal",
        "| global | 6 | 1 |",
        "| local-3m | 6 | 2 |",
    ] {
        assert!(md.contains(needle), "COMMUNICATION.md lacks {needle}: {md}");
    }
    let row = md.lines().find(|l| l.starts_with("| global | 6 | 2 |")).unwrap();
    assert!(row.ends_with("| yes | yes |"), "{row}");
    assert!(std::fs::read_to_string(out.join("scale.md")).unwrap().contains("## Across domains"));

    // with one domain the same folder gives the study without splits: nothing runs, and
    // its outputs are those of the one-domain runs alone
    run("1");
    assert_eq!(std::fs::read_to_string(out.join("points.jsonl")).unwrap(), text);
    assert_eq!(std::fs::read_to_string(out.join("scale.csv")).unwrap(), scale_csv);
    let md = std::fs::read_to_string(&doc).unwrap();
    assert!(!md.contains("Across domains") && !md.contains("domains.csv"), "{md}");
    assert!(!std::fs::read_to_string(out.join("scale.md")).unwrap().contains("Across domains"));
    std::fs::remove_dir_all(dir).unwrap();
}
