//! `front.json`, the file `trajswarm plan` writes and `select` and `export` read: one typed
//! [`FrontFile`] for both, so that what is written is what is read.
//!
//! Every field has a default, so a hand-made file needs only `{"front": [{"objectives": [..],
//! "times": [..] or "dt": [..]}, ...]}`; unknown keys are ignored. To extend the format, add an
//! `Option` field with `#[serde(default, skip_serializing_if = "Option::is_none")]`: older files
//! still read, and runs that do not set it do not write it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mopso::{MopsoConfig, Variant};
use crate::pareto::decision::{Choice, Method, select};

/// A run's front file: its settings, its results and its front.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FrontFile {
    /// Problem name (`"trajectory"`, `"zdt1"`, …).
    pub problem: String,
    /// The MOPSO variant that ran.
    pub algorithm: Variant,
    /// Seed of the run.
    pub seed: u64,
    /// Particles.
    pub population: usize,
    /// Iterations after the initial swarm.
    pub iterations: usize,
    /// Archive cap.
    pub archive: usize,
    /// Every optimiser setting of the run.
    pub settings: MopsoConfig,
    /// Problem-specific settings (scenario name, joint names, backend choice, caps, IGD).
    #[serde(flatten)]
    pub run: RunSettings,
    /// The evaluator's description (the adapter name on the GPU).
    pub backend: String,
    /// Evaluations made.
    pub evaluations: usize,
    /// Wall times.
    pub timing: Timing,
    /// Reference point of the hypervolume.
    pub hv_reference: Vec<f64>,
    /// Hypervolume of the final archive's feasible members (`None`: not computed).
    pub hypervolume: Option<f64>,
    /// Members of the front.
    pub front_size: usize,
    /// Feasible members of the front.
    pub feasible_count: usize,
    /// How the reported rows were checked against the CPU reference (trajectory runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_check: Option<ReferenceCheck>,
    /// `select --out`: which entry of which file this one is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub selected: Option<Selection>,
    /// The files this run wrote into its folder (names), this file included.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<String>,
    /// The solutions, in front order.
    pub front: Vec<FrontEntry>,
}

/// The settings of a run that depend on its problem; each is written only when set.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunSettings {
    /// Name of the scenario planned on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// The robot's joint names, base to tip (`joint i` for a joint without a name).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_names: Option<Vec<String>>,
    /// Which backend ran and why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backend_choice: Option<String>,
    /// Upper bounds on the objectives (`None`: uncapped).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective_caps: Option<Vec<Option<f64>>>,
    /// IGD of a benchmark front against its true front.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub igd: Option<f64>,
    /// Points of the benchmark's true front.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub true_front_points: Option<usize>,
    /// The search that ran: `"refined"` (the default) or `"paper"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<crate::planner::Method>,
    /// The budget of evaluations of a refined run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<usize>,
    /// What the refinement of a refined run did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refinement: Option<crate::planner::RefineStats>,
    /// `true`: the run was interrupted (SIGINT, SIGTERM) and this is the front of the
    /// generations it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interrupted: Option<bool>,
    /// The checkpoint the run was resumed from (`plan --resume`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resumed_from: Option<String>,
    /// The front file whose members started the swarm (`plan --init`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_front: Option<String>,
}

/// Wall times of a run \[s\].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Timing {
    /// The optimisation \[s\].
    pub optimise_s: f64,
}

/// The reported rows are the CPU's float64 evaluation of the front; this records how the
/// optimiser's own values (the backend's, float32 on the GPU) compare with them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReferenceCheck {
    /// Where the reported rows come from, e.g. `"cpu f64"`.
    pub reported_from: String,
    /// Members whose feasibility differs between the backend and the reference.
    pub feasibility_disagreements: usize,
    /// Members with an objective differing by more than [`ReferenceCheck::tolerance`]
    /// (relative).
    pub objective_disagreements: usize,
    /// Largest relative objective difference `|f_backend - f_ref| / max(|f_ref|, 1e-12)`.
    pub max_objective_rel_diff: f64,
    /// The relative tolerance of the objective comparison.
    pub tolerance: f64,
}

/// Where a selected entry came from (`select --out`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Selection {
    /// The front file it was chosen from.
    pub from: String,
    /// Its index there.
    pub index: usize,
    /// The selection method.
    pub method: String,
    /// The method's score.
    pub score: f64,
}

/// Constraint ratios `max |x_j| / limit_j` per joint, by category
/// ([`crate::problem::trajectory::TrajectoryDetails::ratios`]; absent categories read as
/// empty, so front files written before the jerk limit read too).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Ratios {
    /// Angle ratios, `max |q - centre| / half-range` of the angle range.
    pub angle: Vec<f64>,
    /// Velocity ratios.
    pub velocity: Vec<f64>,
    /// Acceleration ratios.
    pub acceleration: Vec<f64>,
    /// Jerk ratios (0 where the jerk is unlimited).
    pub jerk: Vec<f64>,
    /// Torque ratios.
    pub torque: Vec<f64>,
}

impl From<[Vec<f64>; 5]> for Ratios {
    /// The ratios in [`crate::problem::trajectory::CATEGORIES`] order.
    fn from([angle, velocity, acceleration, jerk, torque]: [Vec<f64>; 5]) -> Self {
        Ratios {
            angle,
            velocity,
            acceleration,
            jerk,
            torque,
        }
    }
}

/// One solution of a front file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrontEntry {
    /// Time intervals \[s\] (the decision vector of a trajectory run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<Vec<f64>>,
    /// Via times `t_0 = 0, …, t_m` \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<f64>>,
    /// The decision vector of a benchmark run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<Vec<f64>>,
    /// Objectives `[S1 [s], S2 [rad/s²], S3 [rad/s³]]` (or `f1…` of a benchmark).
    pub objectives: Vec<f64>,
    /// Constraint ratios of a trajectory run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratios: Option<Ratios>,
    /// Whether every constraint holds (absent: unknown, taken as feasible).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible: Option<bool>,
}

impl FrontEntry {
    /// Via times \[s\]: `times`, or `[0, cumulative sums of dt]`.
    pub fn via_times(&self) -> Result<Vec<f64>> {
        match (&self.times, &self.dt) {
            (Some(t), _) => Ok(t.clone()),
            (None, Some(dt)) => {
                let mut t = vec![0.0];
                for d in dt {
                    t.push(t[t.len() - 1] + d);
                }
                Ok(t)
            }
            (None, None) => Err(Error::invalid(
                "front entry",
                "has neither `times` nor `dt`",
            )),
        }
    }
}

/// Reads a front file; an empty front is an error.
pub fn read_front(path: &Path) -> Result<FrontFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let doc: FrontFile = serde_json::from_str(&text).map_err(|e| Error::Parse {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    if doc.front.is_empty() {
        return Err(Error::invalid(
            path.display().to_string(),
            "the front is empty",
        ));
    }
    Ok(doc)
}

/// Chooses an entry by `method` among the feasible ones (all of them when none is marked
/// feasible); returns its index in `entries` and the method's score.
pub fn choose(entries: &[FrontEntry], method: &Method) -> Result<Choice> {
    let feasible: Vec<usize> = (0..entries.len())
        .filter(|&i| entries[i].feasible != Some(false))
        .collect();
    let pool: Vec<usize> = if feasible.is_empty() {
        (0..entries.len()).collect()
    } else {
        feasible
    };
    let rows: Vec<&[f64]> = pool
        .iter()
        .map(|&i| entries[i].objectives.as_slice())
        .collect();
    let c = select(&rows, method)?;
    Ok(Choice {
        index: pool[c.index],
        score: c.score,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(obj: [f64; 3], feasible: Option<bool>) -> FrontEntry {
        FrontEntry {
            dt: Some(vec![1.0, 2.0]),
            objectives: obj.to_vec(),
            feasible,
            ..FrontEntry::default()
        }
    }

    #[test]
    fn infeasible_entries_are_skipped_while_feasible_ones_exist() {
        let e = vec![
            entry([3.0, 9.0, 9.0], Some(false)),
            entry([4.0, 2.0, 2.0], Some(true)),
            entry([9.0, 0.5, 0.5], None),
        ];
        let fastest = Method::Constrained(vec![None, None, None]);
        assert_eq!(choose(&e, &fastest).unwrap().index, 1);
        let all_bad = vec![
            entry([3.0, 9.0, 9.0], Some(false)),
            entry([4.0, 2.0, 2.0], Some(false)),
        ];
        assert_eq!(choose(&all_bad, &fastest).unwrap().index, 0);
    }

    #[test]
    fn times_come_from_dt_when_absent() {
        assert_eq!(
            entry([1.0; 3], None).via_times().unwrap(),
            vec![0.0, 1.0, 3.0]
        );
        let none = FrontEntry {
            objectives: vec![1.0],
            ..FrontEntry::default()
        };
        assert!(none.via_times().is_err());
    }

    /// What is written is what is read: every field survives a round trip, and a minimal
    /// hand-made file reads with defaults.
    #[test]
    fn the_typed_file_round_trips() {
        let file = FrontFile {
            problem: "trajectory".into(),
            seed: 7,
            population: 20,
            run: RunSettings {
                scenario: Some("paper".into()),
                objective_caps: Some(vec![None, Some(1.5), None]),
                ..RunSettings::default()
            },
            hypervolume: Some(0.5),
            reference_check: Some(ReferenceCheck {
                feasibility_disagreements: 2,
                ..ReferenceCheck::default()
            }),
            files: vec!["front.json".into()],
            front: vec![FrontEntry {
                ratios: Some(Ratios {
                    torque: vec![0.5, 0.25],
                    ..Ratios::default()
                }),
                ..entry([1.0, 2.0, 3.0], Some(true))
            }],
            ..FrontFile::default()
        };
        let text = serde_json::to_string(&file).unwrap();
        assert!(text.contains(r#""scenario":"paper""#), "{text}");
        let back: FrontFile = serde_json::from_str(&text).unwrap();
        assert_eq!(back, file);
        let minimal: FrontFile =
            serde_json::from_str(r#"{"front":[{"dt":[1,2],"objectives":[1,2,3]}]}"#).unwrap();
        assert_eq!(minimal.front[0].dt.as_deref(), Some(&[1.0, 2.0][..]));
        assert_eq!(minimal.run, RunSettings::default());
    }

    #[test]
    fn files_are_parsed_with_clear_errors() {
        let dir = std::env::temp_dir().join(format!("trajswarm-front-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("front.json");
        std::fs::write(&good, r#"{"front":[{"times":[0,1,2],"objectives":[2,1,1],"ratios":{},"feasible":true}],"seed":1}"#).unwrap();
        let f = read_front(&good).unwrap();
        assert_eq!(f.front[0].times.as_deref(), Some(&[0.0, 1.0, 2.0][..]));
        assert_eq!(f.run.scenario, None);
        std::fs::write(
            &good,
            r#"{"scenario":"paper","front":[{"dt":[1],"objectives":[1,1,1]}]}"#,
        )
        .unwrap();
        assert_eq!(
            read_front(&good).unwrap().run.scenario.as_deref(),
            Some("paper")
        );
        let bad = dir.join("bad.json");
        std::fs::write(&bad, r#"{"front":[{"times":[0,1]}]}"#).unwrap();
        let err = read_front(&bad).unwrap_err().to_string();
        assert!(err.contains("objectives"), "{err}");
        std::fs::write(&bad, r#"{"front":[]}"#).unwrap();
        assert!(read_front(&bad).unwrap_err().to_string().contains("empty"));
        assert!(read_front(&dir.join("missing.json")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
