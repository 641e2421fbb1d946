//! `trajswarm.Robot`: a serial arm's kinematics and dynamics.

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::Matrix4;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use trajswarm::robot::{RneWorkspace, RobotModel, fk_end, ik_all, rne};

use crate::{OrRaise, matrix, rows_of, to_array};

/// A serial robot arm: joint names, forward and inverse kinematics, inverse dynamics.
///
/// Angles are in rad, lengths in m, torques in N·m.
#[pyclass(module = "trajswarm", frozen)]
pub struct Robot {
    pub(crate) model: Arc<RobotModel>,
}

/// Refuses a matrix holding NaN or ±inf (`name` in the message).
fn finite(values: &[f64], cols: usize, name: &str) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(PyValueError::new_err(format!(
            "{name}[{}, {}] is not a finite number ({})",
            k / cols,
            k % cols,
            values[k]
        ))),
    }
}

#[pymethods]
impl Robot {
    /// The Puma 560 of the paper (modified DH, Table 1), with its limits (Table 2).
    #[staticmethod]
    fn puma560() -> Self {
        Self {
            model: Arc::new(RobotModel::puma560()),
        }
    }

    /// Reads a robot file: a URDF (one chain), a modified-DH TOML, or a TOML naming a URDF.
    ///
    /// Raises FileNotFound (a FileNotFoundError) for a missing file, TrajswarmError (a
    /// ValueError) naming the key for an invalid one.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            model: Arc::new(RobotModel::from_file(&path).or_raise()?),
        })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    /// Joint names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model
            .joint_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Forward kinematics: `q` of shape (n, dof) [rad] gives the tool frames in the base frame,
    /// shape (n, 4, 4) (rotation and translation [m]).
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let dof = self.model.dof();
        let q = rows_of(&matrix(q, "q", dof)?)?;
        finite(&q, dof, "q")?;
        let model = &self.model;
        let out = py.detach(|| {
            let mut out = Vec::with_capacity(q.len() / dof.max(1) * 16);
            for row in q.chunks(dof) {
                let t = fk_end(model, row);
                for i in 0..4 {
                    for j in 0..4 {
                        out.push(t[(i, j)]);
                    }
                }
            }
            out
        });
        let n = out.len() / 16;
        Ok(Array3::from_shape_vec((n, 4, 4), out)
            .expect("n × 4 × 4")
            .into_pyarray(py))
    }

    /// Inverse dynamics (recursive Newton–Euler): joint torques [N·m] of shape (n, dof) for
    /// angles `q` [rad], velocities `qd` [rad/s] and accelerations `qdd` [rad/s²], each of
    /// shape (n, dof), under the robot's gravity.
    fn rne<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dof = self.model.dof();
        let q = rows_of(&matrix(q, "q", dof)?)?;
        let qd = rows_of(&matrix(qd, "qd", dof)?)?;
        let qdd = rows_of(&matrix(qdd, "qdd", dof)?)?;
        if qd.len() != q.len() || qdd.len() != q.len() {
            return Err(PyValueError::new_err(format!(
                "q, qd and qdd must have the same number of rows, got {}, {} and {}",
                q.len() / dof,
                qd.len() / dof,
                qdd.len() / dof
            )));
        }
        finite(&q, dof, "q")?;
        finite(&qd, dof, "qd")?;
        finite(&qdd, dof, "qdd")?;
        let model = &self.model;
        let tau = py.detach(|| {
            let mut ws = RneWorkspace::new(model);
            let mut tau = vec![0.0; q.len()];
            for (k, t) in tau.chunks_mut(dof).enumerate() {
                let r = k * dof..(k + 1) * dof;
                rne(model, &mut ws, &q[r.clone()], &qd[r.clone()], &qdd[r], t);
            }
            tau
        });
        Ok(to_array(py, tau, dof))
    }

    /// Inverse kinematics: every solution [rad] for one tool pose `T` (a 4×4 rigid transform
    /// in the base frame, translation [m]), shape (k, dof), sorted; (0, dof) when the pose is
    /// out of reach. Closed form for a Puma-type wrist, numerical otherwise.
    #[allow(non_snake_case)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let t = rows_of(&matrix(T, "T", 4)?)?;
        if t.len() != 16 {
            return Err(PyValueError::new_err(format!(
                "T must be one 4×4 transform, got shape ({}, 4)",
                t.len() / 4
            )));
        }
        let t = Matrix4::from_row_slice(&t);
        let model = &self.model;
        let solutions = py.detach(|| ik_all(model, &t)).or_raise()?;
        let dof = self.model.dof();
        let q: Vec<f64> = solutions.into_iter().flat_map(|s| s.q).collect();
        Ok(to_array(py, q, dof))
    }

    fn __repr__(&self) -> String {
        format!("Robot({:?}, dof={})", self.model.name, self.model.dof())
    }
}
