//! `trajswarm._native`: the Python binding of the trajswarm library (pyo3 + rust-numpy). The
//! package `trajswarm` (python/trajswarm/__init__.py) re-exports it; its docstrings and the
//! stubs (`__init__.pyi`) are the reference for Python users.
//!
//! Every call that evaluates or plans releases the interpreter lock (`Python::detach`); a
//! planned run takes it back briefly after each generation to check for Ctrl-C and to call the
//! user's callback. Every error of the library is raised as `trajswarm.TrajswarmError` (a
//! `ValueError`) with the library's message; a missing file as `trajswarm.FileNotFound` (also a
//! `FileNotFoundError`), no GPU adapter as `trajswarm.GpuUnavailable`.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyType;

mod front;
mod plan;
mod problem;
mod robot;
mod scenario;

/// The Python exception for a library error: the class of `trajswarm._errors` that fits, with
/// the library's message.
pub(crate) fn to_py(e: trajswarm::Error) -> PyErr {
    use trajswarm::Error;
    let missing = matches!(
        &e,
        Error::Io { source, .. } | Error::Read { source, .. }
            if source.kind() == std::io::ErrorKind::NotFound
    );
    let class = if missing {
        "FileNotFound"
    } else if matches!(e, Error::Gpu { .. }) {
        "GpuUnavailable"
    } else {
        "TrajswarmError"
    };
    let message = e.to_string();
    Python::attach(|py| {
        let cls = py
            .import("trajswarm._errors")
            .and_then(|m| m.getattr(class))
            .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
        match cls {
            Ok(cls) => PyErr::from_type(cls, message),
            Err(_) => PyValueError::new_err(message),
        }
    })
}

/// Before a GPU adapter probe: `trajswarm._probe.quiet_adapter_probe()` (a private
/// XDG_RUNTIME_DIR when none is set, so that libwayland prints nothing; see that module).
pub(crate) fn quiet_adapter_probe(py: Python<'_>, kind: trajswarm::eval::BackendKind) {
    if kind != trajswarm::eval::BackendKind::Cpu {
        let _ = py
            .import("trajswarm._probe")
            .and_then(|m| m.call_method0("quiet_adapter_probe"));
    }
}

/// `Result<T, trajswarm::Error>` into a Python result.
pub(crate) trait OrRaise<T> {
    /// The value, or the error as a Python exception ([`to_py`]).
    fn or_raise(self) -> PyResult<T>;
}

impl<T> OrRaise<T> for trajswarm::Result<T> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// `obj` as a C-contiguous float64 matrix of `cols` columns (`name` in the messages): any
/// array-like of real numbers is converted (a copy only where needed: another dtype, Fortran
/// order, a strided view); booleans, complex numbers, strings and objects are refused with a
/// `TypeError`, another shape with a `ValueError`. An empty array (no rows) is accepted.
pub(crate) fn matrix<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "{name} must hold real numbers (float64, or integers or other floats to convert), \
             got dtype {dtype}"
        )));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let empty = shape.iter().product::<usize>() == 0;
    let arr = match shape.as_slice() {
        [_, c] if *c == cols => arr,
        _ if empty => np.call_method1("zeros", ((0, cols),))?,
        _ => {
            return Err(PyValueError::new_err(format!(
                "{name} must have shape (n, {cols}), got {}",
                shape_text(&shape)
            )));
        }
    };
    let arr = np.call_method1("ascontiguousarray", (arr, np.getattr("float64")?))?;
    Ok(arr.cast_into::<PyArray2<f64>>()?)
}

/// A shape as Python writes it: `(3,)`, `(2, 5)`.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The rows of a contiguous matrix, copied (the interpreter lock is released while they are
/// used, and Python code could change the array meanwhile).
pub(crate) fn rows_of(arr: &Bound<'_, PyArray2<f64>>) -> PyResult<Vec<f64>> {
    Ok(arr.readonly().as_slice()?.to_vec())
}

/// `values` (`rows × cols`, row-major) as a new numpy array, without a copy.
pub(crate) fn to_array(py: Python<'_>, values: Vec<f64>, cols: usize) -> Bound<'_, PyArray2<f64>> {
    let rows = values.len().checked_div(cols).unwrap_or(0);
    Array2::from_shape_vec((rows, cols), values)
        .expect("rows × cols values")
        .into_pyarray(py)
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<problem::Problem>()?;
    m.add_class::<front::Front>()?;
    m.add_class::<plan::Planner>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    Ok(())
}
