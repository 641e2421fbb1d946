//! `trajswarm.Front`: a planned run's front (what `trajswarm plan` writes as front.json).

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use trajswarm::front_file::{FrontEntry, read_front};
use trajswarm::mopso::RunResult;
use trajswarm::pareto::decision::{MethodName, Misfit};
use trajswarm::problem::trajectory::TrajectoryProblem;
use trajswarm::report::export::sample_at_rate;
use trajswarm::report::joint_trajectory::joint_trajectory;
use trajswarm::run_files::Outcome;

use crate::scenario::Scenario;
use crate::{OrRaise, to_array};

/// What a front planned in this session keeps besides the front value, for `Front.save`: the
/// run's result (archive, history; its front re-evaluated in float64) and its optimisation
/// time \[s\].
pub(crate) struct Run {
    pub result: RunResult,
    pub seconds: f64,
}

/// The Pareto front of a planned run: m trajectories, each with its time intervals, objectives,
/// constraint ratios and feasibility, plus the run's hypervolume and evaluations. What
/// `trajswarm plan` writes as front.json; `Front.load` reads such a file.
#[pyclass(module = "trajswarm", frozen)]
pub struct Front {
    pub(crate) inner: trajswarm::Front,
    /// The scenario it was planned on (for sampling and exporting).
    pub(crate) scenario: Arc<trajswarm::scenario::Scenario>,
    pub(crate) problem: Arc<TrajectoryProblem>,
    pub(crate) run: Option<Run>,
}

impl Front {
    /// Rows of `field` of every entry, `cols` each (`name` in the error).
    fn rows(
        &self,
        name: &str,
        cols: usize,
        field: impl Fn(&FrontEntry) -> Option<Vec<f64>>,
    ) -> PyResult<Vec<f64>> {
        let mut out = Vec::with_capacity(self.inner.front.len() * cols);
        for (i, e) in self.inner.front.iter().enumerate() {
            match field(e) {
                Some(v) if v.len() == cols => out.extend(v),
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "front entry {i} has no {name} of {cols} values"
                    )));
                }
            }
        }
        Ok(out)
    }

    /// The entry `i` (Python's negative indices count from the end).
    fn entry(&self, i: isize) -> PyResult<&FrontEntry> {
        let m = self.inner.front.len() as isize;
        let k = if i < 0 { i + m } else { i };
        if !(0..m).contains(&k) {
            return Err(PyIndexError::new_err(format!(
                "front index {i} out of range for a front of {m} trajectories"
            )));
        }
        Ok(&self.inner.front[k as usize])
    }

    fn n_var(&self) -> usize {
        self.scenario.via.len().saturating_sub(1)
    }

    fn dof(&self) -> usize {
        self.scenario.robot.dof()
    }
}

#[pymethods]
impl Front {
    /// Reads a front.json written by `trajswarm plan` (or `Front.save`). `scenario` is the one
    /// it was planned on (default: the paper's), needed by `sample` and `to_joint_trajectory`;
    /// a file naming another scenario or other joints is refused.
    #[staticmethod]
    #[pyo3(signature = (path, scenario = None))]
    fn load(path: PathBuf, scenario: Option<&Scenario>) -> PyResult<Self> {
        let inner = read_front(&path).or_raise()?;
        let (scenario, problem) = match scenario {
            Some(s) => (s.inner.clone(), s.problem.clone()),
            None => {
                let s = Scenario::new(trajswarm::scenario::Scenario::paper())?;
                (s.inner, s.problem)
            }
        };
        if let Some(message) = inner.scenario_mismatch(&path, &scenario, "pass its Scenario") {
            return Err(PyValueError::new_err(message));
        }
        Ok(Self {
            inner,
            scenario,
            problem,
            run: None,
        })
    }

    /// Number of trajectories m.
    fn __len__(&self) -> usize {
        self.inner.front.len()
    }

    /// Time intervals [s], shape (m, n_var).
    #[getter]
    fn dt<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.n_var();
        let v = self.rows("dt", n, |e| e.dt.clone().or_else(|| e.x.clone()))?;
        Ok(to_array(py, v, n))
    }

    /// Via times [s], t_0 = 0 first, shape (m, n_var + 1).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.n_var() + 1;
        let v = self.rows("times", n, |e| e.via_times().ok())?;
        Ok(to_array(py, v, n))
    }

    /// Objectives, shape (m, 3): S1 [s], S2 [rad/s²], S3 [rad/s³].
    #[getter]
    #[allow(non_snake_case)]
    fn F<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = self.inner.front.first().map_or(3, |e| e.objectives.len());
        let v = self.rows("objectives", k, |e| Some(e.objectives.clone()))?;
        Ok(to_array(py, v, k))
    }

    /// Constraint ratios max |x| / limit per joint, shape (m, 5·dof): angle, velocity,
    /// acceleration, jerk, torque (dof columns each; > 1 violates the limit; the angle's is
    /// max |q - centre| / half-range, the jerk's 0 when unlimited).
    #[getter]
    fn ratios<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = 5 * self.dof();
        let v = self.rows("ratios", n, |e| {
            e.ratios.as_ref().map(|r| {
                [&r.angle, &r.velocity, &r.acceleration, &r.jerk, &r.torque]
                    .into_iter()
                    .flatten()
                    .copied()
                    .collect()
            })
        })?;
        Ok(to_array(py, v, n))
    }

    /// Whether each trajectory meets every limit and cap, shape (m,).
    #[getter]
    fn feasible<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let v: Vec<bool> = self
            .inner
            .front
            .iter()
            .map(|e| e.feasible != Some(false))
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// Hypervolume of the feasible members against the run's reference point (None when
    /// unknown).
    #[getter]
    fn hypervolume(&self) -> Option<f64> {
        self.inner.hypervolume
    }

    /// The hypervolume's reference point [S1, S2, S3].
    #[getter]
    fn hv_reference(&self) -> Vec<f64> {
        self.inner.hv_reference.clone()
    }

    /// Evaluations the run spent.
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations
    }

    /// Whether the run was stopped before its end (Ctrl-C, or the callback returned False).
    #[getter]
    fn interrupted(&self) -> bool {
        self.inner.run.interrupted == Some(true)
    }

    /// The seed of the run.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The evaluator that ran, e.g. "cpu (f64, 2 threads)".
    #[getter]
    fn backend(&self) -> String {
        self.inner.backend.clone()
    }

    /// Joint names of the robot.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.scenario
            .robot
            .joint_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Chooses one trajectory among the feasible ones and returns its index:
    /// "knee" (farthest from the extreme points' hyperplane), "weighted" (smallest weighted sum
    /// of the normalised objectives, `weights` default equal), "ideal" (TOPSIS, `weights`), or
    /// "constrained" (fastest with S2 ≤ `max_s2` [rad/s²] and/or S3 ≤ `max_s3` [rad/s³]).
    #[pyo3(signature = (method = "knee", weights = None, max_s2 = None, max_s3 = None))]
    fn select(
        &self,
        method: &str,
        weights: Option<Vec<f64>>,
        max_s2: Option<f64>,
        max_s3: Option<f64>,
    ) -> PyResult<usize> {
        let k = self.inner.front.first().map_or(3, |e| e.objectives.len());
        let name = match method {
            "knee" => MethodName::Knee,
            "weighted" => MethodName::Weighted,
            "ideal" => MethodName::Ideal,
            "constrained" => MethodName::Constrained,
            // bounds with an unknown name: the misfit, as for any name but "constrained"
            _ if max_s2.is_some() || max_s3.is_some() => {
                return Err(misfit(Misfit::BoundsWithoutConstrained));
            }
            other => {
                return Err(PyValueError::new_err(format!(
                    "method must be \"knee\", \"weighted\", \"ideal\" or \"constrained\", got \
                     {other:?}"
                )));
            }
        };
        let method = name
            .method(k, weights.as_deref(), max_s2, max_s3)
            .map_err(misfit)?;
        Ok(self.inner.select(&method).or_raise()?.index)
    }

    /// Samples trajectory `i` at `rate` [Hz] from t = 0 to its end: a dict of arrays `t` [s]
    /// (shape (k,)), `q` [rad], `qd` [rad/s], `qdd` [rad/s²], `qddd` [rad/s³] and `tau` [N·m]
    /// (shape (k, dof) each), as `trajswarm export` writes them.
    #[pyo3(signature = (i, rate = 100.0))]
    fn sample<'py>(&self, py: Python<'py>, i: isize, rate: f64) -> PyResult<Bound<'py, PyDict>> {
        let times = self.entry(i)?.via_times().or_raise()?;
        let problem = &self.problem;
        let s = py
            .detach(|| sample_at_rate(problem, &times, rate))
            .or_raise()?;
        let d = PyDict::new(py);
        d.set_item("t", PyArray1::from_vec(py, s.t))?;
        let n = s.dof;
        for (name, v) in [
            ("q", s.q),
            ("qd", s.qd),
            ("qdd", s.qdd),
            ("qddd", s.qddd),
            ("tau", s.tau),
        ] {
            d.set_item(name, to_array(py, v, n))?;
        }
        Ok(d)
    }

    /// Trajectory `i` as a ROS trajectory_msgs/JointTrajectory, the dict `trajswarm export
    /// --format joint-trajectory` writes as JSON: one point per via point, or with `rate` [Hz]
    /// points at that rate (positions [rad], velocities, accelerations, effort [N·m],
    /// time_from_start).
    #[pyo3(signature = (i, rate = None))]
    fn to_joint_trajectory<'py>(
        &self,
        py: Python<'py>,
        i: isize,
        rate: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let times = self.entry(i)?.via_times().or_raise()?;
        let traj = joint_trajectory(&self.problem, &times, rate).or_raise()?;
        let text =
            serde_json::to_string(&traj).map_err(|e| PyValueError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// Writes the run's data files into the folder `dir` (created if needed) as `trajswarm
    /// plan --no-plots --out DIR` does: front.json, front.csv, history.csv, archive.json and
    /// archive.csv, atomically (staged, then moved into place, front.json last; data files of
    /// an earlier run there that this one did not write are removed). Returns their paths.
    /// Only a front planned in this session has the archive and history to write; one read by
    /// `Front.load` raises ValueError.
    fn save(&self, py: Python<'_>, dir: PathBuf) -> PyResult<Vec<String>> {
        let run = self.run.as_ref().ok_or_else(|| {
            PyValueError::new_err(
                "this front was read by Front.load: it has no archive or history to save \
                 (its front.json is the file it came from)",
            )
        })?;
        let names = ["S1", "S2", "S3"].map(String::from).to_vec();
        let mut outcome = Outcome::new(names, self.inner.clone(), run.result.clone(), run.seconds);
        outcome.decision_prefix = "dt_";
        let paths = py.detach(|| outcome.save(&dir)).or_raise()?;
        Ok(paths.iter().map(|p| p.display().to_string()).collect())
    }

    /// front.json's text (pretty-printed JSON), as `trajswarm plan` writes it.
    fn to_json(&self) -> PyResult<String> {
        self.inner.to_json().or_raise()
    }

    fn __repr__(&self) -> String {
        format!(
            "Front({} trajectories, hypervolume={}, evaluations={}{})",
            self.inner.front.len(),
            self.inner
                .hypervolume
                .map_or("None".into(), |h| h.to_string()),
            self.inner.evaluations,
            if self.interrupted() {
                ", interrupted"
            } else {
                ""
            }
        )
    }
}

/// The Python wording of settings that do not fit the selection method.
fn misfit(m: Misfit) -> PyErr {
    PyValueError::new_err(match m {
        Misfit::BoundsWithoutConstrained => "max_s2/max_s3 only apply to method=\"constrained\"",
        Misfit::WeightsWithoutWeighting => "weights only apply to method=\"weighted\" or \"ideal\"",
        Misfit::ConstrainedWithoutBounds => "method=\"constrained\" needs max_s2 and/or max_s3",
    })
}
