//! The recursive Newton–Euler algorithm (paper eq. 24-32, Craig's formulation in modified DH),
//! written once for any [`Real`]: one `f64` (the scalar [`super::rne`], the reference) or
//! [`Lanes`] of `f64`, one state per SIMD lane ([`super::LaneDynamics`]). The WGSL kernel and
//! its f32 twin (`eval::gpu`) are the other two copies.
//!
//! Both instances do the same operations in the same order; they differ only in rounding: on
//! lanes a product followed by a sum is fused (`f64::mul_add`, an FMA instruction in the
//! AVX-512/AVX2 code the callers dispatch to), on the scalar path it is rounded twice, as
//! that path has always computed it (so the scalar results and their reference checks stay
//! bit for bit the same). Tests hold the lanes to the scalar path at 1e-12 relative.

use super::lanes::{Lanes, add, fma, sin_cos_lanes, splat};
use super::model::RobotModel;
use super::trig::sin_cos;

/// A 3-vector of `f64`.
pub(crate) type V3 = [f64; 3];

/// Per-link constants of the Newton–Euler recursion, precomputed from the model.
#[derive(Clone, Debug)]
pub(crate) struct LinkConst {
    /// `cos/sin(alpha_i)` of the joint frame (`alpha_{i-1}` in modified DH).
    pub(super) ca: f64,
    pub(super) sa: f64,
    /// Origin of {i} in {i-1} \[m\] (modified DH, eq. 1: `(a_{i-1}, -sin α·d_i, cos α·d_i)`).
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
    pub(super) fn of_model(model: &RobotModel) -> Vec<LinkConst> {
        model
            .links
            .iter()
            .map(|l| {
                let (sa, ca) = l.frame.alpha.sin_cos();
                let [ixx, iyy, izz, ixy, iyz, ixz] = l.inertia;
                LinkConst {
                    ca,
                    sa,
                    p: l.frame.origin,
                    offset: l.frame.theta_offset,
                    m: l.mass,
                    pc: l.com,
                    mpc: l.com.map(|c| l.mass * c),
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

/// The arithmetic the recursion needs of its number type (see the module docs for the
/// rounding of the `*_add`/`*_sub` forms). `k` is a constant of the model.
pub(crate) trait Real: Copy {
    /// `k` in every lane.
    fn splat(k: f64) -> Self;
    fn add(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    /// `self · b + c`.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `self · b - c`.
    fn mul_sub(self, b: Self, c: Self) -> Self;
    /// `c - self · b`.
    fn neg_mul_add(self, b: Self, c: Self) -> Self;
    /// `k · self`.
    fn scale(self, k: f64) -> Self;
    /// `k · self + c`.
    fn scale_add(self, k: f64, c: Self) -> Self;
    /// `k · self - c`.
    fn scale_sub(self, k: f64, c: Self) -> Self;
    /// `(sin self, cos self)` \[rad\].
    fn sin_cos(self) -> (Self, Self);
}

impl Real for f64 {
    #[inline(always)]
    fn splat(k: f64) -> Self {
        k
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self + b
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self * b
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self * b + c
    }
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        self * b - c
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        c - self * b
    }
    #[inline(always)]
    fn scale(self, k: f64) -> Self {
        k * self
    }
    #[inline(always)]
    fn scale_add(self, k: f64, c: Self) -> Self {
        k * self + c
    }
    #[inline(always)]
    fn scale_sub(self, k: f64, c: Self) -> Self {
        k * self - c
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

impl Real for Lanes {
    #[inline(always)]
    fn splat(k: f64) -> Self {
        splat(k)
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        add(self, b)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] * b[l])
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        fma(self, b, c)
    }
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        std::array::from_fn(|l| self[l].mul_add(b[l], -c[l]))
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        std::array::from_fn(|l| (-self[l]).mul_add(b[l], c[l]))
    }
    #[inline(always)]
    fn scale(self, k: f64) -> Self {
        self.map(|x| k * x)
    }
    #[inline(always)]
    fn scale_add(self, k: f64, c: Self) -> Self {
        std::array::from_fn(|l| k.mul_add(self[l], c[l]))
    }
    #[inline(always)]
    fn scale_sub(self, k: f64, c: Self) -> Self {
        std::array::from_fn(|l| k.mul_add(self[l], -c[l]))
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos_lanes(self)
    }
}

#[inline(always)]
fn add3<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [a[0].add(b[0]), a[1].add(b[1]), a[2].add(b[2])]
}

/// `a × b`.
#[inline(always)]
fn cross<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        a[1].mul_sub(b[2], a[2].mul(b[1])),
        a[2].mul_sub(b[0], a[0].mul(b[2])),
        a[0].mul_sub(b[1], a[1].mul(b[0])),
    ]
}

/// `a × c` for a constant vector `c`.
#[inline(always)]
fn cross_const<T: Real>(a: [T; 3], c: V3) -> [T; 3] {
    [
        a[1].scale_sub(c[2], a[2].scale(c[1])),
        a[2].scale_sub(c[0], a[0].scale(c[2])),
        a[0].scale_sub(c[1], a[1].scale(c[0])),
    ]
}

/// `c × a` for a constant vector `c`.
#[inline(always)]
fn const_cross<T: Real>(c: V3, a: [T; 3]) -> [T; 3] {
    [
        a[2].scale_sub(c[1], a[1].scale(c[2])),
        a[0].scale_sub(c[2], a[2].scale(c[0])),
        a[1].scale_sub(c[0], a[0].scale(c[1])),
    ]
}

/// `I · v` for a link's inertia [kg·m²]: the diagonal alone when it has no products of
/// inertia, else the rows in order.
#[inline(always)]
fn inertia_times<T: Real>(l: &LinkConst, v: [T; 3]) -> [T; 3] {
    let m = &l.inertia;
    if l.diagonal {
        [
            v[0].scale(m[0][0]),
            v[1].scale(m[1][1]),
            v[2].scale(m[2][2]),
        ]
    } else {
        let row = |r: &V3| v[2].scale_add(r[2], v[1].scale_add(r[1], v[0].scale(r[0])));
        [row(&m[0]), row(&m[1]), row(&m[2])]
    }
}

/// `RotZ(θ)ᵀ · RotX(α)ᵀ · v`: frame {i-1} to frame {i}, with `ca`, `sa` = `cos/sin α` and
/// `c`, `s` = `cos/sin θ`.
#[inline(always)]
fn rot_to_next<T: Real>(ca: f64, sa: f64, c: T, s: T, v: [T; 3]) -> [T; 3] {
    let u = v[1].scale_add(ca, v[2].scale(sa));
    let z = v[2].scale_sub(ca, v[1].scale(sa));
    [c.mul_add(v[0], s.mul(u)), c.mul_sub(u, s.mul(v[0])), z]
}

/// `RotX(α) · RotZ(θ) · v`: frame {i} to frame {i-1} (the inverse of [`rot_to_next`]).
#[inline(always)]
fn rot_to_prev<T: Real>(ca: f64, sa: f64, c: T, s: T, v: [T; 3]) -> [T; 3] {
    let x = c.mul_sub(v[0], s.mul(v[1]));
    let y = s.mul_add(v[0], c.mul(v[1]));
    [
        x,
        y.scale_sub(ca, v[2].scale(sa)),
        y.scale_add(sa, v[2].scale(ca)),
    ]
}

/// Scratch of [`newton_euler`]: per link `cos/sin θ`, force `F_i` [N] and moment `N_i`
/// [N·m] (eq. 28-29). Sized on first use.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch<T> {
    cs: Vec<(T, T)>,
    force: Vec<[T; 3]>,
    moment: Vec<[T; 3]>,
}

/// Joint torques `tau` [N·m] of the chain `links` for angles `q` \[rad\], velocities `qd`
/// [rad/s] and accelerations `qdd` [rad/s²] (each one per link), the base accelerating at
/// `base_acc` [m/s²] (`-g` for gravity, Craig): eq. 24-29 outwards, 30-32 inwards, each
/// link's motor armature `G² Jm qdd` added to its torque.
#[inline(always)]
pub(crate) fn newton_euler<T: Real>(
    links: &[LinkConst],
    base_acc: V3,
    ws: &mut Scratch<T>,
    q: &[T],
    qd: &[T],
    qdd: &[T],
    tau: &mut [T],
) {
    let n = links.len();
    if ws.cs.len() != n {
        ws.cs = vec![(T::splat(1.0), T::splat(0.0)); n];
        ws.force = vec![[T::splat(0.0); 3]; n];
        ws.moment = vec![[T::splat(0.0); 3]; n];
    }
    // Slices of length n let the compiler drop the bounds checks below.
    let (cs, force, moment) = (&mut ws.cs[..n], &mut ws.force[..n], &mut ws.moment[..n]);
    let (q, qd, qdd, tau) = (&q[..n], &qd[..n], &qdd[..n], &mut tau[..n]);
    let zero = [T::splat(0.0); 3];
    // Outward iteration, i: 0 -> n-1 (eq. 24-29), in frame {i}.
    let (mut w, mut wd) = (zero, zero);
    let mut vd = base_acc.map(T::splat);
    for i in 0..n {
        let l = &links[i];
        let (s, c) = q[i].add(T::splat(l.offset)).sin_cos();
        cs[i] = (c, s);
        // eq. 26: linear acceleration of origin i, computed in {i-1} then rotated.
        let vd_prev = add3(
            add3(cross_const(wd, l.p), cross(w, cross_const(w, l.p))),
            vd,
        );
        vd = rot_to_next(l.ca, l.sa, c, s, vd_prev);
        // eq. 24-25.
        let rw = rot_to_next(l.ca, l.sa, c, s, w);
        let rwd = rot_to_next(l.ca, l.sa, c, s, wd);
        w = [rw[0], rw[1], rw[2].add(qd[i])];
        wd = [
            rw[1].mul_add(qd[i], rwd[0]),
            rw[0].neg_mul_add(qd[i], rwd[1]),
            rwd[2].add(qdd[i]),
        ];
        // eq. 27-29, with F = m·v̇_c written through m·p_c.
        let coriolis = add3(cross_const(wd, l.mpc), cross(w, cross_const(w, l.mpc)));
        force[i] = std::array::from_fn(|k| T::splat(l.m).mul_add(vd[k], coriolis[k]));
        moment[i] = add3(inertia_times(l, wd), cross(w, inertia_times(l, w)));
    }
    // Inward iteration, i: n-1 -> 0 (eq. 30-32), in frame {i}.
    let (mut f, mut nm) = (zero, zero);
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
            (zero, zero, [0.0; 3])
        };
        f = add3(rf, force[i]);
        nm = add3(
            add3(add3(moment[i], rn), const_cross(l.pc, force[i])),
            const_cross(p_next, rf),
        );
        tau[i] = qdd[i].scale_add(l.armature, nm[2]);
    }
}
