//! `swarm export`: a recording as a tidy table, one row per robot per tick.

use swarm_viz::record::{BodyMsg, FrameMsg, Recording};

use crate::args::{is_stdout, ExportArgs};
use crate::error::CliError;

/// The columns of `swarm export --csv`.
pub const TICKS_HEADER: [&str; 18] = [
    "tick",
    "t",
    "slot",
    "state",
    "x",
    "y",
    "theta",
    "v",
    "omega",
    "d_l",
    "d_r",
    "d_s",
    "range",
    "carrying",
    "maintenance",
    "mode",
    "networked",
    "hulk",
];

/// A body's state as the recording names it (`active`, `immobile`, `hulk`).
fn state_name(b: &BodyMsg) -> String {
    match serde_json::to_value(b.state) {
        Ok(serde_json::Value::String(s)) => s,
        _ => format!("{:?}", b.state).to_lowercase(),
    }
}

fn row(f: &FrameMsg, b: &BodyMsg) -> Vec<String> {
    let [d_l, d_r, d_s] = b.coefficients;
    vec![
        f.tick.to_string(),
        super::float(f.t),
        b.slot.map_or(String::new(), |s| s.to_string()),
        state_name(b),
        super::float(b.x),
        super::float(b.y),
        super::float(b.theta),
        super::float(b.v),
        super::float(b.omega),
        super::float(d_l),
        super::float(d_r),
        super::float(d_s),
        super::float(b.range),
        b.carrying.to_string(),
        b.maintenance.to_string(),
        b.mode.map_or(String::new(), |m| m.to_string()),
        b.networked.to_string(),
        b.slot.is_none().to_string(),
    ]
}

/// The table of a recording: every body of every frame, in recorded order (a hulk, a
/// robot left as an obstacle, has an empty `slot`).
pub fn ticks_csv(r: &Recording) -> String {
    super::csv_text(&TICKS_HEADER, r.frames.iter().flat_map(|f| f.bodies.iter().map(move |b| row(f, b))))
}

/// `swarm export`.
pub fn export(args: &ExportArgs) -> Result<(), CliError> {
    super::check_outputs(&[("--csv", Some(&args.csv))])?;
    let recording = super::viz::load_recording(&args.recording)?;
    let text = ticks_csv(&recording);
    super::write_output("--csv", &args.csv, text.as_bytes())?;
    if !is_stdout(&args.csv) {
        println!(
            "{} rows ({} ticks) written to {}",
            text.lines().count() - 1,
            recording.frames.len(),
            args.csv.display()
        );
    }
    Ok(())
}
