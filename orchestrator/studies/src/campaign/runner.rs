//! Runs a campaign's trials on a pool of threads, appending each finished trial to the
//! trials file at once and skipping the trials already there.
//!
//! A trial that fails or panics is reported with its scenario key and seed, and the
//! campaign goes on; nothing already on disk is lost to Ctrl-C or a crash.

use std::collections::HashSet;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use super::experiments::Job;
use super::store::{self, StoreError, TrialRow};
use crate::files::FileError;
use swarm_orchestrator::progress::Progress;
use swarm_orchestrator::{run_trial, RunOptions};

/// A trial that did not finish.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// Its scenario key.
    pub key: String,
    /// Its seed.
    pub seed: u64,
    /// What went wrong.
    pub error: String,
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    /// Trials run now.
    pub ran: usize,
    /// Trials skipped, already on record.
    pub skipped: usize,
    /// Trials that failed.
    pub failures: Vec<Failure>,
    /// Wall seconds.
    pub wall_s: f64,
}

/// The default `--jobs`: every core.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panicked".into())
}

/// Runs every job of `jobs` not yet recorded in `trials_path`, on `threads` threads.
pub fn run(
    jobs: &[Job],
    trials_path: &Path,
    threads: usize,
    options: &RunOptions,
    progress: bool,
) -> Result<RunSummary, StoreError> {
    let started = Instant::now();
    let done: HashSet<(String, u64)> = store::read(trials_path)?.into_keys().collect();
    let todo: Vec<&Job> = jobs.iter().filter(|j| !done.contains(&(j.key.clone(), j.seed))).collect();
    let mut summary = RunSummary { skipped: jobs.len() - todo.len(), ..Default::default() };
    let mut file = store::open_append(trials_path)?;
    let mut bar = Progress::new(progress, todo.len() as u64, "trials");
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<Result<TrialRow, Failure>>();
    std::thread::scope(|scope| -> Result<(), StoreError> {
        for _ in 0..threads.max(1).min(todo.len().max(1)) {
            let tx = tx.clone();
            let (todo, next) = (&todo, &next);
            scope.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = todo.get(i) else { break };
                let outcome = std::panic::catch_unwind(|| run_trial(&job.scenario, job.seed, options));
                let msg = match outcome {
                    Ok(Ok(r)) => Ok(TrialRow::from_results(&job.key, &r.results)),
                    Ok(Err(e)) => Err(e.to_string()),
                    Err(p) => Err(format!("panic: {}", panic_message(p.as_ref()))),
                };
                let msg = msg.map_err(|error| Failure { key: job.key.clone(), seed: job.seed, error });
                if tx.send(msg).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for msg in rx {
            match msg {
                Ok(row) => {
                    store::append(&mut file, &row).map_err(FileError::on("write", trials_path))?;
                    summary.ran += 1;
                }
                Err(f) => {
                    bar.println(&format!("trial failed: scenario {} seed {}: {}", f.key, f.seed, f.error));
                    summary.failures.push(f);
                    bar.set_note(format!("{} failed", summary.failures.len()));
                }
            }
            bar.inc(1);
        }
        Ok(())
    })?;
    bar.finish();
    summary.wall_s = started.elapsed().as_secs_f64();
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::scenario::DetectorKind;
    use swarm_protocol::Scenario;

    #[test]
    fn a_failing_or_panicking_trial_is_reported_and_the_others_go_on() {
        let mut ok = Scenario::default();
        ok.trial.duration_s = 5.0;
        ok.trial.robots = 3;
        let mut too_many = ok.clone();
        too_many.trial.robots = 1000; // does not fit in the base: an error
        let mut panics = ok.clone();
        panics.detector.kind = DetectorKind::Aapd;
        panics.detector.learned_y = "no-such-file.json".into(); // the agents panic
        let job =
            |key: &str, seed, scenario: &Scenario| Job { key: key.into(), seed, scenario: scenario.clone() };
        let jobs = vec![
            job("ok", 1, &ok),
            job("too-many", 1, &too_many),
            job("panics", 2, &panics),
            job("ok", 2, &ok),
        ];
        let dir = std::env::temp_dir().join(format!("swarm-runner-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trials.csv");
        let s = run(&jobs, &path, 2, &RunOptions::inproc(), false).unwrap();
        assert_eq!(s.ran, 2);
        let mut failed: Vec<(String, u64)> = s.failures.iter().map(|f| (f.key.clone(), f.seed)).collect();
        failed.sort();
        assert_eq!(failed, vec![("panics".to_string(), 2), ("too-many".to_string(), 1)]);
        assert!(s.failures.iter().any(|f| f.error.starts_with("panic")));
        let rows = store::read(&path).unwrap();
        assert_eq!(rows.len(), 2);
        // A rerun retries only the failed ones.
        let again = run(&jobs, &path, 1, &RunOptions::inproc(), false).unwrap();
        assert_eq!((again.ran, again.skipped, again.failures.len()), (0, 2, 2));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
