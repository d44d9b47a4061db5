//! `swarm render` and `swarm replay`.

use swarm_viz::record::Recording;

use crate::args::{RenderArgs, ReplayArgs};
use crate::error::CliError;

/// The recording at `path`: a regular file, at most
/// [`swarm_viz::record::reader::MAX_RECORDING_BYTES`], that decodes.
pub fn load_recording(path: &std::path::Path) -> Result<Recording, CliError> {
    swarm_viz::record::read(path).map_err(|e| CliError::Input(format!("invalid recording: {e}")))
}

/// `swarm render`: one frame as PNG or SVG.
pub fn render(args: &RenderArgs) -> Result<(), CliError> {
    if !args.at.is_finite() || args.at < 0.0 {
        return Err(CliError::Input(format!(
            "invalid value for `--at`: got {}; accepted: seconds >= 0",
            args.at
        )));
    }
    if let Some(t) = args.trails {
        if !(t.is_finite() && t >= 0.0) {
            return Err(CliError::Input(format!(
                "invalid value for `--trails`: got {t}; accepted: seconds >= 0"
            )));
        }
    }
    super::refuse_stdout(
        "--out",
        &args.out,
        "a file name ending in .png or .svg (the name gives the format)",
    )?;
    let format = swarm_viz::render::ImageFormat::from_path(&args.out).ok_or_else(|| {
        CliError::Input(format!(
            "invalid value for `--out`: got {}; accepted: a file name ending in .png or .svg",
            args.out.display()
        ))
    })?;
    super::check_outputs(&[("--out", Some(&args.out))])?;
    let recording = load_recording(&args.recording)?;
    let options =
        swarm_viz::render::RenderOptions { ranges: args.ranges, trails_s: args.trails.unwrap_or(0.0) };
    swarm_viz::render::render_file(&recording, args.at, &options, format, &args.out).map_err(
        |e| match e {
            swarm_viz::render::RenderError::Output(e) => super::output("--out")(e),
            e => CliError::Run(e.to_string()),
        },
    )?;
    println!("frame at {:.2} s written to {}", recording.frame_at(args.at).t, args.out.display());
    Ok(())
}

/// `swarm replay`: the HTML replay.
pub fn replay(args: &ReplayArgs) -> Result<(), CliError> {
    let (flag, out) = args.page().ok_or_else(|| {
        CliError::Input(
            "missing the page to write: --out OUT.html (or its older spelling --html; - for standard output)"
                .into(),
        )
    })?;
    super::check_outputs(&[(flag, Some(out))])?;
    let recording = load_recording(&args.recording)?;
    let html = swarm_viz::replay::html(&recording);
    super::write_output(flag, out, html.as_bytes())?;
    if !crate::args::is_stdout(out) {
        println!(
            "replay of {:.1} s ({} frames) written to {}",
            recording.duration_s(),
            recording.frames.len(),
            out.display()
        );
    }
    Ok(())
}
