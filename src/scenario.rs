//! Scenario files (TOML): a robot, via points, bounds, boundary conditions, limits, evaluation,
//! optimiser and output settings, everything a planning run needs. The paper's scenario
//! (`scenarios/paper.toml`) is embedded ([`PAPER_TOML`], [`Scenario::paper`]) and is the default
//! everywhere; it documents every key.
//!
//! ## Format
//!
//! ```toml
//! name = "paper"                       # optional
//! description = "…"                    # optional
//!
//! [robot]                              # exactly one of:
//! preset = "puma560"                   #   a built-in robot
//! # file = "robot.toml"                #   a robot file (RobotModel::from_toml_str), relative
//!                                      #   to the scenario file
//! [via]                                # exactly one of:
//! joints = [[…], …]                    #   joint angles [rad], one row per via point (>= 2)
//! # [[via.points]]                     #   or a list of points, each with exactly one of
//! # joints = […]                       #     joint angles [rad]
//! # pose = [[…4], […4], […4], [0,0,0,1]]  # the tool frame in the base frame (rows; metres),
//! # reference = […]                    #     solved by IK for any robot (robot::ik_closest:
//!                                      #     closed form or numerical; for a redundant arm
//!                                      #     the nearest point of the continuum): the
//!                                      #     solution closest to `reference` if
//!                                      #     given, else to the previous via point (the zero
//!                                      #     configuration for the first), preferring
//!                                      #     solutions within the angle limits
//! [bounds]
//! dt = [0.75, 7.0]                     # [min, max] of every interval [s] (default: paper)
//! [boundary]                           # optional, each key optional, default 0
//! start_velocity = […]                 # [rad/s]; also start_acceleration, end_velocity,
//!                                      # end_acceleration [rad/s²]
//! [limits]                             # optional overrides of the robot's limits, each key
//! angle = […]                          #   optional: |q| <= angle [rad] (> 0), or instead
//! # angle_lower = […]                  #   angle_lower <= q <= angle_upper [rad] (both
//! # angle_upper = […]                  #   together, lower < upper, never with `angle`);
//!                                      #   velocity [rad/s], acceleration [rad/s²],
//! # jerk = […]                         #   jerk [rad/s³] (> 0; inf = none, the default),
//!                                      #   torque [N·m], each > 0
//! [evaluation]
//! torque_samples = 200                 # torque samples per trajectory (default 200)
//! torque_tolerance = 1e-3              # relative error bound of each torque maximum
//!                                      # (default 1e-3, 1e-9 to 0.1; crate::trajectory::torque_bound)
//! [objectives]                         # optional upper bounds (caps) on the objectives, as
//! max_s1 = 5.0                         #   constraints (crate::eval::Capped): total time [s],
//! # max_s2 = 1.0                       #   Σ RMS acceleration [rad/s²],
//! # max_s3 = 1.0                       #   Σ RMS jerk [rad/s³]
//! [optimizer]                          # the planner's keys (crate::planner::PlanConfig) and
//!                                      # the swarm's (crate::mopso::MopsoConfig)
//! [output]
//! dir = "trajswarm-out"                # relative to the working directory
//! plots = true
//! rate = 1000.0                        # export sample rate [Hz]
//! ```
//!
//! Unknown keys are errors, and so are impossible values (wrong lengths, NaN, inverted bounds,
//! unreachable poses); the message names the key, e.g. `bounds.dt`, `via.joints[2]`,
//! `limits.torque[4]`.

use std::path::{Path, PathBuf};

use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::eval::ObjectiveCaps;
use crate::planner::{Overrides, PlanConfig};
use crate::problem::trajectory::{
    DEFAULT_TORQUE_SAMPLES, DEFAULT_TORQUE_TOLERANCE, PAPER_DT_BOUNDS, TrajectoryProblem,
};
use crate::robot::{JointLimits, RobotModel, TomlLimits, ik_closest};
use crate::trajectory::{BoundaryConditions, check_finite};

/// The paper's scenario, as shipped in `scenarios/paper.toml`.
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");

/// The names accepted by `[robot] preset`.
pub const ROBOT_PRESETS: [&str; 1] = ["puma560"];

/// Output settings of a planning run (`[output]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// Output folder, relative to the working directory.
    #[serde(default = "default_dir")]
    pub dir: PathBuf,
    /// Whether plots are written.
    #[serde(default = "default_true")]
    pub plots: bool,
    /// Sample rate of exported trajectories \[Hz\].
    #[serde(default = "default_rate")]
    pub rate: f64,
}

fn default_dir() -> PathBuf {
    PathBuf::from("trajswarm-out")
}
fn default_true() -> bool {
    true
}
fn default_rate() -> f64 {
    1000.0
}

impl Default for OutputSettings {
    fn default() -> Self {
        Self {
            dir: default_dir(),
            plots: true,
            rate: default_rate(),
        }
    }
}

/// A resolved scenario: via points in joint space, the robot loaded, defaults filled in.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Scenario name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The robot.
    pub robot: RobotModel,
    /// Where the robot came from: the preset name or the robot file's path.
    pub robot_source: String,
    /// Via points, one row of joint angles \[rad\] per point (IK already applied to poses).
    pub via: Vec<Vec<f64>>,
    /// Bounds on every time interval `[min, max]` \[s\].
    pub dt_bounds: (f64, f64),
    /// Start/end velocities [rad/s] and accelerations [rad/s²].
    pub boundary: BoundaryConditions,
    /// Joint limits (the robot's, with the scenario's overrides).
    pub limits: JointLimits,
    /// Torque samples per trajectory.
    pub torque_samples: usize,
    /// Relative error bound of each torque maximum
    /// ([`crate::trajectory::torque_bound`]).
    pub torque_tolerance: f64,
    /// Upper bounds on `[S1, S2, S3]` (`[objectives] max_s1`, …), none by default.
    pub caps: ObjectiveCaps,
    /// Output settings.
    pub output: OutputSettings,
    /// The `[optimizer]` table: the planner's settings and the swarm's
    /// ([`PlanConfig::swarm`]), missing keys at their defaults. Valid: its
    /// [`PlanConfig::resolved_swarm`] succeeds.
    pub optimizer: PlanConfig,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    robot: RawRobot,
    via: RawVia,
    #[serde(default)]
    bounds: RawBounds,
    #[serde(default)]
    boundary: RawBoundary,
    #[serde(default)]
    limits: TomlLimits,
    #[serde(default)]
    evaluation: RawEvaluation,
    #[serde(default, skip_serializing_if = "RawObjectives::is_empty")]
    objectives: RawObjectives,
    #[serde(default)]
    optimizer: toml::Table,
    #[serde(default)]
    output: OutputSettings,
}

/// Reads a scenario's `[optimizer]` table into the planner's configuration: `method`
/// (`"refined"` or `"paper"`), `budget`, `swarm_share`, `polish_share` and `improve_on` are the
/// planner's keys; `iterations`, when present, fixes the swarm's iterations
/// ([`PlanConfig::iterations`]); every other key is the swarm's
/// ([`MopsoConfig`](crate::mopso::MopsoConfig)), missing ones at their defaults. An unknown key
/// or a wrong type is an error naming it; the swarm's settings are validated
/// ([`MopsoConfig::validate`](crate::mopso::MopsoConfig::validate)), the whole by
/// [`PlanConfig::resolved_swarm`] (in [`resolve`]).
fn plan_config(table: &toml::Table) -> Result<PlanConfig> {
    let mut rest = table.clone();
    let mut config = PlanConfig::default();
    if let Some(v) = rest.remove("method") {
        config.method = v
            .try_into()
            .map_err(|e: toml::de::Error| Error::invalid("method", e.message().to_string()))?;
    }
    if let Some(v) = rest.remove("budget") {
        let b: i64 = v
            .try_into()
            .map_err(|e: toml::de::Error| Error::invalid("budget", e.message().to_string()))?;
        config.budget = Some(
            usize::try_from(b)
                .map_err(|_| Error::invalid("budget", format!("{b} (must be >= 0)")))?,
        );
    }
    if let Some(v) = rest.remove("improve_on") {
        config.improve_on = v.try_into().map_err(|e: toml::de::Error| {
            Error::invalid(
                "improve_on",
                format!("{} (expected a list of objective vectors)", e.message()),
            )
        })?;
    }
    if let Some(v) = rest.remove("swarm_share") {
        config.swarm_share = v
            .try_into()
            .map_err(|e: toml::de::Error| Error::invalid("swarm_share", e.message().to_string()))?;
    }
    if let Some(v) = rest.remove("polish_share") {
        config.polish_share = Some(v.try_into().map_err(|e: toml::de::Error| {
            Error::invalid("polish_share", e.message().to_string())
        })?);
    }
    let given_iterations = rest.contains_key("iterations");
    // MopsoConfig is `deny_unknown_fields`: an unknown key is refused by name
    config.swarm = toml::Value::Table(rest)
        .try_into()
        .map_err(|e: toml::de::Error| Error::invalid("optimizer", e.message().to_string()))?;
    config.swarm.validate()?;
    if given_iterations {
        config.iterations = Some(config.swarm.iterations);
    }
    Ok(config)
}

/// The `[optimizer]` table of `plan`, every setting written out but the refinement's steps
/// ([`PlanConfig::poll`], not a scenario key) and the swarm's `iterations`, which is written
/// as [`PlanConfig::iterations`] (when given): what [`plan_config`] reads back to `plan`.
fn optimizer_table(plan: &PlanConfig) -> toml::Table {
    let mut t = toml::Table::try_from(&plan.swarm)
        .expect("a swarm configuration serialises to TOML (a seed up to 2^63 - 1)");
    t.remove("iterations");
    let planner = [
        ("method", Some(toml::Value::from(plan.method.to_string()))),
        ("budget", plan.budget.map(toml_integer)),
        ("iterations", plan.iterations.map(toml_integer)),
        ("swarm_share", Some(toml::Value::from(plan.swarm_share))),
        ("polish_share", plan.polish_share.map(toml::Value::from)),
        (
            "improve_on",
            (!plan.improve_on.is_empty()).then(|| {
                toml::Value::try_from(&plan.improve_on).expect("objective vectors are a TOML array")
            }),
        ),
    ];
    for (key, value) in planner {
        if let Some(v) = value {
            t.insert(key.into(), v);
        }
    }
    t
}

/// A count as a TOML integer (what [`plan_config`] read it from).
fn toml_integer(n: usize) -> toml::Value {
    toml::Value::from(i64::try_from(n).expect("a count up to 2^63 - 1 (a TOML integer)"))
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    preset: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    file: Option<String>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVia {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    joints: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points: Option<Vec<RawViaPoint>>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawViaPoint {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    joints: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pose: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    reference: Option<Vec<f64>>,
}

#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBounds {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    dt: Option<Vec<f64>>,
}

#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBoundary {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start_velocity: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start_acceleration: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    end_velocity: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    end_acceleration: Option<Vec<f64>>,
}

#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEvaluation {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    torque_samples: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    torque_tolerance: Option<f64>,
}

#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObjectives {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_s1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_s2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_s3: Option<f64>,
}

impl RawObjectives {
    fn is_empty(&self) -> bool {
        self.caps().iter().all(Option::is_none)
    }

    fn caps(&self) -> Vec<Option<f64>> {
        vec![self.max_s1, self.max_s2, self.max_s3]
    }
}

/// The scenario keys of the caps on `[S1, S2, S3]`.
const CAP_KEYS: [&str; 3] = [
    "objectives.max_s1",
    "objectives.max_s2",
    "objectives.max_s3",
];

impl Scenario {
    /// The paper's scenario (embedded `scenarios/paper.toml`).
    pub fn paper() -> Self {
        // The embedded file is valid (tested).
        Self::from_toml_str(PAPER_TOML, "scenarios/paper.toml", Path::new("."))
            .expect("the embedded paper scenario is valid")
    }

    /// Reads a scenario file; a robot `file` is resolved relative to the file's folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
            what: "scenario file",
            path: path.to_path_buf(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, &path.display().to_string(), base)
    }

    /// `Some(path)` loads that file, `None` the paper scenario.
    pub fn load(path: Option<&Path>) -> Result<Self> {
        path.map_or_else(|| Ok(Self::paper()), Self::from_file)
    }

    /// Parses a scenario from TOML text; `origin` names it in errors, `base_dir` resolves a
    /// relative robot `file`.
    pub fn from_toml_str(text: &str, origin: &str, base_dir: &Path) -> Result<Self> {
        let raw: RawScenario = toml::from_str(text).map_err(|e| Error::Parse {
            path: origin.into(),
            message: e.to_string(),
        })?;
        resolve(raw, base_dir).map_err(|e| match e {
            Error::Invalid { field, reason } => Error::Parse {
                path: origin.into(),
                message: format!("invalid {field}: {reason}"),
            },
            other => other,
        })
    }

    /// The planner settings of a run of this scenario: its `[optimizer]` settings with
    /// `overrides` over them ([`PlanConfig::overridden`]), and the hypervolume reference, when
    /// they set none, that of `problem` (this scenario's [`Scenario::problem`]:
    /// [`TrajectoryProblem::default_hv_reference`]). What `trajswarm plan` runs.
    pub fn plan_config(
        &self,
        problem: &TrajectoryProblem,
        overrides: &Overrides,
    ) -> Result<PlanConfig> {
        let mut config = self.optimizer.overridden(overrides)?;
        if config.swarm.hv_reference.is_none() {
            config.swarm.hv_reference = Some(problem.default_hv_reference()?);
        }
        Ok(config)
    }

    /// The trajectory problem of this scenario.
    pub fn problem(&self) -> Result<TrajectoryProblem> {
        TrajectoryProblem::builder(self.robot.clone(), self.via.clone())
            .limits(self.limits.clone())
            .dt_bounds(self.dt_bounds.0, self.dt_bounds.1)
            .boundary_conditions(self.boundary.clone())
            .torque_samples(self.torque_samples)
            .torque_tolerance(self.torque_tolerance)
            .build()
    }

    /// The resolved scenario as TOML (via points in joint space, limits, boundary conditions
    /// and the optimiser's settings written out): a file that loads back to the same scenario.
    pub fn to_toml(&self) -> String {
        let (preset, file) = if ROBOT_PRESETS.contains(&self.robot_source.as_str()) {
            (Some(self.robot_source.clone()), None)
        } else {
            (None, Some(self.robot_source.clone()))
        };
        let raw = RawScenario {
            name: Some(self.name.clone()),
            description: Some(self.description.clone()),
            robot: RawRobot { preset, file },
            via: RawVia {
                joints: Some(self.via.clone()),
                points: None,
            },
            bounds: RawBounds {
                dt: Some(vec![self.dt_bounds.0, self.dt_bounds.1]),
            },
            boundary: RawBoundary {
                start_velocity: Some(self.boundary.start_velocity.clone()),
                start_acceleration: Some(self.boundary.start_acceleration.clone()),
                end_velocity: Some(self.boundary.end_velocity.clone()),
                end_acceleration: Some(self.boundary.end_acceleration.clone()),
            },
            limits: TomlLimits::from_limits(&self.limits),
            evaluation: RawEvaluation {
                torque_samples: Some(self.torque_samples),
                torque_tolerance: Some(self.torque_tolerance),
            },
            objectives: RawObjectives {
                max_s1: self.caps.caps()[0],
                max_s2: self.caps.caps()[1],
                max_s3: self.caps.caps()[2],
            },
            optimizer: optimizer_table(&self.optimizer),
            output: self.output.clone(),
        };
        toml::to_string(&raw).expect("a scenario serialises to TOML")
    }
}

fn resolve(raw: RawScenario, base_dir: &Path) -> Result<Scenario> {
    let (robot, robot_source) = match (raw.robot.preset, raw.robot.file) {
        (Some(p), None) => match p.as_str() {
            "puma560" => (RobotModel::puma560(), p),
            _ => {
                return Err(Error::invalid(
                    "robot.preset",
                    format!("unknown preset {p:?} (known: {})", ROBOT_PRESETS.join(", ")),
                ));
            }
        },
        (None, Some(f)) => {
            let path = base_dir.join(&f);
            (RobotModel::from_file(&path)?, f)
        }
        _ => {
            return Err(Error::invalid(
                "robot",
                "give exactly one of `preset` and `file`",
            ));
        }
    };
    let n = robot.dof();

    let limits = raw.limits.apply(robot.limits.clone(), n)?;
    limits.validate(n)?;

    let via = resolve_via(raw.via, &robot, &limits)?;
    check_via_within_angles(&via, &limits)?;

    let dt_bounds = match raw.bounds.dt {
        None => PAPER_DT_BOUNDS,
        Some(v) => {
            check_finite("bounds.dt", &v, 2)?;
            if !(v[0] > 0.0 && v[1] >= v[0]) {
                return Err(Error::invalid(
                    "bounds.dt",
                    format!("need 0 < min <= max [s], got [{}, {}]", v[0], v[1]),
                ));
            }
            (v[0], v[1])
        }
    };

    let mut boundary = BoundaryConditions::zero(n);
    for (key, given, slot) in [
        (
            "boundary.start_velocity",
            raw.boundary.start_velocity,
            &mut boundary.start_velocity,
        ),
        (
            "boundary.start_acceleration",
            raw.boundary.start_acceleration,
            &mut boundary.start_acceleration,
        ),
        (
            "boundary.end_velocity",
            raw.boundary.end_velocity,
            &mut boundary.end_velocity,
        ),
        (
            "boundary.end_acceleration",
            raw.boundary.end_acceleration,
            &mut boundary.end_acceleration,
        ),
    ] {
        if let Some(v) = given {
            check_finite(key, &v, n)?;
            *slot = v;
        }
    }
    check_boundary_within_limits(&boundary, &limits)?;

    let torque_samples = raw
        .evaluation
        .torque_samples
        .unwrap_or(DEFAULT_TORQUE_SAMPLES);
    if torque_samples == 0 {
        return Err(Error::invalid(
            "evaluation.torque_samples",
            "must be at least 1",
        ));
    }
    let out = &raw.output;
    if !(out.rate.is_finite() && out.rate > 0.0) {
        return Err(Error::invalid(
            "output.rate",
            format!("must be a positive finite rate [Hz], got {}", out.rate),
        ));
    }
    if out.dir.as_os_str().is_empty() {
        return Err(Error::invalid("output.dir", "must not be empty"));
    }

    // The optimiser's table is checked here too, so that every command rejects the same files.
    let optimizer = plan_config(&raw.optimizer).map_err(|e| prefixed("optimizer", e))?;
    optimizer
        .resolved_swarm()
        .map_err(|e| prefixed("optimizer", e))?;
    let scenario = Scenario {
        name: raw.name.unwrap_or_else(|| "unnamed".into()),
        description: raw.description.unwrap_or_default(),
        robot,
        robot_source,
        via,
        dt_bounds,
        boundary,
        limits,
        torque_samples,
        torque_tolerance: raw
            .evaluation
            .torque_tolerance
            .unwrap_or(DEFAULT_TORQUE_TOLERANCE),
        caps: ObjectiveCaps::new(raw.objectives.caps(), &CAP_KEYS)?,
        output: raw.output,
        optimizer,
    };
    // Anything the problem builder still rejects is reported under the scenario's key.
    scenario.problem().map_err(|e| match e {
        Error::Invalid { field, reason } => {
            let key = match field.as_str() {
                "dt_min" | "dt_max" => "bounds.dt".to_string(),
                "torque_samples" => "evaluation.torque_samples".to_string(),
                "torque_tolerance" => "evaluation.torque_tolerance".to_string(),
                f if f.starts_with("via") => format!("via ({f})"),
                f => f.to_string(),
            };
            Error::invalid(key, reason)
        }
        other => other,
    })?;
    Ok(scenario)
}

/// `err` with its field under the table `table` (`population` → `optimizer.population`).
fn prefixed(table: &str, err: Error) -> Error {
    match err {
        Error::Invalid { field, reason } if field != table => {
            Error::invalid(format!("{table}.{field}"), reason)
        }
        other => other,
    }
}

/// Every via point within the angle limits `angle_lower_j <= q_j <= angle_upper_j`: a via
/// point outside them makes every trajectory infeasible. The error names the point and the
/// joint.
fn check_via_within_angles(via: &[Vec<f64>], limits: &JointLimits) -> Result<()> {
    let range = limits.angle_lower.iter().zip(&limits.angle_upper);
    for (i, row) in via.iter().enumerate() {
        for (j, (&q, (&lo, &hi))) in row.iter().zip(range.clone()).enumerate() {
            if !(lo..=hi).contains(&q) {
                return Err(Error::invalid(
                    format!("via[{i}][{j}]"),
                    format!(
                        "joint {} of via point {i} is at {q:?} rad, outside its angle limits \
                         [{lo:?}, {hi:?}] rad: no trajectory through it can be feasible",
                        j + 1
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Boundary velocities and accelerations within the velocity and acceleration limits: the
/// trajectory takes these values at its ends, so beyond a limit no trajectory is feasible.
fn check_boundary_within_limits(bc: &BoundaryConditions, limits: &JointLimits) -> Result<()> {
    for (key, values, lim) in [
        (
            "boundary.start_velocity",
            &bc.start_velocity,
            &limits.velocity,
        ),
        ("boundary.end_velocity", &bc.end_velocity, &limits.velocity),
        (
            "boundary.start_acceleration",
            &bc.start_acceleration,
            &limits.acceleration,
        ),
        (
            "boundary.end_acceleration",
            &bc.end_acceleration,
            &limits.acceleration,
        ),
    ] {
        for (j, (&v, &l)) in values.iter().zip(lim).enumerate() {
            if v.abs() > l {
                return Err(Error::invalid(
                    format!("{key}[{j}]"),
                    format!(
                        "|{v:?}| is above the limit {l:?} of joint {}: no trajectory can be \
                         feasible",
                        j + 1
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn resolve_via(raw: RawVia, robot: &RobotModel, limits: &JointLimits) -> Result<Vec<Vec<f64>>> {
    let n = robot.dof();
    let via = match (raw.joints, raw.points) {
        (Some(rows), None) => {
            for (i, row) in rows.iter().enumerate() {
                check_finite(&format!("via.joints[{i}]"), row, n)?;
            }
            rows
        }
        (None, Some(points)) => {
            // IK uses the scenario's angle limits to prefer solutions.
            let mut model = robot.clone();
            model.limits = limits.clone();
            let mut rows: Vec<Vec<f64>> = Vec::with_capacity(points.len());
            for (i, p) in points.into_iter().enumerate() {
                let key = format!("via.points[{i}]");
                let row = match (p.joints, p.pose) {
                    (Some(q), None) => {
                        if p.reference.is_some() {
                            return Err(Error::invalid(
                                format!("{key}.reference"),
                                "only a pose takes a reference",
                            ));
                        }
                        check_finite(&format!("{key}.joints"), &q, n)?;
                        q
                    }
                    (None, Some(pose)) => {
                        let t = pose_matrix(&format!("{key}.pose"), &pose)?;
                        let reference = match p.reference {
                            Some(r) => {
                                check_finite(&format!("{key}.reference"), &r, n)?;
                                r
                            }
                            None => rows.last().cloned().unwrap_or_else(|| vec![0.0; n]),
                        };
                        let sol = ik_closest(&model, &t, &reference)
                            .map_err(|e| Error::invalid(format!("{key}.pose"), e.to_string()))?;
                        match sol {
                            Some(s) => s.q,
                            None => {
                                return Err(Error::invalid(
                                    format!("{key}.pose"),
                                    "unreachable: no inverse-kinematics solution",
                                ));
                            }
                        }
                    }
                    _ => {
                        return Err(Error::invalid(
                            key,
                            "give exactly one of `joints` and `pose`",
                        ));
                    }
                };
                rows.push(row);
            }
            rows
        }
        _ => {
            return Err(Error::invalid(
                "via",
                "give exactly one of `joints` and `points`",
            ));
        }
    };
    if via.len() < 2 {
        return Err(Error::invalid(
            "via",
            format!("at least 2 via points are needed, got {}", via.len()),
        ));
    }
    Ok(via)
}

fn pose_matrix(key: &str, rows: &[Vec<f64>]) -> Result<Matrix4<f64>> {
    if rows.len() != 4 {
        return Err(Error::invalid(
            key,
            format!("a 4×4 transform has 4 rows, got {}", rows.len()),
        ));
    }
    let mut t = Matrix4::zeros();
    for (i, row) in rows.iter().enumerate() {
        check_finite(&format!("{key}[{i}]"), row, 4)?;
        for (j, &v) in row.iter().enumerate() {
            t[(i, j)] = v;
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `[evaluation] torque_tolerance`: read, written back, and checked under its key.
    #[test]
    fn torque_tolerance_key() {
        let text = Scenario::paper().to_toml();
        assert!(text.contains("torque_tolerance = 0.001"), "{text}");
        let with = |v: &str| {
            let t = text.replace(
                "torque_tolerance = 0.001",
                &format!("torque_tolerance = {v}"),
            );
            Scenario::from_toml_str(&t, "test", Path::new("."))
        };
        assert_eq!(with("2e-4").unwrap().torque_tolerance, 2e-4);
        assert_eq!(
            with("2e-4")
                .unwrap()
                .problem()
                .unwrap()
                .torque_sampling()
                .tolerance,
            2e-4
        );
        for bad in ["0.0", "-1.0", "0.5", "nan", "inf"] {
            let e = with(bad).expect_err(bad).to_string();
            assert!(
                e.contains("invalid evaluation.torque_tolerance"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn paper_scenario_has_the_paper_values() {
        let s = Scenario::paper();
        assert_eq!(s.via.len(), 6);
        assert_eq!(
            s.via[2],
            vec![0.0383, -0.1212, 0.0608, 0.4289, -0.4005, 0.6502]
        );
        assert_eq!(s.dt_bounds, (0.75, 7.0));
        assert_eq!(s.limits, RobotModel::puma560().limits);
        assert_eq!(s.torque_samples, 200);
        assert_eq!(s.torque_tolerance, 1e-3);
        let o = &s.optimizer;
        assert_eq!(o.swarm.algorithm, crate::mopso::Variant::Improved);
        assert_eq!(
            (o.swarm.population, o.swarm.archive, o.swarm.grid_divisions),
            (200, 100, 5)
        );
        assert_eq!(o.budget, Some(40_000));
        // the paper's 200 iterations are `plan --paper`'s (MopsoConfig's default); the default
        // method spends the same 40,000 evaluations on swarm and refinement
        assert_eq!(o.iterations, None);
        assert_eq!(o.swarm.iterations, 200);
        assert_eq!(o.method, crate::planner::Method::Refined);
        assert_eq!((o.swarm.beta, o.swarm.sigma), (2.0, 2.0));
        assert_eq!(o.improve_on.len(), 3);
        let p = s.problem().unwrap();
        assert_eq!(p.n_intervals(), 5);
    }

    #[test]
    fn resolved_toml_round_trips() {
        let s = Scenario::paper();
        assert!(s.caps.is_empty());
        let back = Scenario::from_toml_str(&s.to_toml(), "round-trip", Path::new(".")).unwrap();
        assert_eq!(back, s);
        let capped = PAPER_TOML.replace("[optimizer]", "[objectives]\nmax_s2 = 1.5\n[optimizer]");
        let s = Scenario::from_toml_str(&capped, "capped", Path::new(".")).unwrap();
        assert_eq!(s.caps.caps(), [None, Some(1.5), None]);
        let back = Scenario::from_toml_str(&s.to_toml(), "round-trip", Path::new(".")).unwrap();
        assert_eq!(back, s);
    }

    /// `[optimizer]`: the planner's keys and the swarm's read into one [`PlanConfig`], written
    /// back, and an unknown or mistyped key refused by name.
    #[test]
    fn optimizer_keys_are_typed() {
        // the paper's scenario with `lines` in its `[optimizer]` table, in place of the paper's
        // lines of the same keys
        let with = |lines: &str| {
            let keys: Vec<String> = lines
                .lines()
                .map(|l| format!("{} =", l.split('=').next().unwrap().trim()))
                .collect();
            let text: String = PAPER_TOML
                .lines()
                .filter(|l| !keys.iter().any(|k| l.starts_with(k.as_str())))
                .map(|l| format!("{l}\n"))
                .collect();
            let text = text.replace("[optimizer]", &format!("[optimizer]\n{lines}"));
            Scenario::from_toml_str(&text, "test", Path::new("."))
        };
        let s = with("iterations = 50\npolish_share = 0.25").unwrap();
        let o = &s.optimizer;
        assert_eq!((o.iterations, o.swarm.iterations), (Some(50), 50));
        assert_eq!(o.polish_share, Some(0.25));
        let text = s.to_toml();
        assert!(text.contains("iterations = 50\n"), "{text}");
        let back = Scenario::from_toml_str(&text, "round-trip", Path::new(".")).unwrap();
        assert_eq!(back, s);
        for (lines, wants) in [
            ("populaton = 5", &["optimizer", "populaton"][..]),
            ("budget = -5", &["budget"][..]),
            ("method = \"fast\"", &["method", "fast"][..]),
            ("swarm_share = 2.0", &["optimizer.swarm_share"][..]),
            ("archive = 1000001", &["optimizer.archive", "maximum"][..]),
        ] {
            let e = with(lines).expect_err(lines).to_string();
            assert!(wants.iter().all(|w| e.contains(w)), "{lines}: {e}");
        }
    }
}
