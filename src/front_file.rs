//! [`Front`]: a planned run's front as a value (its members with their objectives, constraint
//! ratios and feasibility, and the settings that made it), built from a [`Planned`] run by
//! [`Front::of_run`] or, for a trajectory problem, [`Front::of_trajectory`]; and `front.json`,
//! its serialisation, which `trajswarm plan` writes and `select` and `export` read (one typed
//! value for both, so that what is written is what is read).
//!
//! Every field has a default, so a hand-made file needs only `{"front": [{"objectives": [..],
//! "times": [..] or "dt": [..]}, ...]}`; unknown keys are ignored. To extend the format, add an
//! `Option` field with `#[serde(default, skip_serializing_if = "Option::is_none")]`: older files
//! still read, and runs that do not set it do not write it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::eval::ObjectiveCaps;
use crate::indicators::hypervolume;
use crate::mopso::{MopsoConfig, Solution, Variant};
use crate::pareto::decision::{Choice, Method, select};
use crate::pareto::violation;
use crate::planner::{self, PlanConfig, Planned};
use crate::problem::trajectory::TrajectoryProblem;
use crate::scenario::Scenario;

/// A planned run's front: its settings, its results and its members; `front.json` is its
/// serialisation ([`Front::to_json`], [`read_front`]).
///
/// ```
/// use trajswarm::Front;
/// use trajswarm::eval::{CpuEvaluator, ObjectiveCaps};
/// use trajswarm::mopso::MopsoConfig;
/// use trajswarm::pareto::decision::Method;
/// use trajswarm::planner::{PlanConfig, plan};
/// use trajswarm::scenario::Scenario;
///
/// let problem = Scenario::load(None)?.problem()?; // the paper scenario
/// let config = PlanConfig {
///     swarm: MopsoConfig { population: 30, archive: 10, ..MopsoConfig::default() },
///     budget: Some(1_500),
///     ..PlanConfig::default()
/// };
/// let mut planned = plan(&config, &mut CpuEvaluator::new(&problem), |_| {})?;
/// let front = Front::of_trajectory(&config, &mut planned, &problem, &ObjectiveCaps::default())?;
/// assert_eq!(front.front.len(), front.front_size);
/// let knee = &front.front[front.select(&Method::Knee)?.index];
/// let times = knee.via_times()?; // t_0 = 0 … t_m [s]
/// assert_eq!(times.len(), problem.n_intervals() + 1);
/// assert!(knee.ratios.as_ref().unwrap().torque.iter().all(|&r| r <= 1.0));
/// let text = front.to_json()?; // what front.json holds
/// assert!(text.contains("\"objectives\""));
/// # Ok::<(), trajswarm::Error>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Front {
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

/// Relative tolerance of [`ReferenceCheck`]'s objective comparison: the GPU's float32 against
/// the float64 reference (the stated objective tolerance of the GPU tests).
pub const REFERENCE_TOLERANCE: f64 = 1e-4;

impl Front {
    /// The front of `planned`, a run of `config` on the problem named `problem`: each member
    /// with its decision vector `x`, objectives and feasibility, as the run found them; the
    /// method, budget, refinement counts and whether it was interrupted as settings.
    pub fn of_run(problem: &str, config: &PlanConfig, planned: &Planned) -> Self {
        let entries = planned
            .result
            .front
            .iter()
            .map(|s| FrontEntry {
                x: Some(s.x.clone()),
                objectives: s.objectives.clone(),
                feasible: Some(s.feasible()),
                ..FrontEntry::default()
            })
            .collect();
        Self::from_entries(problem, config, planned, entries)
    }

    /// The front of `planned`, a run of `config` on the trajectory `problem` under `caps`: per
    /// member the intervals, via times, objectives, constraint ratios and feasibility, all from
    /// one float64 evaluation on the CPU ([`TrajectoryProblem::evaluate_details`]; a member
    /// outside the caps is not feasible), and the robot's joint names. The run's front takes
    /// that evaluation's objectives, constraints and violations too (so that every output
    /// agrees), and [`Front::reference_check`] counts how the optimiser's own values (float32
    /// on the GPU) differed.
    pub fn of_trajectory(
        config: &PlanConfig,
        planned: &mut Planned,
        problem: &TrajectoryProblem,
        caps: &ObjectiveCaps,
    ) -> Result<Self> {
        let mut check = ReferenceCheck {
            reported_from: "cpu (f64)".into(),
            tolerance: REFERENCE_TOLERANCE,
            ..ReferenceCheck::default()
        };
        let entries = planned
            .result
            .front
            .iter_mut()
            .map(|s| reference_entry(s, problem, caps, &mut check))
            .collect::<Result<Vec<_>>>()?;
        let mut front = Self::from_entries("trajectory", config, planned, entries);
        front.reference_check = Some(check);
        front.run.joint_names = Some(
            problem
                .robot()
                .joint_names()
                .into_iter()
                .map(String::from)
                .collect(),
        );
        if !caps.is_empty() {
            front.run.objective_caps = Some(caps.caps().to_vec());
        }
        Ok(front)
    }

    fn from_entries(
        problem: &str,
        config: &PlanConfig,
        planned: &Planned,
        entries: Vec<FrontEntry>,
    ) -> Self {
        let (c, r) = (&planned.swarm, &planned.result);
        let refined = config.method == planner::Method::Refined;
        Self {
            problem: problem.into(),
            algorithm: c.algorithm,
            seed: c.seed,
            population: c.population,
            iterations: c.iterations,
            archive: c.archive,
            settings: c.clone(),
            run: RunSettings {
                method: Some(config.method),
                budget: refined.then(|| config.budget()),
                refinement: refined.then(|| planned.refine.clone()),
                interrupted: planned.interrupted.then_some(true),
                ..RunSettings::default()
            },
            backend: r.backend.clone(),
            evaluations: r.evaluations,
            timing: Timing::default(),
            hv_reference: r.hv_reference.clone(),
            hypervolume: feasible_hypervolume(&r.front, &r.hv_reference),
            front_size: r.front.len(),
            feasible_count: r.front.iter().filter(|s| s.feasible()).count(),
            reference_check: None,
            selected: None,
            files: Vec::new(),
            front: entries,
        }
    }

    /// The entry chosen by `method` among the feasible ones ([`choose`]).
    pub fn select(&self, method: &Method) -> Result<Choice> {
        choose(&self.front, method)
    }

    /// How this front, read from `file`, and `scenario` disagree: the scenario name or the
    /// joint names it records (where it records them) are not the scenario's. The message
    /// names the file and, for another scenario, ends with `how_to_pass`, the caller's way of
    /// giving the right one; `None` when they agree.
    pub fn scenario_mismatch(
        &self,
        file: &Path,
        scenario: &Scenario,
        how_to_pass: &str,
    ) -> Option<String> {
        if let Some(name) = self.run.scenario.as_ref().filter(|n| **n != scenario.name) {
            return Some(format!(
                "{} was planned on scenario {name:?}, not {:?}: {how_to_pass}",
                file.display(),
                scenario.name
            ));
        }
        let names = scenario.robot.joint_names();
        let planned = self.run.joint_names.as_ref().filter(|n| **n != names)?;
        Some(format!(
            "{} was planned for the joints {planned:?}, the scenario's robot has {names:?}",
            file.display()
        ))
    }

    /// `front.json`'s text: pretty-printed JSON with a final newline.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self)
            .map(|t| t + "\n")
            .map_err(|e| Error::invalid("front.json", e.to_string()))
    }
}

/// Hypervolume of the feasible members of `front` against `reference` (`None` above three
/// objectives, or when the reference does not fit).
pub fn feasible_hypervolume(front: &[Solution], reference: &[f64]) -> Option<f64> {
    if reference.len() > 3 {
        return None;
    }
    let f: Vec<f64> = front
        .iter()
        .filter(|s| s.feasible())
        .flat_map(|s| s.objectives.iter().copied())
        .collect();
    hypervolume(&f, reference).ok()
}

/// The entry of member `s` from its float64 evaluation (see [`Front::of_trajectory`]); `s`
/// takes that evaluation's values, and `check` counts how its own differed.
fn reference_entry(
    s: &mut Solution,
    problem: &TrajectoryProblem,
    caps: &ObjectiveCaps,
    check: &mut ReferenceCheck,
) -> Result<FrontEntry> {
    let d = problem.evaluate_details(&s.x)?;
    let objectives = d.objectives.as_array().to_vec();
    let mut constraints = d.constraints.clone();
    constraints.extend(caps.constraints(&objectives));
    let reported_violation = violation(&constraints);
    if (reported_violation == 0.0) != s.feasible() {
        check.feasibility_disagreements += 1;
    }
    let worst = s
        .objectives
        .iter()
        .zip(&objectives)
        .map(|(a, b)| (a - b).abs() / b.abs().max(1e-12))
        .fold(0.0, f64::max);
    if worst > REFERENCE_TOLERANCE {
        check.objective_disagreements += 1;
    }
    check.max_objective_rel_diff = check.max_objective_rel_diff.max(worst);
    let entry = FrontEntry {
        dt: Some(s.x.clone()),
        times: Some(d.times),
        objectives: objectives.clone(),
        ratios: Some(Ratios::from(d.ratios)),
        feasible: Some(reported_violation == 0.0),
        ..FrontEntry::default()
    };
    s.objectives = objectives;
    s.constraints = constraints;
    s.violation = reported_violation;
    Ok(entry)
}

/// Reads a front file; an empty front is an error.
pub fn read_front(path: &Path) -> Result<Front> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let doc: Front = serde_json::from_str(&text).map_err(|e| Error::Parse {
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
        let file = Front {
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
            ..Front::default()
        };
        let text = serde_json::to_string(&file).unwrap();
        assert!(text.contains(r#""scenario":"paper""#), "{text}");
        let back: Front = serde_json::from_str(&text).unwrap();
        assert_eq!(back, file);
        let minimal: Front =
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
