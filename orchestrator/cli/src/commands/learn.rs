//! `swarm learn-y`.

use crate::args::{is_stdout, Globals, LearnArgs};
use crate::error::CliError;
use std::time::Instant;

use crate::scenario::load_config;

/// `swarm learn-y`: learns Y_M and Y_S and writes them.
pub fn learn_y(args: &LearnArgs, g: Globals) -> Result<(), CliError> {
    let scenario = load_config(args.config.as_deref())?;
    for (flag, v) in [
        ("--motor-below", args.motor_below),
        ("--sensor-below", args.sensor_below),
        ("--motor-healthy-above", args.motor_healthy_above),
        ("--sensor-healthy-above", args.sensor_healthy_above),
        ("--self-tolerance", args.self_tolerance),
    ] {
        if !(v > 0.0 && v <= 1.0) {
            return Err(CliError::Input(format!(
                "invalid value for `{flag}`: got {v}; accepted: a number in (0, 1]"
            )));
        }
    }
    for (flag, above, below) in [
        ("--motor-above", args.motor_above, args.motor_below),
        ("--sensor-above", args.sensor_above, args.sensor_below),
    ] {
        if !(above >= 0.0 && above < below) {
            return Err(CliError::Input(format!(
                "invalid value for `{flag}`: got {above}; accepted: a number in [0, {below}) (below the band's upper end)"
            )));
        }
    }
    super::check_outputs(&[("--out", Some(&args.out))])?;
    let spec = swarm_studies::learn::LearnSpec {
        scenario,
        seeds: args.seeds.0.clone(),
        motor_above: args.motor_above,
        motor_below: args.motor_below,
        sensor_above: args.sensor_above,
        sensor_below: args.sensor_below,
        max_motor: args.max_motor,
        max_sensor: args.max_sensor,
        motor_healthy_above: args.motor_healthy_above,
        sensor_healthy_above: args.sensor_healthy_above,
        self_tolerance: args.self_tolerance,
    };
    let started = Instant::now();
    let y = swarm_studies::learn::learn(&spec, |done, all| {
        if g.progress {
            eprint!("\rlearning: {done}/{all} runs")
        }
    })
    .map_err(|e| CliError::Run(e.to_string()))?;
    if g.progress {
        eprintln!();
    }
    let text = serde_json::to_string_pretty(&y).expect("serialises") + "\n";
    super::write_output("--out", &args.out, text.as_bytes())?;
    let say = if is_stdout(&args.out) { |s: String| eprintln!("{s}") } else { |s: String| println!("{s}") };
    say(format!(
        "learned {} motor and {} sensor signatures from {} seeds in {:.1} s; written to {}",
        y.motor.len(),
        y.sensor.len(),
        spec.seeds.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    ));
    Ok(())
}
