//! `trajswarm.Scenario`: a robot, via points, limits and optimiser settings.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyArray1;
use pyo3::prelude::*;
use trajswarm::problem::Problem as _;
use trajswarm::problem::trajectory::TrajectoryProblem;

use crate::OrRaise;
use crate::robot::Robot;

/// A planning scenario: the robot, the via points the trajectory passes through, the joint
/// limits, the interval bounds and the optimiser's settings (a scenario TOML file).
#[pyclass(module = "trajswarm", frozen)]
pub struct Scenario {
    pub(crate) inner: Arc<trajswarm::scenario::Scenario>,
    pub(crate) problem: Arc<TrajectoryProblem>,
}

impl Scenario {
    pub(crate) fn new(inner: trajswarm::scenario::Scenario) -> PyResult<Self> {
        let problem = inner.problem().or_raise()?;
        Ok(Self {
            inner: Arc::new(inner),
            problem: Arc::new(problem),
        })
    }
}

#[pymethods]
impl Scenario {
    /// The paper's scenario: the Puma 560 through its via points, 200 particles, 40,000
    /// evaluations (the built-in scenarios/paper.toml).
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        Self::new(trajswarm::scenario::Scenario::paper())
    }

    /// Reads a scenario TOML file (a robot file it names is found relative to it).
    ///
    /// Raises FileNotFound (a FileNotFoundError) for a missing file, TrajswarmError (a
    /// ValueError) naming the key for an invalid one.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Self::new(trajswarm::scenario::Scenario::from_file(&path).or_raise()?)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The robot.
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            model: Arc::new(self.inner.robot.clone()),
        }
    }

    /// Joint names of the robot, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .robot
            .joint_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Number of decision variables: the time intervals between via points.
    #[getter]
    fn n_var(&self) -> usize {
        self.problem.n_vars()
    }

    /// Lower bound of each time interval [s], shape (n_var,).
    #[getter]
    fn xl<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.problem.lower_bounds())
    }

    /// Upper bound of each time interval [s], shape (n_var,).
    #[getter]
    fn xu<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.problem.upper_bounds())
    }

    /// The via points [rad], shape (n_var + 1, dof).
    #[getter]
    fn via<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let dof = self.inner.robot.dof();
        let v: Vec<f64> = self.inner.via.iter().flatten().copied().collect();
        crate::to_array(py, v, dof)
    }

    /// The resolved scenario as TOML text.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, robot={:?}, n_var={})",
            self.inner.name,
            self.inner.robot.name,
            self.problem.n_vars()
        )
    }
}
