//! Rigid-body inverse dynamics by the recursive Newton–Euler algorithm (paper eq. 24-32,
//! Craig's formulation in modified DH), with gravity, plus the gravity torque and the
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
use super::trig::sin_cos;
use super::vec3::{V3, add, cross, mat_vec, rot_to_next, rot_to_prev, scale};

/// Per-link constants of the Newton–Euler recursion, precomputed from the model.
#[derive(Clone, Debug)]
pub(super) struct LinkConst {
    /// `cos/sin(alpha_{i-1})`.
    pub(super) ca: f64,
    pub(super) sa: f64,
    /// Origin of {i} in {i-1}: `(a_{i-1}, -sin(alpha_{i-1}) d_i, cos(alpha_{i-1}) d_i)` \[m\] (eq. 1).
    pub(super) p: V3,
    /// `theta_offset_i` \[rad\].
    pub(super) offset: f64,
    /// Mass \[kg\].
    pub(super) m: f64,
    /// Centre of mass in {i} \[m\].
    pub(super) pc: V3,
    /// `m · p_c` [kg·m].
    pub(super) mpc: V3,
    /// Inertia about the COM, axes of {i}, as a symmetric matrix [kg·m²].
    pub(super) inertia: [V3; 3],
    /// Whether the products of inertia are all zero (then only the diagonal is used).
    pub(super) diagonal: bool,
    /// Link-side armature `G² Jm` [kg·m²] (0 unless the model includes motor inertia).
    pub(super) armature: f64,
}

impl LinkConst {
    /// The constants of every link of `model`, base to tip.
    fn of_model(model: &RobotModel) -> Vec<LinkConst> {
        model
            .links
            .iter()
            .map(|l| {
                let (sa, ca) = l.alpha_prev.sin_cos();
                let [ixx, iyy, izz, ixy, iyz, ixz] = l.inertia;
                LinkConst {
                    ca,
                    sa,
                    p: [l.a_prev, -sa * l.d, ca * l.d],
                    offset: l.theta_offset,
                    m: l.mass,
                    pc: l.com,
                    mpc: scale(l.mass, l.com),
                    inertia: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
                    diagonal: ixy == 0.0 && iyz == 0.0 && ixz == 0.0,
                    armature: if model.include_motor_inertia {
                        l.gear_ratio * l.gear_ratio * l.motor_inertia
                    } else {
                        0.0
                    },
                }
            })
            .collect()
    }
}

/// The robot as the Newton–Euler recursion reads it (the model half of pinocchio's
/// model/data split): per link `cos/sin α`, the origin offset, the offset of `θ`, `m`, `p_c`,
/// `m·p_c`, the inertia and the armature, and gravity. Immutable and `Sync`: built once per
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
            gravity: model.gravity,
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
    /// Per link: `cos/sin(theta_i)`, force `F_i` [N] and moment `N_i` [N·m] (eq. 28-29).
    cs: Vec<(f64, f64)>,
    force: Vec<V3>,
    moment: Vec<V3>,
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
            cs: vec![(1.0, 0.0); n],
            force: vec![[0.0; 3]; n],
            moment: vec![[0.0; 3]; n],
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

/// The core recursion (eq. 24-32). `with_gravity = false` drops the base acceleration `-g`.
#[inline(always)]
fn newton_euler(
    ws: &mut RneWorkspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    with_gravity: bool,
    tau: &mut [f64],
) {
    // Slices of length n let the compiler drop the bounds checks below.
    let n = ws.links.len();
    let (links, cs) = (&ws.links[..n], &mut ws.cs[..n]);
    let (force, moment) = (&mut ws.force[..n], &mut ws.moment[..n]);
    let (q, qd, qdd, tau) = (&q[..n], &qd[..n], &qdd[..n], &mut tau[..n]);
    // Outward iteration, i: 0 -> n-1 (eq. 24-29), in frame {i}.
    let mut w: V3 = [0.0; 3];
    let mut wd: V3 = [0.0; 3];
    let mut vd: V3 = if with_gravity {
        scale(-1.0, ws.gravity)
    } else {
        [0.0; 3]
    };
    for i in 0..n {
        let l = &links[i];
        let (s, c) = sin_cos(q[i] + l.offset);
        cs[i] = (c, s);
        let (qdi, qddi) = (qd[i], qdd[i]);
        // eq. 26: linear acceleration of origin i, computed in {i-1} then rotated.
        let vd_prev = add(add(cross(wd, l.p), cross(w, cross(w, l.p))), vd);
        vd = rot_to_next(l.ca, l.sa, c, s, vd_prev);
        // eq. 24-25.
        let rw = rot_to_next(l.ca, l.sa, c, s, w);
        let rwd = rot_to_next(l.ca, l.sa, c, s, wd);
        w = [rw[0], rw[1], rw[2] + qdi];
        wd = [rwd[0] + rw[1] * qdi, rwd[1] - rw[0] * qdi, rwd[2] + qddi];
        // eq. 27-29, with F = m·v̇_c written through m·p_c.
        force[i] = add(
            add(cross(wd, l.mpc), cross(w, cross(w, l.mpc))),
            scale(l.m, vd),
        );
        let (iwd, iw) = if l.diagonal {
            let d = [l.inertia[0][0], l.inertia[1][1], l.inertia[2][2]];
            (
                [d[0] * wd[0], d[1] * wd[1], d[2] * wd[2]],
                [d[0] * w[0], d[1] * w[1], d[2] * w[2]],
            )
        } else {
            (mat_vec(&l.inertia, wd), mat_vec(&l.inertia, w))
        };
        moment[i] = add(iwd, cross(w, iw));
    }
    // Inward iteration, i: n-1 -> 0 (eq. 30-32), in frame {i}.
    let mut f: V3 = [0.0; 3];
    let mut nm: V3 = [0.0; 3];
    for i in (0..n).rev() {
        let l = &links[i];
        // f, nm hold f_{i+1}, n_{i+1} in {i+1}; rotate them into {i} with {i} <- {i+1}.
        let (rf, rn, p_next) = if i + 1 < n {
            let ln = &links[i + 1];
            let (c, s) = cs[i + 1];
            (
                rot_to_prev(ln.ca, ln.sa, c, s, f),
                rot_to_prev(ln.ca, ln.sa, c, s, nm),
                ln.p,
            )
        } else {
            ([0.0; 3], [0.0; 3], [0.0; 3])
        };
        f = add(rf, force[i]);
        nm = add(
            add(add(moment[i], rn), cross(l.pc, force[i])),
            cross(p_next, rf),
        );
        tau[i] = nm[2] + l.armature * qdd[i];
    }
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
    newton_euler(ws, q, qd, qdd, true, tau);
}

/// Gravity torque `G(q)` [N·m] at joint angles `q` \[rad\]: [`rne`] with `qd = qdd = 0`.
///
/// # Panics
/// As [`rne`].
pub fn gravity_torque(model: &RobotModel, ws: &mut RneWorkspace, q: &[f64], tau: &mut [f64]) {
    ws.check(model, "gravity_torque", &[q.len(), tau.len()]);
    let zeros = std::mem::take(&mut ws.zeros);
    newton_euler(ws, q, &zeros, &zeros, true, tau);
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
        newton_euler(ws, q, &zeros, &unit, false, col);
        unit[j] = 0.0;
    }
    ws.zeros = zeros;
    ws.unit = unit;
    m
}
