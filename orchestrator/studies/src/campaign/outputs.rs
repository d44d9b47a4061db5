//! A campaign folder's outputs: checked before any trial runs, then the tables, figures
//! and REPORT.md written from the trials on record.

use std::path::Path;

use super::error::RunError;
use super::manifest::{Manifest, MANIFEST};
use super::{aggregate, figures, report, store, tables};
use crate::files::FileError;
use swarm_orchestrator::files::{check_output_dir, check_target, OutputError};

/// The pre-flight check of a campaign folder, before any trial runs: `out` is a folder (or
/// can be made), takes new files, and none of the files a campaign writes there is a
/// link, a device or a directory (see [`swarm_orchestrator::files`]).
pub fn check_outputs(out: &Path) -> Result<(), OutputError> {
    check_output_dir(out)?;
    if !out.is_dir() {
        return Ok(());
    }
    for name in [MANIFEST, store::TRIALS_CSV, "REPORT.md"] {
        check_target(&out.join(name))?;
    }
    for sub in ["tables", "figures"] {
        let dir = out.join(sub);
        if std::fs::symlink_metadata(&dir).is_err() {
            continue;
        }
        check_output_dir(&dir)?;
        for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| ["csv", "md", "png", "svg"].iter().any(|w| x == *w)) {
                check_target(&p)?;
            }
        }
    }
    Ok(())
}

/// Writes tables, figures and REPORT.md for `rows` (`preface`: a note above the report's
/// title, e.g. that trials are missing).
pub fn write_outputs(
    out: &Path,
    rows: &store::Rows,
    manifest: &Manifest,
    preface: Option<&str>,
) -> Result<(), RunError> {
    let experiments = manifest.experiments()?;
    let agg = aggregate::aggregate(rows, &experiments, manifest.replicates, manifest.duration_s);
    let tables = tables::tables(&agg);
    let dir = out.join("tables");
    std::fs::create_dir_all(&dir).map_err(FileError::on("create", &dir))?;
    for (stem, csv, md) in &tables {
        for (ext, text) in [("csv", csv), ("md", md)] {
            let path = dir.join(format!("{stem}.{ext}"));
            swarm_orchestrator::files::write_atomically(&path, text.as_bytes()).map_err(FileError::from)?;
        }
    }
    let figures = figures::draw_all(&out.join("figures"), &agg)?;
    let md = preface.unwrap_or_default().to_string()
        + &report::render(&agg, &tables, &figures, manifest.duration_s, &manifest.command());
    let path = out.join("REPORT.md");
    swarm_orchestrator::files::write_atomically(&path, md.as_bytes()).map_err(FileError::from)?;
    Ok(())
}
