//! Progress of many steps on stderr: an indicatif bar with its ETA on a terminal, and
//! where stderr is not one (a Slurm log, a pipe) a plain line every [`LINE_EVERY`] (or
//! [`LINE_EVERY_ENV`] seconds), so a log shows the run moving long before it ends.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How often a plain progress line is written when stderr is not a terminal.
pub const LINE_EVERY: Duration = Duration::from_secs(10);

/// The environment variable that sets another interval, in seconds (`0`: a line per
/// step), so a test can see the lines without waiting.
pub const LINE_EVERY_ENV: &str = "SWARM_PROGRESS_EVERY_S";

fn line_every() -> Duration {
    std::env::var(LINE_EVERY_ENV)
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .map_or(LINE_EVERY, Duration::from_secs_f64)
}

/// Where progress goes.
enum Sink {
    Hidden,
    Bar(ProgressBar),
    Lines { last: Instant, every: Duration },
}

/// The progress of `total` steps of one kind (`trials`, `ticks`).
pub struct Progress {
    sink: Sink,
    what: &'static str,
    total: u64,
    done: u64,
    started: Instant,
    note: String,
}

/// `ETA 1m 05s` as a plain line writes it.
fn clock(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    match (s / 3600, s % 3600 / 60, s % 60) {
        (0, 0, s) => format!("{s}s"),
        (0, m, s) => format!("{m}m {s:02}s"),
        (h, m, _) => format!("{h}h {m:02}m"),
    }
}

/// The plain progress line after `done` of `total` steps in `elapsed_s` seconds.
pub fn line(what: &str, done: u64, total: u64, elapsed_s: f64, note: &str) -> String {
    let pct = if total == 0 { 100.0 } else { 100.0 * done as f64 / total as f64 };
    let eta = if done == 0 {
        "ETA unknown".to_string()
    } else {
        format!("ETA {}", clock(elapsed_s * (total - done.min(total)) as f64 / done as f64))
    };
    let note = if note.is_empty() { String::new() } else { format!(", {note}") };
    format!("progress: {done}/{total} {what} ({pct:.0}%), {} elapsed, {eta}{note}", clock(elapsed_s))
}

impl Progress {
    /// Progress over `total` steps; nothing is shown unless `show`.
    pub fn new(show: bool, total: u64, what: &'static str) -> Self {
        let sink = match (show, std::io::stderr().is_terminal()) {
            (false, _) => Sink::Hidden,
            (true, true) => {
                let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
                let template = format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {what}, {{per_sec}}, ETA {{eta}}  {{msg}}");
                bar.set_style(
                    ProgressStyle::with_template(&template).expect("a valid template").progress_chars("=> "),
                );
                Sink::Bar(bar)
            }
            (true, false) => Sink::Lines { last: Instant::now(), every: line_every() },
        };
        Self { sink, what, total, done: 0, started: Instant::now(), note: String::new() }
    }

    /// `n` more steps done.
    pub fn inc(&mut self, n: u64) {
        self.done += n;
        match &mut self.sink {
            Sink::Hidden => {}
            Sink::Bar(bar) => bar.inc(n),
            Sink::Lines { last, every } => {
                if last.elapsed() >= *every {
                    *last = Instant::now();
                    let elapsed = self.started.elapsed().as_secs_f64();
                    eprintln!("{}", line(self.what, self.done, self.total, elapsed, &self.note));
                }
            }
        }
    }

    /// A note after the counts (`3 failed`).
    pub fn set_note(&mut self, note: String) {
        if let Sink::Bar(bar) = &self.sink {
            bar.set_message(note.clone());
        }
        self.note = note;
    }

    /// A message of its own line, above the bar.
    pub fn println(&self, msg: &str) {
        match &self.sink {
            Sink::Bar(bar) => bar.println(msg),
            _ => eprintln!("{msg}"),
        }
    }

    /// Clears the bar (a log that got progress lines gets a last one with the final count).
    pub fn finish(&self) {
        match &self.sink {
            Sink::Hidden => {}
            Sink::Bar(bar) => bar.finish_and_clear(),
            Sink::Lines { every, .. } if self.started.elapsed() < *every => {}
            Sink::Lines { .. } => {
                let elapsed = self.started.elapsed().as_secs_f64();
                eprintln!("{}", line(self.what, self.done, self.total, elapsed, &self.note));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plain_line_counts_and_estimates() {
        assert_eq!(line("trials", 0, 10, 3.0, ""), "progress: 0/10 trials (0%), 3s elapsed, ETA unknown");
        assert_eq!(
            line("trials", 5, 20, 65.0, "1 failed"),
            "progress: 5/20 trials (25%), 1m 05s elapsed, ETA 3m 15s, 1 failed"
        );
        assert_eq!(line("ticks", 1, 3601, 1.0, ""), "progress: 1/3601 ticks (0%), 1s elapsed, ETA 1h 00m");
    }
}
