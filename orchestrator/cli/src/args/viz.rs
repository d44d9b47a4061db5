//! `swarm render` and `swarm replay`.

use std::path::PathBuf;

/// `swarm render` arguments.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The recording.
    #[arg(value_name = "FILE.mcap")]
    pub recording: PathBuf,
    /// Simulated time of the frame, s (the nearest recorded tick; clamped to the run).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0, allow_hyphen_values = true)]
    pub at: f64,
    /// The image: `.png` or `.svg` (not `-`: the name gives the format).
    #[arg(long, value_name = "FRAME.png|FRAME.svg", value_parser = super::out::out_path)]
    pub out: PathBuf,
    /// Draw every robot's sensing range.
    #[arg(long)]
    pub ranges: bool,
    /// Draw the last SECONDS of every robot's path.
    // Negative numbers, not any hyphen value: `--trails --ranges` is the default trail.
    #[arg(long, value_name = "SECONDS", num_args = 0..=1, default_missing_value = "20", allow_negative_numbers = true)]
    pub trails: Option<f64>,
}

/// `swarm replay` arguments.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The recording.
    #[arg(value_name = "FILE.mcap")]
    pub recording: PathBuf,
    /// The HTML page to write (`-`: standard output).
    #[arg(long, value_name = "OUT.html", value_parser = super::out::out_path)]
    pub out: Option<PathBuf>,
    /// The older spelling of `--out`.
    #[arg(long, hide = true, conflicts_with = "out", value_name = "OUT.html", value_parser = super::out::out_path)]
    pub html: Option<PathBuf>,
}

impl ReplayArgs {
    /// The page's flag, as typed, and path; `None` if neither is given.
    pub fn page(&self) -> Option<(&'static str, &std::path::Path)> {
        match (&self.out, &self.html) {
            (Some(p), _) => Some(("--out", p)),
            (None, Some(p)) => Some(("--html", p)),
            (None, None) => None,
        }
    }
}

/// `swarm export` arguments.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The recording.
    #[arg(value_name = "FILE.mcap")]
    pub recording: PathBuf,
    /// Write one row per robot per tick here (`-`: standard output): tick, t, slot,
    /// state, pose, speed, coefficients, sensing range, what it carries and its mode.
    #[arg(long, value_name = "FILE.csv", value_parser = super::out::out_path)]
    pub csv: PathBuf,
}
