//! The `swarm` command line: defaults, config files and bad input.

use crate::support::*;
use swarm_protocol::Scenario;

fn assert_input_error(args: &[&str], must_mention: &[&str]) {
    let o = swarm(args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
    for m in must_mention {
        assert!(stderr.contains(m), "{args:?}: `{m}` not in: {stderr}");
    }
}

#[test]
fn bad_flags_exit_2_naming_the_field_and_the_accepted_values() {
    assert_input_error(&["run", "--robots", "0"], &["trial.robots", "--robots", "[1, 10000]"]);
    assert_input_error(&["run", "--duration", "-5"], &["trial.duration_s", "--duration", "(0, 86400]"]);
    assert_input_error(&["run", "--faults", "motor:1.5"], &["--faults", "SHARE 1.5 is outside [0, 1]"]);
    assert_input_error(&["run", "--faults", "motor:0.2:-0.1"], &["--faults", "outside [0, 1]"]);
    assert_input_error(&["run", "--degrade-all", "0.3:0.1"], &["--degrade-all", "PMIN"]);
    assert_input_error(&["run", "--algorithm", "xyz"], &["--algorithm", "gpf", "lpf"]);
    assert_input_error(&["run", "--arena", "maze"], &["--arena", "open", "constrained"]);
    assert_input_error(&["run", "--robots", "5000"], &["trial.robots"]);
    assert_input_error(&["run", "--d0", "1.5"], &["detector.d0", "--d0", "[0, 1]"]);
    assert_input_error(&["run", "--detector", "oracle"], &["--detector", "ideal", "aapd"]);
    assert_input_error(&["run", "--resolution", "reboot"], &["--resolution", "predictive", "reactive"]);
    assert_input_error(
        &["run", "--max-speed", "-2"],
        &["--max-speed", "0 (as fast as possible) or a number in [0.01, 1000000]"],
    );
    assert_input_error(&["run", "--agent-timeout-ms", "0"], &["--agent-timeout-ms", "[10, 3600000]"]);
    assert_input_error(&["run", "--transport", "tcp"], &["--transport", "ipc", "inproc"]);
    assert_input_error(&["run", "--suppression", "mean"], &["--suppression", "sum, swarm, heard"]);
}

#[test]
fn bad_config_files_exit_2_naming_the_field() {
    let dir = scratch("cli-config");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let malformed = write("malformed.toml", "[trial\nrobots = 3\n");
    assert_input_error(&["run", "--config", &malformed], &["malformed.toml", "TOML"]);
    let zero = write("zero.toml", "[trial]\nrobots = 0\n");
    assert_input_error(&["run", "--config", &zero], &["trial.robots", "[1, 10000]"]);
    let p = write("p.toml", "[degradation]\nfaults = { kind = \"sensor\", share = 0.5, p = 2.0 }\n");
    assert_input_error(&["run", "--config", &p], &["degradation.faults.p", "[0, 1]"]);
    let unknown = write("unknown.toml", "[foraging]\navoid_distanse = 0.4\n");
    assert_input_error(&["run", "--config", &unknown], &["foraging.avoid_distanse", "avoid_distance"]);
    let y = write("y.toml", "[detector]\nkind = \"aapd\"\nlearned_y = \"/nonexistent/y.json\"\n");
    assert_input_error(&["run", "--config", &y], &["detector.learned_y", "/nonexistent/y.json"]);
    let theta = write("theta.toml", "[detector]\ntheta_add = 2.0\n");
    assert_input_error(&["run", "--config", &theta], &["detector.theta_add", "(0, 1.5]"]);
    let reference = write("reference.toml", "[detector]\nreference_n = 1\n");
    assert_input_error(&["run", "--config", &reference], &["detector.reference_n", "[2, 1000]"]);
    let kind = write("kind.toml", "[trial]\narena = \"maze\"\n");
    assert_input_error(&["run", "--config", &kind], &["open", "constrained"]);
    assert_input_error(&["run", "--config", "/nonexistent/x.toml"], &["cannot read --config"]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_printed_scenario_is_the_default_and_a_config_overrides_it() {
    let o = swarm(&["scenario"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(Scenario::from_toml_str(&text).unwrap(), Scenario::default());
    assert!(text.contains("# Interpretation"), "interpretations are commented");

    let dir = scratch("cli-scenario");
    let path = dir.join("s.toml");
    std::fs::write(
        &path,
        text.replace("robots = 10", "robots = 7").replace("duration_s = 900.0", "duration_s = 30.0"),
    )
    .unwrap();
    let out = dir.join("r.json");
    let o = swarm(&["run", "--config", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(summary.contains("N=7") && summary.contains("median per robot"), "{summary}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(v["resources_per_slot"].as_array().unwrap().len(), 7);
    assert_eq!(v["ticks"].as_u64(), Some(180));
    // A flag beats the file.
    let o = swarm(&["run", "-q", "--config", path.to_str().unwrap(), "--robots", "3"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("N=3"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn run_takes_the_exchange_policy_and_refuses_a_bad_range_naming_the_flag() {
    let dir = scratch("cli-exchange");
    let out = dir.join("r.json");
    let o = swarm(&[
        "run",
        "--transport",
        "inproc",
        "--robots",
        "5",
        "--duration",
        "10",
        "--exchange",
        "local",
        "--range",
        "3",
        "--arena-scale",
        "1.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(v["scenario"]["communication"]["exchange"], "local");
    assert_eq!(v["scenario"]["communication"]["range_m"], 3.0);
    assert_eq!(v["scenario"]["arena"]["scale"], 1.5);
    let o = swarm(&["run", "--transport", "inproc", "--exchange", "local", "--range", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("communication.range_m") && err.contains("--range") && err.contains("(0, 100000]"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn studies_take_seeds_as_a_range_from_one_and_the_older_spellings_still_parse() {
    assert_input_error(
        &["reproduce", "table-bases", "--seeds", "2..=5"],
        &["--seeds", "1..=S with S in [1, 1000]"],
    );
    assert_input_error(&["reproduce", "table-bases", "--seeds", "1..=1001"], &["--seeds", "1..=S"]);
    assert_input_error(&["scale", "--seeds", "0"], &["--seeds", "1..=S"]);
    assert_input_error(&["scale", "--trade-off-seeds", "3..=4"], &["--trade-off-seeds", "1..=S"]);
    assert_input_error(&["reproduce", "--seeds", "1..=2", "--replicates", "2"], &["--replicates", "--seeds"]);
    let dir = scratch("cli-seeds");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let run = |out: &std::path::Path, seeds: [&str; 2]| {
        let o = swarm(&[
            "reproduce",
            "aapd-deltas",
            seeds[0],
            seeds[1],
            "--duration",
            "5",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    assert!(run(&a, ["--seeds", "1..=2"]).starts_with("4 trials run"));
    assert!(run(&b, ["--replicates", "2"]).starts_with("4 trials run"));
    assert_eq!(std::fs::read(a.join("trials.csv")).unwrap(), std::fs::read(b.join("trials.csv")).unwrap());
    let help = String::from_utf8(swarm(&["reproduce", "--help"]).stdout).unwrap();
    assert!(help.contains("--seeds <1..=R>") && !help.contains("--replicates"), "{help}");
    let help = String::from_utf8(swarm(&["run", "--help"]).stdout).unwrap();
    assert!(help.contains("default: ipc for one trial"), "the transport rule is stated: {help}");
    std::fs::remove_dir_all(dir).unwrap();
}
