//! Progress of a `plan` run, wherever its output goes: a progress bar when stderr is a
//! terminal; otherwise one line on stderr at most every [`LINE_INTERVAL_S`] seconds
//! (generation, evaluations, hypervolume, ETA); and with `--log FILE.jsonl` one JSON record per
//! generation, flushed as it is written.
//!
//! A log record: `{"algorithm", "seed", "iteration", "iterations", "evaluations",
//! "total_evaluations",
//! "archive_size", "swarm_feasible", "archive_feasible", "hypervolume", "best": [..],
//! "elapsed_s", "eta_s"}` (`iteration` 0 is the initial swarm; every run of a `--compare` or
//! `--seeds` invocation appends to the same log).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use crate::error::{Error, Result};
use crate::mopso::{HistoryRecord, MopsoConfig};

/// Seconds between two progress lines on a stderr that is not a terminal.
pub const LINE_INTERVAL_S: f64 = 5.0;

/// Environment variable that shortens [`LINE_INTERVAL_S`] (seconds, for tests).
const INTERVAL_ENV: &str = "TRAJSWARM_PROGRESS_SECONDS";

/// The `--log FILE.jsonl` of a `plan` invocation (shared by all its runs).
pub struct RunLog {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl RunLog {
    /// Opens the log file: created afresh (truncated), or for a run resumed after generation
    /// `kept_through`, with the records of an existing log up to that generation kept and the
    /// later ones (which the interrupted run wrote after its checkpoint, and the resumed run
    /// writes again) dropped; the new records follow them. A line that is not a record with an
    /// `iteration` is dropped too.
    pub fn open(path: &Path, kept_through: Option<usize>) -> Result<Self> {
        let kept: String = match (kept_through, std::fs::read_to_string(path)) {
            (Some(g), Ok(old)) => old
                .lines()
                .filter(|line| {
                    serde_json::from_str::<serde_json::Value>(line)
                        .ok()
                        .and_then(|v| v.get("iteration")?.as_u64())
                        .is_some_and(|i| i as usize <= g)
                })
                .flat_map(|line| [line, "\n"])
                .collect(),
            _ => String::new(),
        };
        let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        file.write_all(kept.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            out: std::io::BufWriter::new(file),
        })
    }

    fn write(&mut self, record: &serde_json::Value) -> Result<()> {
        writeln!(self.out, "{record}")
            .and_then(|_| self.out.flush())
            .map_err(|e| Error::io(&self.path, e))
    }
}

/// Progress display and log of one optimiser run.
pub struct Progress<'l> {
    bar: Option<ProgressBar>,
    log: Option<&'l mut RunLog>,
    config: MopsoConfig,
    /// Evaluations the run will make.
    total: usize,
    /// Evaluations made before this process took the run over (a resumed run's checkpoint).
    done_before: usize,
    started: Instant,
    last_line: Option<Instant>,
    interval: Duration,
    /// The first log error (reported once, at the end).
    error: Option<Error>,
}

impl<'l> Progress<'l> {
    /// Progress of a run of `config` that makes `total` evaluations, `done_before` of them
    /// before this process (a resumed run): a bar on a terminal, else timed lines; records to
    /// `log`.
    pub fn new(
        config: &MopsoConfig,
        total: usize,
        done_before: usize,
        log: Option<&'l mut RunLog>,
    ) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total as u64);
            if let Ok(style) = ProgressStyle::with_template(
                "{elapsed:>4} [{bar:30}] {pos}/{len} evaluations {msg}",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            b
        });
        let seconds = std::env::var(INTERVAL_ENV)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|s| s.is_finite() && *s >= 0.0)
            .unwrap_or(LINE_INTERVAL_S);
        Self {
            bar,
            log,
            config: config.clone(),
            total,
            done_before,
            started: Instant::now(),
            last_line: None,
            interval: Duration::from_secs_f64(seconds),
            error: None,
        }
    }

    /// Seconds left, extrapolated from the evaluations this process made so far.
    fn eta_s(&self, r: &HistoryRecord) -> f64 {
        let done = r.evaluations as f64;
        let here = r.evaluations.saturating_sub(self.done_before).max(1) as f64;
        let total = self.total as f64;
        self.started.elapsed().as_secs_f64() / here * (total - done).max(0.0)
    }

    /// Shows and logs the record of one generation.
    pub fn update(&mut self, r: &HistoryRecord) {
        let hv = r
            .hypervolume
            .map_or(String::new(), |h| format!(", HV {h:.5}"));
        let eta = self.eta_s(r);
        if let Some(bar) = &self.bar {
            bar.set_position(r.evaluations as u64);
            bar.set_message(format!("archive {}{hv}", r.archive_size));
        } else {
            let since = self.last_line.unwrap_or(self.started).elapsed();
            if since >= self.interval {
                eprintln!(
                    "trajswarm: {} seed {}: iteration {}, {}/{} evaluations, archive {}{hv}, \
                     ETA {eta:.0} s",
                    self.config.algorithm,
                    self.config.seed,
                    r.iteration,
                    r.evaluations,
                    self.total,
                    r.archive_size
                );
                self.last_line = Some(Instant::now());
            }
        }
        if let Some(log) = self.log.as_deref_mut() {
            let record = json!({
                "algorithm": self.config.algorithm,
                "seed": self.config.seed,
                "iteration": r.iteration,
                "iterations": self.config.iterations,
                "evaluations": r.evaluations,
                "total_evaluations": self.total,
                "archive_size": r.archive_size,
                "swarm_feasible": r.swarm_feasible,
                "archive_feasible": r.archive_feasible,
                "hypervolume": r.hypervolume,
                "best": r.best,
                "elapsed_s": self.started.elapsed().as_secs_f64(),
                "eta_s": eta,
            });
            if let Err(e) = log.write(&record) {
                self.error.get_or_insert(e);
            }
        }
    }

    /// Clears the bar; returns the first error writing the log.
    pub fn finish(self) -> Result<()> {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        self.error.map_or(Ok(()), Err)
    }
}
