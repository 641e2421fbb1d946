//! What `trajswarm plan` leaves behind: `front.json`, `front.csv`, `history.csv`, and the
//! summary it prints.
//!
//! * `front.json`: `{"problem", "algorithm", "seed", "population", "iterations", "archive",
//!   "settings": {every MopsoConfig key}, …problem-specific settings (scenario name; IGD for
//!   benchmarks)…, "backend", "evaluations", "timing": {"optimise_s"}, "hv_reference",
//!   "hypervolume", "front_size", "feasible_count", "reference_check", "files", "front": [...]}`
//!   (the typed [`crate::report::front_file::FrontFile`], which `select` and `export` read); a
//!   trajectory front entry is `{"dt", "times", "objectives", "ratios": {"angle", "velocity",
//!   "acceleration", "torque"}, "feasible"}`, a benchmark entry `{"x", "objectives",
//!   "feasible"}`.
//! * `front.csv`: `index, objectives…, feasible, violation, decision variables…`, sorted by the
//!   first objective.
//! * `history.csv`: `iteration, evaluations, archive_size, swarm_feasible, archive_feasible,
//!   hypervolume, best_<objective>…` (iteration 0 = the initial swarm).

use std::fmt::Write as _;
use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::mopso::{MopsoConfig, RunResult};
use crate::report::front_file::{FrontEntry, FrontFile, ReferenceCheck, RunSettings, Timing};
use crate::report::output_dir::Staging;
use crate::report::select::{Method, select};

/// The names of the data files, in the order they are moved into place (`front.json` last:
/// once it is there, the files it lists are).
pub const DATA_FILES: [&str; 3] = ["front.csv", "history.csv", "front.json"];

/// A finished run with everything the files and the summary need.
pub struct Outcome {
    /// Problem name (`"trajectory"`, `"zdt1"`, …).
    pub problem: String,
    /// Column names of the objectives.
    pub objective_names: Vec<String>,
    /// The configuration that ran.
    pub config: MopsoConfig,
    /// The optimiser's result. For a trajectory run its front's objectives, constraints and
    /// violations are the CPU's float64 re-evaluation ([`Outcome::reference_check`] compares).
    pub result: RunResult,
    /// Wall time of the optimisation \[s\].
    pub seconds: f64,
    /// `front.json` entries, one per front member, in front order.
    pub entries: Vec<FrontEntry>,
    /// Prefix of the decision-variable columns in `front.csv` (`"x_"`, `"dt_"`).
    pub decision_prefix: &'static str,
    /// Problem-specific settings (also shown in the summary).
    pub settings: RunSettings,
    /// How the optimiser's values compare with the reported re-evaluation.
    pub reference_check: Option<ReferenceCheck>,
}

impl Outcome {
    /// An outcome without entries or extra settings yet.
    pub fn new(
        problem: &str,
        objective_names: Vec<String>,
        config: MopsoConfig,
        result: RunResult,
        seconds: f64,
    ) -> Self {
        Self {
            problem: problem.into(),
            objective_names,
            config,
            result,
            seconds,
            entries: Vec::new(),
            decision_prefix: "x_",
            settings: RunSettings::default(),
            reference_check: None,
        }
    }

    fn feasible_count(&self) -> usize {
        self.result.front.iter().filter(|s| s.feasible()).count()
    }

    fn final_hypervolume(&self) -> Option<f64> {
        self.result.history.last().and_then(|h| h.hypervolume)
    }

    /// The `front.json` document, listing `files` as the run's files.
    pub fn front_file(&self, files: &[String]) -> FrontFile {
        let c = &self.config;
        FrontFile {
            problem: self.problem.clone(),
            algorithm: c.algorithm,
            seed: c.seed,
            population: c.population,
            iterations: c.iterations,
            archive: c.archive,
            settings: c.clone(),
            run: self.settings.clone(),
            backend: self.result.backend.clone(),
            evaluations: self.result.evaluations,
            timing: Timing {
                optimise_s: self.seconds,
            },
            hv_reference: self.result.hv_reference.clone(),
            hypervolume: self.final_hypervolume(),
            front_size: self.result.front.len(),
            feasible_count: self.feasible_count(),
            reference_check: self.reference_check.clone(),
            selected: None,
            files: files.to_vec(),
            front: self.entries.clone(),
        }
    }

    /// `front.json` as text.
    fn front_json(&self, files: &[String]) -> Result<String> {
        serde_json::to_string_pretty(&self.front_file(files))
            .map(|t| t + "\n")
            .map_err(|e| Error::invalid("front.json", e.to_string()))
    }

    fn front_csv(&self) -> String {
        let mut s = String::from("index");
        for name in &self.objective_names {
            let _ = write!(s, ",{name}");
        }
        s.push_str(",feasible,violation");
        let n_vars = self.result.front.first().map_or(0, |f| f.x.len());
        for d in 1..=n_vars {
            let _ = write!(s, ",{}{d}", self.decision_prefix);
        }
        s.push('\n');
        for (i, sol) in self.result.front.iter().enumerate() {
            let _ = write!(s, "{i}");
            for v in &sol.objectives {
                let _ = write!(s, ",{v}");
            }
            let _ = write!(s, ",{},{}", sol.feasible(), sol.violation);
            for v in &sol.x {
                let _ = write!(s, ",{v}");
            }
            s.push('\n');
        }
        s
    }

    fn history_csv(&self) -> String {
        let mut s = String::from(
            "iteration,evaluations,archive_size,swarm_feasible,archive_feasible,hypervolume",
        );
        for name in &self.objective_names {
            let _ = write!(s, ",best_{name}");
        }
        s.push('\n');
        for h in &self.result.history {
            let hv = h.hypervolume.map_or(String::new(), |v| v.to_string());
            let _ = write!(
                s,
                "{},{},{},{},{},{hv}",
                h.iteration, h.evaluations, h.archive_size, h.swarm_feasible, h.archive_feasible
            );
            for b in &h.best {
                let _ = write!(s, ",{b}");
            }
            s.push('\n');
        }
        s
    }
}

/// Stages the data files ([`DATA_FILES`]) and moves them into the output folder, `front.json`
/// last, listing `files` (names) besides the data files; returns their paths.
pub fn write(staging: &Staging, outcome: &Outcome, files: &[String]) -> Result<Vec<PathBuf>> {
    let mut listed: Vec<String> = DATA_FILES.iter().map(|s| s.to_string()).collect();
    listed.extend(files.iter().filter(|f| !is_data_file(f)).cloned());
    for name in DATA_FILES {
        let text = match name {
            "front.csv" => outcome.front_csv(),
            "history.csv" => outcome.history_csv(),
            _ => outcome.front_json(&listed)?,
        };
        let path = staging.path().join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    }
    DATA_FILES.iter().map(|name| staging.commit(name)).collect()
}

/// Whether `name` is one of the data files ([`DATA_FILES`]).
pub fn is_data_file(name: &str) -> bool {
    DATA_FILES.contains(&name)
}

/// Indices of up to `count` front members spread along the first objective (like the paper's
/// A-D along the travel time): nearest to `count` targets from its minimum to its maximum,
/// geometrically spaced when the objective is positive (linearly otherwise); duplicates removed.
fn spread_along_first(front: &[Vec<f64>], count: usize) -> Vec<usize> {
    let f1: Vec<f64> = front.iter().map(|o| o[0]).collect();
    let (lo, hi) = f1
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mut picked: Vec<usize> = Vec::new();
    for j in 0..count {
        let t = j as f64 / (count - 1).max(1) as f64;
        let target = if lo > 0.0 {
            lo * (hi / lo).powf(t)
        } else {
            lo + t * (hi - lo)
        };
        let best = (0..f1.len())
            .min_by(|&a, &b| (f1[a] - target).abs().total_cmp(&(f1[b] - target).abs()));
        if let Some(b) = best {
            if !picked.contains(&b) {
                picked.push(b);
            }
        }
    }
    picked
}

/// The summary table: run, front size, extremes, knee point and a few solutions spread along the
/// first objective.
pub fn summary(outcome: &Outcome) -> String {
    let mut s = String::new();
    let c = &outcome.config;
    let r = &outcome.result;
    let _ = writeln!(
        s,
        "plan: {} ({} MOPSO, seed {}): {} particles × {} iterations, archive {}",
        outcome.problem, c.algorithm, c.seed, c.population, c.iterations, c.archive
    );
    if let Ok(serde_json::Value::Object(settings)) = serde_json::to_value(&outcome.settings) {
        for (key, value) in &settings {
            let _ = writeln!(s, "  {key}: {value}");
        }
    }
    let _ = writeln!(
        s,
        "backend {}: {} evaluations in {:.3} s",
        r.backend, r.evaluations, outcome.seconds
    );
    let hv = outcome
        .final_hypervolume()
        .map_or("n/a".into(), |h| format!("{h:.6}"));
    let _ = writeln!(
        s,
        "front: {} solutions, {} feasible; hypervolume {hv} (reference {:?})",
        r.front.len(),
        outcome.feasible_count(),
        r.hv_reference
    );
    if r.front.is_empty() {
        return s;
    }
    let front: Vec<Vec<f64>> = r.front.iter().map(|f| f.objectives.clone()).collect();
    let names = &outcome.objective_names;
    let mut rows: Vec<(String, usize)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let best = (0..front.len()).min_by(|&a, &b| front[a][i].total_cmp(&front[b][i]));
        if let Some(b) = best {
            rows.push((format!("min {name}"), b));
        }
    }
    if let Ok(knee) = select(&front, &Method::Knee) {
        rows.push(("knee".into(), knee.index));
    }
    for (j, idx) in spread_along_first(&front, 4).into_iter().enumerate() {
        rows.push((((b'A' + j as u8) as char).to_string(), idx));
    }
    let _ = write!(s, "{:>8}", "");
    for name in names {
        let _ = write!(s, " {name:>12}");
    }
    let _ = writeln!(
        s,
        "  feasible  {}",
        outcome.decision_prefix.trim_end_matches('_')
    );
    for (label, idx) in rows {
        let sol = &r.front[idx];
        let _ = write!(s, "{label:>8}");
        for v in &sol.objectives {
            let _ = write!(s, " {v:>12.6}");
        }
        let x: Vec<String> = sol.x.iter().take(8).map(|v| format!("{v:.4}")).collect();
        let more = if sol.x.len() > 8 { ", …" } else { "" };
        let _ = writeln!(
            s,
            "  {:>8}  [{}{more}]",
            if sol.feasible() { "yes" } else { "NO" },
            x.join(", ")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_picks_ends_and_geometric_middle() {
        let front: Vec<Vec<f64>> = [1.0, 2.0, 4.0, 8.0, 9.0]
            .iter()
            .map(|&t| vec![t, 1.0 / t])
            .collect();
        // targets 1, 2.08, 4.33, 9
        assert_eq!(spread_along_first(&front, 4), vec![0, 1, 2, 4]);
        let lin: Vec<Vec<f64>> = [-1.0, 0.0, 1.0].iter().map(|&t| vec![t, -t]).collect();
        assert_eq!(spread_along_first(&lin, 3), vec![0, 1, 2]);
        assert_eq!(spread_along_first(&lin[..1], 4), vec![0]);
    }
}
