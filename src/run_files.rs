//! A run's data files, what `trajswarm plan` leaves behind and what [`Outcome::save`] writes
//! for a library user: `front.json`, `front.csv`, `history.csv`, `archive.json`, `archive.csv`.
//!
//! * `front.json`: `{"problem", "algorithm", "seed", "population", "iterations", "archive",
//!   "settings": {every MopsoConfig key}, …problem-specific settings (scenario name and
//!   `joint_names`; IGD for benchmarks)…, "backend", "evaluations", "timing": {"optimise_s"}, "hv_reference",
//!   "hypervolume", "front_size", "feasible_count", "reference_check", "files", "front": [...]}`
//!   (the typed [`crate::front_file::Front`], which `select` and `export` read); a
//!   trajectory front entry is `{"dt", "times", "objectives", "ratios": {"angle", "velocity",
//!   "acceleration", "jerk", "torque"}, "feasible"}`, a benchmark entry `{"x", "objectives",
//!   "feasible"}`.
//! * `front.csv`: `index, objectives…, feasible, violation, decision variables…`, sorted by the
//!   first objective.
//! * `history.csv`: `iteration, evaluations, archive_size, swarm_feasible, archive_feasible,
//!   hypervolume, best_<objective>…` (iteration 0 = the initial swarm; refinement rounds follow
//!   the swarm's iterations).
//! * `archive.json` (`{"problem", "objective_names", "evaluations", "size", "archive": [{"x",
//!   "objectives", "violation", "feasible"}…]}`) and `archive.csv` (as `front.csv`): the whole
//!   archive the front was chosen from.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::error::{Error, Result};
use crate::front_file::{Front, Timing};
use crate::mopso::{RunResult, Solution};
use crate::output_dir::{Staging, remove_stale};

/// The names of the data files, in the order they are moved into place (`front.json` last:
/// once it is there, the files it lists are).
pub const DATA_FILES: [&str; 5] = [
    "front.csv",
    "history.csv",
    "archive.csv",
    "archive.json",
    "front.json",
];

/// A finished run with everything the files and the summary need.
pub struct Outcome {
    /// Column names of the objectives.
    pub objective_names: Vec<String>,
    /// The optimiser's result. For a trajectory run its front's objectives, constraints and
    /// violations are the CPU's float64 re-evaluation ([`Front::reference_check`] compares).
    pub result: RunResult,
    /// The run's front: settings, counts and `front.json`'s entries, one per front member, in
    /// front order.
    pub front: Front,
    /// Prefix of the decision-variable columns in `front.csv` (`"x_"`, `"dt_"`).
    pub decision_prefix: &'static str,
    /// The run's name in the summary and the pictures (e.g. `"improved, refined"`).
    pub label: String,
    /// Published points to set the front against in the summary, `(name, objectives)`: the
    /// paper's Table 4 points on the paper scenario, none elsewhere.
    pub reference_points: Vec<(String, Vec<f64>)>,
}

impl Outcome {
    /// The outcome of a run whose front is `front` and result `result`, optimised in `seconds`
    /// \[s\], labelled by its variant and without reference points.
    pub fn new(
        objective_names: Vec<String>,
        mut front: Front,
        result: RunResult,
        seconds: f64,
    ) -> Self {
        front.timing = Timing {
            optimise_s: seconds,
        };
        Self {
            label: front.algorithm.to_string(),
            reference_points: Vec::new(),
            objective_names,
            result,
            front,
            decision_prefix: "x_",
        }
    }

    /// The `front.json` document, listing `files` as the run's files.
    pub fn front_file(&self, files: &[String]) -> Front {
        Front {
            files: files.to_vec(),
            ..self.front.clone()
        }
    }

    /// Writes the data files into `dir` atomically (staged, then moved into place,
    /// `front.json` last) and removes data files of an earlier run there that this one did not
    /// write; returns their paths.
    pub fn save(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let staging = Staging::new(dir)?;
        let paths = write(&staging, self, &[])?;
        remove_stale(dir, is_data_file, &paths)?;
        Ok(paths)
    }

    /// `archive.json`: every archive member (the front is chosen from them) with its decision
    /// vector, objectives, total violation and feasibility.
    pub fn archive_json(&self) -> Result<String> {
        let members: Vec<Value> = self
            .result
            .archive
            .iter()
            .map(|m| {
                json!({
                    "x": m.x,
                    "objectives": m.objectives,
                    "violation": m.violation,
                    "feasible": m.feasible(),
                })
            })
            .collect();
        let doc = json!({
            "problem": self.front.problem,
            "objective_names": self.objective_names,
            "evaluations": self.result.evaluations,
            "size": members.len(),
            "archive": members,
        });
        serde_json::to_string(&doc)
            .map(|t| t + "\n")
            .map_err(|e| Error::invalid("archive.json", e.to_string()))
    }

    /// `front.csv`: the front's members ([`Outcome::members_csv`]).
    pub fn front_csv(&self) -> String {
        self.members_csv(&self.result.front)
    }

    /// `members` as CSV: `index, objectives…, feasible, violation, decision variables…`
    /// (`front.csv`, `archive.csv`).
    pub fn members_csv(&self, members: &[Solution]) -> String {
        let mut s = String::from("index");
        for name in &self.objective_names {
            let _ = write!(s, ",{name}");
        }
        s.push_str(",feasible,violation");
        let n_vars = members.first().map_or(0, |f| f.x.len());
        for d in 1..=n_vars {
            let _ = write!(s, ",{}{d}", self.decision_prefix);
        }
        s.push('\n');
        for (i, sol) in members.iter().enumerate() {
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

    /// `history.csv`: one line per generation (see the module docs).
    pub fn history_csv(&self) -> String {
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
            "archive.csv" => outcome.members_csv(&outcome.result.archive),
            "archive.json" => outcome.archive_json()?,
            _ => outcome.front_file(&listed).to_json()?,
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
