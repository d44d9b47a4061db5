//! Experiment files: the arena's entities, the seed and the length in the TOML, through
//! the real binary (bad geometry is in tests/data/bad_inputs.tsv).

use crate::support::*;
use swarm_protocol::Scenario;

/// Five nests, a base along the left wall, two walls in the open arena and robots
/// starting uniformly in a part of the base; the seed and the length are the file's.
const FIVE_NESTS: &str = r#"
[trial]
robots = 10
seed = 4
duration_s = 300.0

[arena]
base = [0.0, 0.0, 2.0, 10.0]
nests = [[5.0, 2.0], [8.0, 2.0], [8.0, 5.0], [5.0, 8.0], [8.0, 8.0]]
walls = [[4.0, 4.5, 6.0, 5.0], [6.5, 6.5, 7.0, 9.0]]
starts = { kind = "uniform", region = [0.2, 3.0, 1.8, 7.0] }
"#;

/// Runs `swarm run` with `args` and returns the report it wrote to `name` in `dir`.
fn run_to(dir: &std::path::Path, name: &str, args: &[&str]) -> swarm_orchestrator::RunReport {
    let out = dir.join(name);
    let mut all = vec!["run", "--quiet", "--out", out.to_str().unwrap()];
    all.extend_from_slice(args);
    let o = swarm(&all);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    read_report(&out)
}

#[test]
fn robots_start_inside_the_uniform_region_drawn_from_the_seed() {
    let s = Scenario::from_toml_str(FIVE_NESTS).unwrap();
    let r = s.robot.radius;
    let starts = |seed: u64| {
        let sim = swarm_orchestrator::Simulation::new(&s, seed).unwrap();
        sim.world().bodies().iter().map(|b| b.pose).collect::<Vec<_>>()
    };
    let first = starts(4);
    assert_eq!(first.len(), 10);
    for p in &first {
        assert!((0.2 + r..=1.8 - r).contains(&p[0]) && (3.0 + r..=7.0 - r).contains(&p[1]), "{p:?}");
    }
    assert_eq!(first, starts(4), "a (scenario, seed) fixes the starts");
    assert_ne!(first, starts(5));
    // Not a grid: the grid spreads over the whole base, far outside the region.
    let mut grid = s.clone();
    grid.arena.starts = swarm_protocol::scenario::Starts::Grid;
    let sim = swarm_orchestrator::Simulation::new(&grid, 4).unwrap();
    assert!(sim.world().bodies().iter().any(|b| b.pose[1] < 3.0 || b.pose[1] > 7.0));
}

#[test]
fn five_nests_a_base_on_the_left_and_walls_run_alike_inproc_and_over_ipc() {
    let dir = scratch("arena-five-nests");
    let file = dir.join("five.toml");
    std::fs::write(&file, FIVE_NESTS).unwrap();
    let config = file.to_str().unwrap();
    let inproc = run_to(&dir, "inproc.json", &["--config", config, "--transport", "inproc"]);
    let ipc = run_to(&dir, "ipc.json", &["--config", config, "--transport", "ipc"]);
    assert!(ipc.communication.is_some() && inproc.communication.is_none());
    assert_eq!(ipc.results.to_json(), inproc.results.to_json());
    let r = &inproc.results;
    assert_eq!((r.seed, r.scenario.trial.seed), (4, Some(4)), "the file's seed");
    assert_eq!((r.simulated_s, r.ticks), (300.0, 1800), "the file's length");
    assert_eq!(r.scenario.arena.nests.len(), 5);
    // The robots found the nests and brought resources back to the left-hand base.
    assert!(r.total_resources > 0, "{:?}", r.resources_per_slot);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn starts_away_from_a_base_on_the_left_and_replacements_in_it_run_alike_over_ipc_under_local_exchange() {
    use swarm_protocol::scenario::{DetectorKind, FaultModel, ResolutionPolicy};
    let text = FIVE_NESTS.replace("region = [0.2, 3.0, 1.8, 7.0]", "region = [3.0, 5.5, 6.0, 6.5]")
        + "[communication]\nexchange = \"local\"\nrange_m = 2.0\n";
    let mut s = Scenario::from_toml_str(&text).unwrap();
    s.trial.duration_s = 200.0;
    // T_R: detected robots shut down and replacements wait for room in the left-hand
    // base, which the world and every agent process must agree on.
    s.degradation.faults = FaultModel::All { p_min: 0.05, p_max: 0.15 };
    s.detector.kind = DetectorKind::Ideal;
    s.detector.d0 = 0.95;
    s.resolution.policy = ResolutionPolicy::Reactive;
    let sim = swarm_orchestrator::Simulation::new(&s, 4).unwrap();
    assert!(sim.world().bodies().iter().all(|b| b.pose[0] >= 3.0 && b.pose[1] >= 5.5));
    let inproc = trial(&s, 4);
    assert!(inproc.resolution.replacements > 0, "{:?}", inproc.resolution);
    assert_eq!(ipc_trial(&s, 4).results.to_json(), inproc.to_json());
}

#[test]
fn a_presets_file_reads_back_to_the_presets_scenario() {
    let dir = scratch("arena-presets");
    for preset in ["open", "constrained"] {
        let o = swarm(&["scenario", "--preset", preset]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(text.contains(&format!("\narena = \"{preset}\"\n")), "{preset}");
        for key in ["\nwalls = ", "\nstarts = ", "# base = ", "# seed = ", "\nnests = "] {
            assert!(text.contains(key), "{preset}: {key} is documented");
        }
        let file = dir.join(format!("{preset}.toml"));
        std::fs::write(&file, &text).unwrap();
        let short = ["--transport", "inproc", "--duration", "30"];
        let from_file =
            run_to(&dir, "file.json", &[&["--config", file.to_str().unwrap()][..], &short].concat());
        let from_flag = run_to(&dir, "flag.json", &[&["--arena", preset][..], &short].concat());
        // The results hold the whole scenario: the same bytes are the same scenario.
        assert_eq!(from_file.results.to_json(), from_flag.results.to_json(), "{preset}");
    }
    let o = swarm(&["scenario"]);
    assert_eq!(o.stdout, swarm(&["scenario", "--preset", "open"]).stdout, "open is the default");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_seed_and_the_length_come_from_the_file_and_flags_override_them() {
    let dir = scratch("arena-seed");
    let file = dir.join("seeded.toml");
    std::fs::write(&file, "[trial]\nseed = 9\nduration_s = 40.0\n").unwrap();
    let config = file.to_str().unwrap();
    let inproc = ["--transport", "inproc", "--faults", "motor:0.4"];
    let from_file = run_to(&dir, "file.json", &[&["--config", config][..], &inproc].concat());
    assert_eq!((from_file.results.seed, from_file.results.ticks), (9, 240));
    let from_flags =
        run_to(&dir, "flags.json", &[&["--seed", "9", "--duration", "40"][..], &inproc].concat());
    let mut same = from_file.results.clone();
    same.scenario.trial.seed = None;
    assert_eq!(same.to_json(), from_flags.results.to_json(), "the file's seed is the run's seed");
    let over = run_to(
        &dir,
        "over.json",
        &[&["--config", config, "--seed", "3", "--duration", "20"][..], &inproc].concat(),
    );
    let r = &over.results;
    assert_eq!((r.seed, r.scenario.trial.seed, r.ticks), (3, Some(3), 120), "flags override the file");
    assert_ne!(r.resources_per_slot.len(), 0);
    let help = String::from_utf8(swarm(&["run", "--help"]).stdout).unwrap();
    assert!(help.contains("overrides the --config file's trial.seed"), "{help}");
    std::fs::remove_dir_all(dir).unwrap();
}
