//! `trajswarm.Problem`: the scenario's trajectory problem as a batch evaluator.

use std::sync::{Arc, Mutex};

use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use trajswarm::eval::{BackendKind, Capped, Evaluations, Evaluator, select_backend};
use trajswarm::problem::trajectory::TrajectoryProblem;

use crate::scenario::Scenario;
use crate::{OrRaise, matrix, rows_of, to_array};

/// The evaluator a [`Problem`] owns: the backend's, with the scenario's objective caps.
pub(crate) type Owned = Capped<Box<dyn Evaluator + Send>>;

/// Rows evaluated per call of the evaluator: between two such calls Ctrl-C is checked.
const CHUNK_ROWS: usize = 1 << 16;

/// `"cpu"`, `"gpu"` or `"auto"` as a backend kind.
pub(crate) fn backend_kind(name: &str) -> PyResult<BackendKind> {
    match name {
        "cpu" => Ok(BackendKind::Cpu),
        "gpu" => Ok(BackendKind::Gpu),
        "auto" => Ok(BackendKind::Auto),
        other => Err(PyValueError::new_err(format!(
            "backend must be \"cpu\", \"gpu\" or \"auto\", got {other:?}"
        ))),
    }
}

/// Checks that every interval of `x` (`rows × m`) is a finite positive number (and, for the
/// GPU, within the float32 range); the error names the row and gives the library's message.
pub(crate) fn check_intervals(
    problem: &TrajectoryProblem,
    x: &[f64],
    m: usize,
    gpu: bool,
) -> PyResult<()> {
    let bad = |d: f64| !(d.is_finite() && d > 0.0) || (gpu && d > f64::from(f32::MAX));
    let Some(k) = x.iter().position(|&d| bad(d)) else {
        return Ok(());
    };
    let (row, col) = (k / m, k % m);
    let message = match problem.times_from_dt(&x[row * m..(row + 1) * m]) {
        Err(e) => e.to_string(),
        Ok(_) => format!(
            "invalid dt[{col}]: {:?} s is beyond the float32 range of the GPU backend",
            x[k]
        ),
    };
    Err(PyValueError::new_err(format!("X[{row}]: {message}")))
}

/// The scenario's trajectory problem, evaluated in batches on the CPU (float64, all cores) or
/// the GPU (float32).
///
/// Decision variables are the time intervals between via points [s]. Objectives F are S1 [s]
/// (total time), S2 [rad/s²] (sum of the joints' RMS accelerations) and S3 [rad/s³] (sum of the
/// RMS jerks). Constraints G (≤ 0 is satisfied) are, per joint, ratio - 1 of the angle,
/// velocity, acceleration, jerk and torque limits, in that order (5·dof values), then one per
/// objective cap the scenario sets.
#[pyclass(module = "trajswarm", frozen)]
pub struct Problem {
    pub(crate) problem: Arc<TrajectoryProblem>,
    evaluator: Mutex<Owned>,
    backend: String,
    reason: String,
    on_gpu: bool,
    n_var: usize,
    n_constr: usize,
    xl: Vec<f64>,
    xu: Vec<f64>,
}

#[pymethods]
impl Problem {
    /// The problem of `scenario`, evaluated by `backend`: "cpu", "gpu" (an error without an
    /// adapter) or "auto" (a hardware GPU when there is one, else the CPU).
    #[new]
    #[pyo3(signature = (scenario, backend = "auto"))]
    fn new(py: Python<'_>, scenario: &Scenario, backend: &str) -> PyResult<Self> {
        let kind = backend_kind(backend)?;
        crate::quiet_adapter_probe(py, kind);
        let problem = scenario.problem.clone();
        let caps = scenario.inner.caps.clone();
        let selected = py
            .detach(|| select_backend(kind, problem.clone()))
            .or_raise()?;
        let evaluator: Box<dyn Evaluator + Send> = selected.evaluator;
        let evaluator = Capped::new(evaluator, caps).or_raise()?;
        let dims = evaluator.dims();
        Ok(Self {
            problem,
            backend: evaluator.backend(),
            reason: selected.reason,
            on_gpu: selected.on_gpu,
            n_var: dims.n_vars,
            n_constr: dims.n_constraints,
            xl: evaluator.lower_bounds().to_vec(),
            xu: evaluator.upper_bounds().to_vec(),
            evaluator: Mutex::new(evaluator),
        })
    }

    /// Number of decision variables (time intervals).
    #[getter]
    fn n_var(&self) -> usize {
        self.n_var
    }

    /// Number of objectives: 3 (S1, S2, S3).
    #[getter]
    fn n_obj(&self) -> usize {
        3
    }

    /// Number of inequality constraints: 5·dof, plus one per objective cap of the scenario.
    #[getter]
    fn n_ieq_constr(&self) -> usize {
        self.n_constr
    }

    /// Lower bound of each interval [s], shape (n_var,).
    #[getter]
    fn xl<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.xl)
    }

    /// Upper bound of each interval [s], shape (n_var,).
    #[getter]
    fn xu<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.xu)
    }

    /// The evaluator that runs, e.g. "cpu (f64, 2 threads)".
    #[getter]
    fn backend(&self) -> String {
        self.backend.clone()
    }

    /// Why that backend was chosen (one line).
    #[getter]
    fn backend_reason(&self) -> String {
        self.reason.clone()
    }

    /// Evaluates `X`, shape (n, n_var): the time intervals [s] of n trajectories. Returns
    /// `(F, G)`, float64 arrays of shapes (n, 3) and (n, n_ieq_constr): S1 [s], S2 [rad/s²],
    /// S3 [rad/s³], and the constraints (≤ 0 is satisfied). Any real array-like is accepted
    /// (converted to C-ordered float64); an interval that is not a finite positive number raises
    /// ValueError naming its row. The interpreter lock is released while it runs.
    #[allow(non_snake_case)]
    #[allow(clippy::type_complexity)]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let m = self.n_var;
        let x = rows_of(&matrix(X, "X", m)?)?;
        check_intervals(&self.problem, &x, m, self.on_gpu)?;
        let rows = x.len() / m;
        let mut out = Evaluations::default();
        if rows > 0 {
            // the lock is taken with the interpreter lock released: a thread waiting for it
            // never holds the interpreter lock that the thread inside needs to return
            let run = |x: &[f64], out: &mut Evaluations| {
                let mut evaluator = self.evaluator.lock().map_err(|_| {
                    trajswarm::Error::invalid("evaluator", "failed in an earlier call")
                })?;
                evaluator.evaluate(x, out)
            };
            if rows <= CHUNK_ROWS {
                py.detach(|| run(&x, &mut out)).or_raise()?;
            } else {
                let mut part = Evaluations::default();
                for chunk in x.chunks(CHUNK_ROWS * m) {
                    py.detach(|| run(chunk, &mut part)).or_raise()?;
                    out.n += part.n;
                    out.objectives.extend_from_slice(&part.objectives);
                    out.constraints.extend_from_slice(&part.constraints);
                    py.check_signals()?;
                }
            }
        }
        Ok((
            to_array(py, out.objectives, 3),
            to_array(py, out.constraints, self.n_constr),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem(n_var={}, n_obj=3, n_ieq_constr={}, backend={:?})",
            self.n_var, self.n_constr, self.backend
        )
    }
}
