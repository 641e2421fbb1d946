//! Newton–Euler inverse dynamics of [`LANES`](super::LANES) states at once, one per SIMD lane: the
//! recursion of [`super::rne`] (paper eq. 24-32, the same steps in the same order) on lanes
//! ([`super::lanes`]), with a polynomial `sin/cos` ([`sin_cos_lanes`]). The link constants come
//! from the immutable [`DynamicsModel`] (built once per robot, shared by every thread); a
//! [`LaneDynamics`] holds scratch only. Tests hold it to [`super::rne`] at 1e-12 relative.

use super::dynamics::DynamicsModel;
use super::lanes::{
    L3, Lanes, add, add3, ccross3, cross3, cross3c, fma, fma3, fmac, fnma, mat_vec3, rot_to_next,
    rot_to_prev, sin_cos_lanes, splat,
};

/// Scratch of the lane Newton–Euler (see the module docs): per link the lane `cos/sin θ`,
/// force and moment. Sized on first use; any robot's [`DynamicsModel`] can use it.
#[derive(Clone, Debug, Default)]
pub struct LaneDynamics {
    cs: Vec<(Lanes, Lanes)>,
    force: Vec<L3>,
    moment: Vec<L3>,
}

impl LaneDynamics {
    /// Joint torques [N·m] of `model` per joint and lane for angles `q` \[rad\], velocities
    /// `qd` [rad/s] and accelerations `qdd` [rad/s²] (each `n` lane vectors).
    #[inline(always)]
    pub fn torques(
        &mut self,
        model: &DynamicsModel,
        q: &[Lanes],
        qd: &[Lanes],
        qdd: &[Lanes],
        tau: &mut [Lanes],
    ) {
        let links = &model.links[..];
        let n = links.len();
        assert!(q.len() == n && qd.len() == n && qdd.len() == n && tau.len() == n);
        if self.cs.len() != n {
            self.cs = vec![(splat(1.0), splat(0.0)); n];
            self.force = vec![[splat(0.0); 3]; n];
            self.moment = vec![[splat(0.0); 3]; n];
        }
        let (cs, force, moment) = (&mut self.cs, &mut self.force, &mut self.moment);
        let mut w: L3 = [splat(0.0); 3];
        let mut wd: L3 = [splat(0.0); 3];
        let mut vd: L3 = model.gravity.map(|g| splat(-g));
        for i in 0..n {
            let l = &links[i];
            let (s, c) = sin_cos_lanes(q[i].map(|x| x + l.offset));
            cs[i] = (c, s);
            let p = l.p.map(splat);
            let vd_prev = add3(add3(cross3(wd, p), cross3(w, cross3(w, p))), vd);
            vd = rot_to_next(l.ca, l.sa, c, s, vd_prev);
            let rw = rot_to_next(l.ca, l.sa, c, s, w);
            let rwd = rot_to_next(l.ca, l.sa, c, s, wd);
            w = [rw[0], rw[1], add(rw[2], qd[i])];
            wd = [
                fma(rw[1], qd[i], rwd[0]),
                fnma(rw[0], qd[i], rwd[1]),
                add(rwd[2], qdd[i]),
            ];
            force[i] = fma3(
                splat(l.m),
                vd,
                add3(cross3c(wd, l.mpc), cross3(w, cross3c(w, l.mpc))),
            );
            moment[i] = add3(mat_vec3(&l.inertia, wd), cross3(w, mat_vec3(&l.inertia, w)));
        }
        let mut f: L3 = [splat(0.0); 3];
        let mut nm: L3 = [splat(0.0); 3];
        for i in (0..n).rev() {
            let l = &links[i];
            let (rf, rn, p_next) = if i + 1 < n {
                let ln = &links[i + 1];
                let (c, s) = cs[i + 1];
                (
                    rot_to_prev(ln.ca, ln.sa, c, s, f),
                    rot_to_prev(ln.ca, ln.sa, c, s, nm),
                    ln.p,
                )
            } else {
                ([splat(0.0); 3], [splat(0.0); 3], [0.0; 3])
            };
            f = add3(rf, force[i]);
            nm = add3(
                add3(add3(moment[i], rn), ccross3(l.pc, force[i])),
                ccross3(p_next, rf),
            );
            tau[i] = fmac(l.armature, qdd[i], nm[2]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::LANES;
    use crate::robot::lanes::sweep;
    use crate::robot::{RneWorkspace, RobotModel, rne};
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// The lane recursion against `crate::robot::rne`, for the rigid body and with armature.
    #[test]
    fn lane_dynamics_match_robot_rne() {
        let mut rng = Pcg64::seed_from_u64(5);
        for armature in [false, true] {
            let mut model = RobotModel::puma560();
            model.include_motor_inertia = armature;
            let dm = DynamicsModel::new(&model);
            let mut lanes = LaneDynamics::default();
            let mut ws = RneWorkspace::new(&model);
            let n = model.dof();
            for _ in 0..sweep() / LANES + 1 {
                let mut draw = |a: f64| -> Vec<Lanes> {
                    (0..n)
                        .map(|_| std::array::from_fn(|_| rng.random_range(-a..a)))
                        .collect()
                };
                let (q, qd, qdd) = (draw(3.2), draw(2.0), draw(5.0));
                let mut tau = vec![splat(0.0); n];
                lanes.torques(&dm, &q, &qd, &qdd, &mut tau);
                for l in 0..LANES {
                    let pick = |v: &[Lanes]| v.iter().map(|x| x[l]).collect::<Vec<f64>>();
                    let mut want = vec![0.0; n];
                    rne(
                        &model,
                        &mut ws,
                        &pick(&q),
                        &pick(&qd),
                        &pick(&qdd),
                        &mut want,
                    );
                    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                    for j in 0..n {
                        assert!(
                            (tau[j][l] - want[j]).abs() < 1e-12 * scale,
                            "joint {j}: {} vs {}",
                            tau[j][l],
                            want[j]
                        );
                    }
                }
            }
        }
    }
}
