//! The study's outputs: `scale.csv`, `trade-off.csv`, `domains.csv` (runs split over
//! domains), `scale.md`, the plots (PNG and SVG) and `COMMUNICATION.md`.

use std::path::{Component, Path, PathBuf};

use super::across::{partition, rows, table};
use super::csv::to_csv;
use super::doc::communication_md;
use super::error::ScaleError;
use super::measure::Point;
use super::plots::{grid_figure, trade_off_figure};
use super::policy::PolicyRow;
use super::study::ScaleStudy;
use super::tables::{exponent_table, grid_table, model_table, trade_off_table};
use crate::campaign::figures::both;
use crate::files::FileError;
use swarm_orchestrator::files::check::folder_of;
use swarm_orchestrator::files::{check_output_dir, check_target, OutputError};

/// `to` relative to the directory `from` (both made absolute first), for links in a
/// Markdown file that must not name this machine's paths.
pub fn relative(from: &Path, to: &Path) -> PathBuf {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (a, b) = (abs(from), abs(to));
    let (ac, bc): (Vec<Component>, Vec<Component>) = (a.components().collect(), b.components().collect());
    let common = ac.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..ac.len() {
        out.push("..");
    }
    for c in &bc[common..] {
        out.push(c.as_os_str());
    }
    out
}

/// The machine the study ran on, for the document: its numbers depend on it.
fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines().find_map(|l| {
                l.strip_prefix("model name").map(|v| v.trim_start_matches([' ', '\t', ':']).to_string())
            })
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let load = swarm_orchestrator::ipc::figures::load_average()
        .map(|l| format!("{:.2} {:.2} {:.2}", l[0], l[1], l[2]));
    format!("{cores} cores ({cpu}); load average at the end {}", load.unwrap_or_else(|| "unknown".into()))
}

/// The files the study writes into its `--out` folder (besides the document).
const OUTPUTS: [&str; 10] = [
    "points.jsonl",
    "policy-trials.csv",
    "scale.csv",
    "trade-off.csv",
    "domains.csv",
    "scale.md",
    "scale.png",
    "scale.svg",
    "trade-off.png",
    "trade-off.svg",
];

/// The pre-flight check of the study's outputs, before any trial runs: the `--out` folder
/// and the document's folder are folders (or can be made) that take new files, and no
/// output there is a link, a device or a directory (see [`swarm_orchestrator::files`]).
pub fn check_outputs(study: &ScaleStudy) -> Result<(), OutputError> {
    check_output_dir(&study.out)?;
    for name in OUTPUTS {
        check_target(&study.out.join(name))?;
    }
    check_output_dir(folder_of(&study.doc))?;
    check_target(&study.doc)
}

/// Writes every output; returns the files.
pub fn write_all(
    study: &ScaleStudy,
    points: &[Point],
    trade_off: &[PolicyRow],
    failures: &[String],
) -> Result<Vec<PathBuf>, ScaleError> {
    let out = &study.out;
    let mut written = Vec::new();
    let mut write = |name: &Path, text: &str| -> Result<(), FileError> {
        swarm_orchestrator::files::write_atomically(name, text.as_bytes())?;
        written.push(name.to_path_buf());
        Ok(())
    };
    // the runs split over domains have their own table and file; every other output is the
    // grid in one domain, as a study without splits writes it
    let (split, points) = &partition(points);
    write(&out.join("scale.csv"), &to_csv(points))?;
    if !trade_off.is_empty() {
        write(&out.join("trade-off.csv"), &to_csv(trade_off))?;
    }
    if !split.is_empty() {
        write(&out.join("domains.csv"), &to_csv(&rows(split)))?;
    }
    let tables = format!(
        "## Grid (medians over seeds)\n\n{}\n## Growth exponents b of metric ~ N^b\n\n{}\n## Model against measurement\n\n{}\n",
        grid_table(points),
        exponent_table(points),
        model_table(study, points)
    );
    let across = match table(split, points) {
        t if t.is_empty() => t,
        t => format!("## Across domains (medians over seeds)\n\n{t}\n"),
    };
    let trade = if trade_off.is_empty() {
        String::new()
    } else {
        format!("## Trade-off\n\n{}\n", trade_off_table(trade_off))
    };
    write(&out.join("scale.md"), &format!("# swarm scale\n\n{tables}{across}{trade}"))?;
    if !points.is_empty() {
        both(out, "scale", (1800, 1600), |a| grid_figure(a, points), |a| grid_figure(a, points))?;
        written.push(out.join("scale.png"));
        written.push(out.join("scale.svg"));
    }
    if !trade_off.is_empty() {
        both(
            out,
            "trade-off",
            (1800, 450),
            |a| trade_off_figure(a, trade_off),
            |a| trade_off_figure(a, trade_off),
        )?;
        written.push(out.join("trade-off.png"));
        written.push(out.join("trade-off.svg"));
    }
    let doc_dir = folder_of(&study.doc);
    std::fs::create_dir_all(doc_dir).map_err(FileError::on("create", doc_dir))?;
    let link = match relative(doc_dir, out) {
        l if l.as_os_str().is_empty() => PathBuf::from("."),
        l => l,
    };
    let doc = communication_md(
        study,
        (split.as_slice(), points.as_slice()),
        trade_off,
        failures,
        &link,
        &tables,
        &machine(),
    );
    let doc_path = study.doc.clone();
    swarm_orchestrator::files::write_atomically(&doc_path, doc.as_bytes()).map_err(FileError::from)?;
    written.push(doc_path);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_links_climb_and_descend() {
        assert_eq!(relative(Path::new("/a/b"), Path::new("/a/c/d")), PathBuf::from("../c/d"));
        assert_eq!(relative(Path::new("/a"), Path::new("/a/x")), PathBuf::from("x"));
    }
}
