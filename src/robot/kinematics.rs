//! Forward kinematics of a modified-DH chain (paper eq. 1-3).
//!
//! `{i-1} -> {i} = RotX(alpha_{i-1}) · TransX(a_{i-1}) · RotZ(theta_i) · TransZ(d_i)`,
//! `theta_i = q_i + theta_offset_i` (eq. 1). No base or tool transform: frame {n} is the end
//! frame; for the Puma560 its origin is the wrist centre.

use nalgebra::Matrix4;

use super::model::RobotModel;
use super::trig::sin_cos;

/// A rigid transform kept as a rotation (rows) and a translation: cheaper to chain than a
/// 4×4 matrix.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pose {
    pub r: [[f64; 3]; 3],
    pub p: [f64; 3],
}

impl Pose {
    pub(crate) const IDENTITY: Pose = Pose {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        p: [0.0; 3],
    };

    /// `self · T_link` where `T_link` is the modified-DH transform of eq. 1 with
    /// `cos/sin(alpha_{i-1})`, `a_{i-1}`, `d_i` and `cos/sin(theta_i)`.
    #[inline(always)]
    pub(crate) fn then_link(&self, ca: f64, sa: f64, a: f64, d: f64, c: f64, s: f64) -> Pose {
        // Local link transform (eq. 1): rotation columns and origin in {i-1}.
        let lx = [c, s * ca, s * sa];
        let ly = [-s, c * ca, c * sa];
        let lz = [0.0, -sa, ca];
        let lp = [a, -sa * d, ca * d];
        let mut out = Pose::IDENTITY;
        for (row, rr) in self.r.iter().enumerate() {
            out.r[row] = [
                rr[0] * lx[0] + rr[1] * lx[1] + rr[2] * lx[2],
                rr[0] * ly[0] + rr[1] * ly[1] + rr[2] * ly[2],
                rr[0] * lz[0] + rr[1] * lz[1] + rr[2] * lz[2],
            ];
            out.p[row] = rr[0] * lp[0] + rr[1] * lp[1] + rr[2] * lp[2] + self.p[row];
        }
        out
    }

    /// The same transform as a homogeneous 4×4 matrix.
    pub(crate) fn to_matrix(self) -> Matrix4<f64> {
        let (r, p) = (self.r, self.p);
        Matrix4::new(
            r[0][0], r[0][1], r[0][2], p[0], r[1][0], r[1][1], r[1][2], p[1], r[2][0], r[2][1],
            r[2][2], p[2], 0.0, 0.0, 0.0, 1.0,
        )
    }
}

/// Walks the chain for joint angles `q` \[rad\], calling `visit(i, pose of {i+1} in the base)`
/// for every link `i = 0..n-1`; returns the end pose.
#[inline(always)]
fn walk(model: &RobotModel, q: &[f64], mut visit: impl FnMut(usize, &Pose)) -> Pose {
    assert_eq!(
        q.len(),
        model.dof(),
        "forward kinematics: q has {} entries, the robot has {} joints",
        q.len(),
        model.dof()
    );
    let mut pose = Pose::IDENTITY;
    for (i, (link, &qi)) in model.links.iter().zip(q).enumerate() {
        let (sa, ca) = sin_cos(link.alpha_prev);
        let (s, c) = sin_cos(qi + link.theta_offset);
        pose = pose.then_link(ca, sa, link.a_prev, link.d, c, s);
        visit(i, &pose);
    }
    pose
}

/// The end frame {n} in the base frame, `0_nT = 0_1T · 1_2T ··· n-1_nT` (eq. 1-3), for joint
/// angles `q` \[rad\] (length `n`). Translation in \[m\]. Allocation-free.
///
/// # Panics
/// If `q.len() != model.dof()` (a programming error: user input is checked before, e.g. by
/// the CLI with `finite_vec`).
pub fn fk_end(model: &RobotModel, q: &[f64]) -> Matrix4<f64> {
    walk(model, q, |_, _| {}).to_matrix()
}

/// Reusable storage for [`fk_frames`]: one 4×4 matrix per link.
#[derive(Clone, Debug)]
pub struct FkWorkspace {
    frames: Vec<Matrix4<f64>>,
}

impl FkWorkspace {
    /// A workspace for `model` (its number of joints).
    pub fn new(model: &RobotModel) -> Self {
        FkWorkspace {
            frames: vec![Matrix4::identity(); model.dof()],
        }
    }
}

/// Every link frame `0_iT`, `i = 1..=n`, in the base frame (translations in \[m\]) for joint
/// angles `q` \[rad\]; element `i-1` of the returned slice is frame {i}, the last one is the end
/// frame ([`fk_end`]). Allocation-free: the frames live in `ws`.
///
/// # Panics
/// If `q.len()` or the workspace size differs from `model.dof()`.
pub fn fk_frames<'w>(model: &RobotModel, q: &[f64], ws: &'w mut FkWorkspace) -> &'w [Matrix4<f64>] {
    assert_eq!(
        ws.frames.len(),
        model.dof(),
        "FkWorkspace was made for another robot"
    );
    let frames = &mut ws.frames;
    walk(model, q, |i, pose| frames[i] = pose.to_matrix());
    &ws.frames
}
