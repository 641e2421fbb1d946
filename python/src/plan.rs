//! `trajswarm.plan` and `trajswarm.Planner` (ask/tell): the planner of `trajswarm plan`.

use std::ops::ControlFlow;
use std::time::Instant;

use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use trajswarm::eval::{Capped, CpuEvaluator, Dims, Evaluations, Evaluator, select_backend};
use trajswarm::mopso::{HistoryRecord, Variant};
use trajswarm::planner::{self, Overrides, PlanConfig, Planned, Start};
use trajswarm::problem::trajectory::TrajectoryProblem;

use crate::front::{Front, Run};
use crate::problem::backend_kind;
use crate::scenario::Scenario;
use crate::{OrRaise, matrix, rows_of, to_array};

/// The keyword arguments over the scenario's `[optimizer]` settings.
#[allow(clippy::too_many_arguments)]
fn overrides(
    budget: Option<usize>,
    seed: Option<u64>,
    archive: Option<usize>,
    population: Option<usize>,
    iterations: Option<usize>,
    algorithm: Option<&str>,
    paper: bool,
) -> PyResult<Overrides> {
    let algorithm = algorithm
        .map(|a| a.parse::<Variant>())
        .transpose()
        .map_err(|e| PyValueError::new_err(format!("algorithm: {e}")))?;
    Ok(Overrides {
        algorithm,
        seed,
        population,
        iterations,
        archive,
        budget,
        paper,
        ..Overrides::default()
    })
}

/// The state a callback sees after a generation.
fn state_dict<'py>(py: Python<'py>, r: &HistoryRecord) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("generation", r.iteration)?;
    d.set_item("evaluations", r.evaluations)?;
    d.set_item("hypervolume", r.hypervolume)?;
    d.set_item("archive_size", r.archive_size)?;
    d.set_item("swarm_feasible", r.swarm_feasible)?;
    Ok(d)
}

/// The front of `planned`, a run of `config` on `scenario`'s problem, as `trajswarm plan`
/// builds it ([`trajswarm::Front::of_trajectory`], the scenario's name, the backend's reason).
fn front_of(
    scenario: &Scenario,
    config: &PlanConfig,
    mut planned: Planned,
    reason: Option<String>,
    seconds: f64,
) -> PyResult<Front> {
    let problem: &TrajectoryProblem = &scenario.problem;
    let caps = &scenario.inner.caps;
    let mut front =
        trajswarm::Front::of_trajectory(config, &mut planned, problem, caps).or_raise()?;
    front.run.scenario = Some(scenario.inner.name.clone());
    front.run.backend_choice = reason;
    front.timing.optimise_s = seconds;
    Ok(Front {
        inner: front,
        scenario: scenario.inner.clone(),
        problem: scenario.problem.clone(),
        run: Some(Run {
            result: planned.result,
            seconds,
        }),
    })
}

/// Plans `scenario` as `trajswarm plan` does and returns its front. The keyword arguments
/// override the scenario's `[optimizer]` settings (None: the scenario's; the paper's: 40,000
/// evaluations, seed 1, a front of 100): `budget` (evaluations), `seed`, `archive` (front
/// size), `population`, `iterations`, `algorithm` ("improved" or "traditional"), `paper` (the
/// paper's algorithm exactly). `backend`: "cpu", "gpu" or "auto".
///
/// `callback(state)` is called after every generation with a dict (generation, evaluations,
/// hypervolume, archive_size, swarm_feasible); returning False stops the run, which then
/// returns its front so far (`interrupted` True). Ctrl-C stops it within a generation and
/// raises KeyboardInterrupt, whose `front` attribute holds the front so far; so does an
/// exception the callback raises. The interpreter lock is released while it runs.
#[pyfunction]
#[pyo3(signature = (scenario, budget = None, seed = None, backend = "auto", archive = None,
    callback = None, *, population = None, iterations = None, algorithm = None, paper = false))]
#[allow(clippy::too_many_arguments)]
pub fn plan(
    py: Python<'_>,
    scenario: &Scenario,
    budget: Option<usize>,
    seed: Option<u64>,
    backend: &str,
    archive: Option<usize>,
    callback: Option<Py<PyAny>>,
    population: Option<usize>,
    iterations: Option<usize>,
    algorithm: Option<&str>,
    paper: bool,
) -> PyResult<Front> {
    let kind = backend_kind(backend)?;
    crate::quiet_adapter_probe(py, kind);
    let o = overrides(
        budget, seed, archive, population, iterations, algorithm, paper,
    )?;
    let problem: &TrajectoryProblem = &scenario.problem;
    let config = scenario.inner.plan_config(problem, &o).or_raise()?;
    let caps = scenario.inner.caps.clone();
    let mut raised: Option<PyErr> = None;
    let (planned, reason, seconds) = py.detach(|| -> PyResult<_> {
        let mut selected = select_backend(kind, problem).or_raise()?;
        let mut evaluator = Capped::new(selected.evaluator.as_mut(), caps).or_raise()?;
        let started = Instant::now();
        let planned =
            planner::plan_with(&config, &mut evaluator, Start::Fresh(Vec::new()), |state| {
                let go_on = Python::attach(|py| -> PyResult<bool> {
                    py.check_signals()?;
                    match &callback {
                        None => Ok(true),
                        Some(f) => {
                            let answer = f.call1(py, (state_dict(py, state.last_record())?,))?;
                            // only a literal False stops (None, the usual return, goes on)
                            Ok(!answer.bind(py).is_instance_of::<pyo3::types::PyBool>()
                                || answer.extract::<bool>(py)?)
                        }
                    }
                });
                match go_on {
                    Ok(true) => ControlFlow::Continue(()),
                    Ok(false) => ControlFlow::Break(()),
                    Err(e) => {
                        raised = Some(e);
                        ControlFlow::Break(())
                    }
                }
            })
            .or_raise()?;
        Ok((planned, selected.reason, started.elapsed().as_secs_f64()))
    })?;
    let front = front_of(scenario, &config, planned, Some(reason), seconds)?;
    match raised {
        None => Ok(front),
        Some(e) => {
            let front = Py::new(py, front)?;
            let _ = e.value(py).setattr("front", front);
            Err(e)
        }
    }
}

/// A batch handed out by [`Planner::ask`] or waiting to be.
struct Pending {
    id: u64,
    x: Vec<f64>,
    /// Whether `ask` has returned it (then `tell` must come next).
    handed_out: bool,
}

/// The planner of `plan` as ask and tell, for an evaluator you own (another process, a
/// cluster, your own model): `ask()` gives the next batch of time intervals X [s], shape
/// (n, n_var); evaluate it and hand back `tell(F, G)` with F (n, 3) and G (n, n_ieq_constr) as
/// `Problem.evaluate` returns them; repeat until `done`; `result()` gives the front. Given the
/// built-in evaluator's answers it returns the same front as `plan`, bit for bit.
#[pyclass(module = "trajswarm")]
pub struct Planner {
    planner: Option<planner::Planner>,
    pending: Option<Pending>,
    finished: bool,
    config: PlanConfig,
    dims: Dims,
    scenario: Py<Scenario>,
    started: Instant,
}

impl Planner {
    /// Asks the library planner for the next batch unless one is pending or the run is over.
    fn fetch(&mut self) -> PyResult<()> {
        if self.pending.is_some() || self.finished {
            return Ok(());
        }
        let planner = self
            .planner
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("result() was already called"))?;
        match planner.ask().or_raise()? {
            Some(batch) => {
                self.pending = Some(Pending {
                    id: batch.id,
                    x: batch.x.to_vec(),
                    handed_out: false,
                })
            }
            None => self.finished = true,
        }
        Ok(())
    }
}

#[pymethods]
impl Planner {
    /// A run of `scenario` with the keyword arguments of `plan` over its settings.
    #[new]
    #[pyo3(signature = (scenario, budget = None, seed = None, archive = None, *,
        population = None, iterations = None, algorithm = None, paper = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: Bound<'_, Scenario>,
        budget: Option<usize>,
        seed: Option<u64>,
        archive: Option<usize>,
        population: Option<usize>,
        iterations: Option<usize>,
        algorithm: Option<&str>,
        paper: bool,
    ) -> PyResult<Self> {
        let s = scenario.get();
        let o = overrides(
            budget, seed, archive, population, iterations, algorithm, paper,
        )?;
        let problem: &TrajectoryProblem = &s.problem;
        let config = s.inner.plan_config(problem, &o).or_raise()?;
        // the sizes and box of the evaluator `plan` runs (the problem with the caps)
        let evaluator = Capped::new(CpuEvaluator::new(problem), s.inner.caps.clone()).or_raise()?;
        let planner =
            planner::Planner::for_evaluator(&config, &evaluator, Start::Fresh(Vec::new()))
                .or_raise()?;
        Ok(Self {
            planner: Some(planner),
            pending: None,
            finished: false,
            config,
            dims: evaluator.dims(),
            scenario: scenario.unbind(),
            started: Instant::now(),
        })
    }

    /// The next batch of time intervals [s] to evaluate, shape (n, n_var); None when the run
    /// is over. Asking again before `tell` is an error.
    fn ask<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        if self.planner.is_none() {
            return Err(PyValueError::new_err("result() was already called"));
        }
        if self.pending.as_ref().is_some_and(|p| p.handed_out) {
            let id = self.pending.as_ref().map_or(0, |p| p.id);
            return Err(PyValueError::new_err(format!(
                "batch {id} is out; tell its evaluations first"
            )));
        }
        self.fetch()?;
        Ok(self.pending.as_mut().map(|p| {
            p.handed_out = true;
            to_array(py, p.x.clone(), self.dims.n_vars)
        }))
    }

    /// Hands back the evaluations of the batch `ask` gave: F of shape (n, 3) and G of shape
    /// (n, n_ieq_constr), rows in the batch's order.
    #[allow(non_snake_case)]
    fn tell(&mut self, F: &Bound<'_, PyAny>, G: &Bound<'_, PyAny>) -> PyResult<()> {
        if self.planner.is_none() {
            return Err(PyValueError::new_err("result() was already called"));
        }
        let Some(pending) = self.pending.as_ref().filter(|p| p.handed_out) else {
            return Err(PyValueError::new_err("no batch is out; ask for one first"));
        };
        let Dims {
            n_vars,
            n_objectives: k,
            n_constraints: nc,
        } = self.dims;
        let rows = pending.x.len() / n_vars;
        let f = rows_of(&matrix(F, "F", k)?)?;
        let g = rows_of(&matrix(G, "G", nc)?)?;
        if f.len() != rows * k || g.len() != rows * nc {
            return Err(PyValueError::new_err(format!(
                "the batch has {rows} rows, F has {} and G {}",
                f.len() / k,
                g.len() / nc
            )));
        }
        if let Some(v) = f.iter().chain(&g).find(|v| v.is_nan()) {
            return Err(PyValueError::new_err(format!(
                "F and G must not hold NaN, got {v}"
            )));
        }
        let evals = Evaluations {
            n: rows,
            objectives: f,
            constraints: g,
        };
        let id = pending.id;
        let planner = self
            .planner
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("result() was already called"))?;
        planner.tell(id, &evals).or_raise()?;
        self.pending = None;
        Ok(())
    }

    /// Whether the run is over (`ask` would give None).
    #[getter]
    fn done(&mut self) -> PyResult<bool> {
        if self.planner.is_none() {
            return Ok(true);
        }
        self.fetch()?;
        Ok(self.finished)
    }

    /// Evaluations told so far.
    #[getter]
    fn evaluations(&self) -> usize {
        self.planner
            .as_ref()
            .map_or(0, planner::Planner::evaluations)
    }

    /// Number of decision variables (time intervals).
    #[getter]
    fn n_var(&self) -> usize {
        self.dims.n_vars
    }

    /// Number of constraint columns `tell` takes in G.
    #[getter]
    fn n_ieq_constr(&self) -> usize {
        self.dims.n_constraints
    }

    /// The front of the batches told so far (`interrupted` when the run is not over). Ends the
    /// run: the planner cannot be asked again.
    fn result(&mut self, py: Python<'_>) -> PyResult<Front> {
        let done = self.done()?;
        let planner = self
            .planner
            .take()
            .ok_or_else(|| PyValueError::new_err("result() was already called"))?;
        let mut planned = planner.finish("python (ask/tell)".into()).or_raise()?;
        planned.interrupted = !done;
        let scenario = self.scenario.bind(py).get();
        let seconds = self.started.elapsed().as_secs_f64();
        front_of(scenario, &self.config, planned, None, seconds)
    }

    fn __repr__(&self) -> String {
        format!(
            "Planner(n_var={}, evaluations={}, done={})",
            self.dims.n_vars,
            self.evaluations(),
            self.finished
        )
    }
}
