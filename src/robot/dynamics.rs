//! Rigid-body inverse dynamics by the recursive Newton–Euler algorithm (paper eq. 24-32,
//! Craig's formulation, in the joint model of [`super::transform`]), with gravity, plus the gravity torque and the
//! joint-space mass matrix built from it.
//!
//! `tau = M(q)·qdd + C(q,qd)·qd + G(q)` [N·m]. Gravity enters as a base acceleration
//! `0v̇_0 = -g` (Craig). Rigid body by default; the motor armature `G_i² Jm_i qdd_i` is added
//! only if [`RobotModel::include_motor_inertia`] is set.
//!
//! The per-link constants (`cos/sin alpha`, link offsets, `m·p_c`, the inertia matrix, the
//! armature) are precomputed once in [`RneWorkspace::new`]; a call does one `sin_cos` per joint,
//! no allocation, and works on plain `[f64; 3]` vectors.

use nalgebra::DMatrix;

use super::model::RobotModel;
use super::newton_euler::{LinkConst, Scratch, V3, newton_euler};

/// The robot as the Newton–Euler recursion reads it (the model half of pinocchio's
/// model/data split): per link `cos/sin α`, the origin offset, the offset of `θ`, `m`, `p_c`,
/// `m·p_c`, the inertia and the armature, and gravity in frame {0} of the chain. Immutable and `Sync`: built once per
/// robot (e.g. per problem) and shared by every thread; the lane recursion
/// ([`super::LaneDynamics`]) takes it with scratch of its own.
#[derive(Clone, Debug)]
pub struct DynamicsModel {
    pub(super) links: Vec<LinkConst>,
    /// Gravity in the base frame [m/s²].
    pub(super) gravity: V3,
}

impl DynamicsModel {
    /// The constants of `model`.
    pub fn new(model: &RobotModel) -> Self {
        Self {
            links: LinkConst::of_model(model),
            gravity: model.gravity_in_chain_base(),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.links.len()
    }
}

/// Scratch space and precomputed constants for [`rne`], [`gravity_torque`], [`mass_matrix`].
/// Make it once per robot (and per thread) and reuse it; it must come from the same model
/// that is passed to the calls.
#[derive(Clone, Debug)]
pub struct RneWorkspace {
    links: Vec<LinkConst>,
    /// Gravity in the base frame [m/s²].
    gravity: V3,
    /// Scratch of the recursion.
    scratch: Scratch<f64>,
    /// A zero vector and a unit vector of length `n` (gravity torque and mass-matrix columns).
    zeros: Vec<f64>,
    unit: Vec<f64>,
}

impl RneWorkspace {
    /// Precomputes the constants of `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        let DynamicsModel { links, gravity } = DynamicsModel::new(model);
        RneWorkspace {
            links,
            gravity,
            scratch: Scratch::default(),
            zeros: vec![0.0; n],
            unit: vec![0.0; n],
        }
    }

    fn check(&self, model: &RobotModel, what: &str, lens: &[usize]) {
        let n = model.dof();
        assert_eq!(
            self.links.len(),
            n,
            "RneWorkspace was made for another robot"
        );
        for &len in lens {
            assert_eq!(
                len, n,
                "{what}: a vector has {len} entries, the robot has {n} joints"
            );
        }
    }
}

/// The scalar recursion ([`newton_euler`]) with `ws`'s links, under gravity or not.
#[inline(always)]
fn rne_in(
    ws: &mut RneWorkspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    with_gravity: bool,
    tau: &mut [f64],
) {
    let base_acc = if with_gravity {
        ws.gravity.map(|g| -g)
    } else {
        [0.0; 3]
    };
    newton_euler(&ws.links, base_acc, &mut ws.scratch, q, qd, qdd, tau);
}

/// Joint torques `tau` [N·m] that produce the motion (`q` \[rad\], `qd` [rad/s], `qdd` [rad/s²])
/// under the model's gravity: recursive Newton–Euler, paper eq. 24-32. Rigid body; adds the
/// armature `G_i² Jm_i qdd_i` only if `model.include_motor_inertia`. All slices have length
/// `n`. Allocation-free; about 1,200 flops for 6 joints.
///
/// # Panics
/// If a slice length or the workspace differs from `model.dof()` (a programming error: user
/// input is checked before, e.g. by the CLI).
pub fn rne(
    model: &RobotModel,
    ws: &mut RneWorkspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) {
    ws.check(model, "rne", &[q.len(), qd.len(), qdd.len(), tau.len()]);
    rne_in(ws, q, qd, qdd, true, tau);
}

/// Gravity torque `G(q)` [N·m] at joint angles `q` \[rad\]: [`rne`] with `qd = qdd = 0`.
///
/// # Panics
/// As [`rne`].
pub fn gravity_torque(model: &RobotModel, ws: &mut RneWorkspace, q: &[f64], tau: &mut [f64]) {
    ws.check(model, "gravity_torque", &[q.len(), tau.len()]);
    let zeros = std::mem::take(&mut ws.zeros);
    rne_in(ws, q, &zeros, &zeros, true, tau);
    ws.zeros = zeros;
}

/// Joint-space mass matrix `M(q)` [kg·m²] (n × n, symmetric positive definite) at `q` \[rad\]:
/// column `j` is the Newton–Euler torque without gravity for `qd = 0`, `qdd = e_j`. Includes
/// the armature `G² Jm` on the diagonal only if `model.include_motor_inertia`. Allocates the
/// returned matrix only.
///
/// # Panics
/// As [`rne`].
pub fn mass_matrix(model: &RobotModel, ws: &mut RneWorkspace, q: &[f64]) -> DMatrix<f64> {
    ws.check(model, "mass_matrix", &[q.len()]);
    let n = model.dof();
    let mut m = DMatrix::zeros(n, n);
    let zeros = std::mem::take(&mut ws.zeros);
    let mut unit = std::mem::take(&mut ws.unit);
    // Column-major storage: column j is the slice [j·n, (j+1)·n).
    for (j, col) in m.as_mut_slice().chunks_exact_mut(n).enumerate() {
        unit[j] = 1.0;
        rne_in(ws, q, &zeros, &unit, false, col);
        unit[j] = 0.0;
    }
    ws.zeros = zeros;
    ws.unit = unit;
    m
}
