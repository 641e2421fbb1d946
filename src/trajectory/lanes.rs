//! Structure-of-arrays torque sampling: [`LANES`] trajectories at a time, one per SIMD lane.
//!
//! Every lane evaluates the same sample index of the same span (the layout of
//! [`TorqueSampling`]) on its own trajectory: its own span lengths and polynomial coefficients.
//! The spline evaluation and the Newton–Euler recursion are written as plain loops over
//! `[f64; LANES]` arrays, which the compiler turns into SIMD instructions (compiled for
//! AVX-512F or AVX2, each with FMA, when the CPU has them, selected at run time). Products
//! followed by a sum are fused (`f64::mul_add`: one rounding, an FMA instruction there, a
//! correctly rounded library call elsewhere), so the results are the same IEEE operations in
//! the same order on every CPU and do not depend on which path ran.
//!
//! The spline fit runs in lanes too ([`fit_lanes`], the lane case of
//! [`crate::trajectory::LaneFit`]). [`SimdPath`] names the instruction set chosen at run time;
//! tests force each one and compare the results bit for bit.
//!
//! [`LaneDynamics`] is the Newton–Euler recursion of [`crate::robot::rne`] (paper eq. 24-32, the
//! same steps in the same order) on lanes, with a polynomial `sin/cos`
//! ([`sin_cos_lanes`]); tests hold it to [`crate::robot::rne`] at 1e-12 relative. The
//! refinement of the maxima ([`crate::trajectory::torque_maxima`]) runs in lanes as well.

use super::bspline::{BoundaryConditions, N_COEF, QuinticBSpline};
use super::fit::LaneFit;
use super::kinematic_maxima::JointMaxima;
use super::poly::{bernstein_bounds, derivative_coefficients, eval_poly};
use super::torque_bound::{
    CPU_EVALUATION_BUDGET, Candidate, IntervalSearch, difference_weights, interval_bound,
    interval_curvature, quick_bound, resolved_per_span, second_difference,
};
use super::torque_maxima::{Bracket, PeakChoice, TorqueSampling, is_peak};
use crate::robot::{LinkConst, RobotModel};

/// Trajectories evaluated together.
pub const LANES: usize = 8;

/// Lane coefficients per span and joint: `q` (6), `q̇` (5), `q̈` (4).
const STRIDE: usize = N_COEF + 5 + 4;

/// One `f64` per lane.
pub type Lanes = [f64; LANES];
type L3 = [Lanes; 3];

#[inline(always)]
fn splat(x: f64) -> Lanes {
    [x; LANES]
}
#[inline(always)]
fn zip(a: Lanes, b: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
    std::array::from_fn(|l| f(a[l], b[l]))
}
#[inline(always)]
fn add(a: Lanes, b: Lanes) -> Lanes {
    zip(a, b, |x, y| x + y)
}
#[inline(always)]
fn mul(a: Lanes, b: Lanes) -> Lanes {
    zip(a, b, |x, y| x * y)
}
#[inline(always)]
fn mulc(k: f64, a: Lanes) -> Lanes {
    a.map(|x| k * x)
}
/// `a · b + c`, fused (one rounding: `f64::mul_add`, an FMA instruction in the AVX2/AVX-512
/// builds, which enable `fma`).
#[inline(always)]
fn fma(a: Lanes, b: Lanes, c: Lanes) -> Lanes {
    std::array::from_fn(|l| a[l].mul_add(b[l], c[l]))
}
/// `a · b - c`, fused.
#[inline(always)]
fn fms(a: Lanes, b: Lanes, c: Lanes) -> Lanes {
    std::array::from_fn(|l| a[l].mul_add(b[l], -c[l]))
}
/// `c - a · b`, fused.
#[inline(always)]
fn fnma(a: Lanes, b: Lanes, c: Lanes) -> Lanes {
    std::array::from_fn(|l| (-a[l]).mul_add(b[l], c[l]))
}
/// `k · a + c` for a constant `k`, fused.
#[inline(always)]
fn fmac(k: f64, a: Lanes, c: Lanes) -> Lanes {
    std::array::from_fn(|l| k.mul_add(a[l], c[l]))
}
/// `k · a - c` for a constant `k`, fused.
#[inline(always)]
fn fmsc(k: f64, a: Lanes, c: Lanes) -> Lanes {
    std::array::from_fn(|l| k.mul_add(a[l], -c[l]))
}
#[inline(always)]
fn add3(a: L3, b: L3) -> L3 {
    [add(a[0], b[0]), add(a[1], b[1]), add(a[2], b[2])]
}
/// `k · a + c` per component.
#[inline(always)]
fn fma3(k: Lanes, a: L3, c: L3) -> L3 {
    [fma(k, a[0], c[0]), fma(k, a[1], c[1]), fma(k, a[2], c[2])]
}
#[inline(always)]
fn cross3(a: L3, b: L3) -> L3 {
    [
        fms(a[1], b[2], mul(a[2], b[1])),
        fms(a[2], b[0], mul(a[0], b[2])),
        fms(a[0], b[1], mul(a[1], b[0])),
    ]
}
/// `a × c` for a constant vector `c`.
#[inline(always)]
fn cross3c(a: L3, c: [f64; 3]) -> L3 {
    [
        fmsc(c[2], a[1], mulc(c[1], a[2])),
        fmsc(c[0], a[2], mulc(c[2], a[0])),
        fmsc(c[1], a[0], mulc(c[0], a[1])),
    ]
}
/// `c × a` for a constant vector `c`.
#[inline(always)]
fn ccross3(c: [f64; 3], a: L3) -> L3 {
    [
        fmsc(c[1], a[2], mulc(c[2], a[1])),
        fmsc(c[2], a[0], mulc(c[0], a[2])),
        fmsc(c[0], a[1], mulc(c[1], a[0])),
    ]
}
/// `M · v` for a constant 3×3 matrix (rows).
#[inline(always)]
fn mat_vec3(m: &[[f64; 3]; 3], v: L3) -> L3 {
    let row = |r: &[f64; 3]| fmac(r[2], v[2], fmac(r[1], v[1], mulc(r[0], v[0])));
    [row(&m[0]), row(&m[1]), row(&m[2])]
}
/// `RotZ(θ)ᵀ · RotX(α)ᵀ · v`: frame {i-1} to frame {i} (as `robot::vec3::rot_to_next`).
#[inline(always)]
fn rot_to_next(ca: f64, sa: f64, c: Lanes, s: Lanes, v: L3) -> L3 {
    let u = fmac(ca, v[1], mulc(sa, v[2]));
    let z = fmsc(ca, v[2], mulc(sa, v[1]));
    [fma(c, v[0], mul(s, u)), fms(c, u, mul(s, v[0])), z]
}
/// `RotX(α) · RotZ(θ) · v`: frame {i} to frame {i-1} (as `robot::vec3::rot_to_prev`).
#[inline(always)]
fn rot_to_prev(ca: f64, sa: f64, c: Lanes, s: Lanes, v: L3) -> L3 {
    let x = fms(c, v[0], mul(s, v[1]));
    let y = fma(s, v[0], mul(c, v[1]));
    [x, fmsc(ca, y, mulc(sa, v[2])), fmac(sa, y, mulc(ca, v[2]))]
}

/// `(sin x, cos x)` per lane: Cody–Waite reduction by π/2 (exact for `|x| < 2^20`), then the
/// Cephes minimax polynomials on `[-π/4, π/4]`; within 2 ulp of `f64::sin_cos` for
/// `|x| < 1e5` (tested). Non-finite lanes give NaN.
#[inline(always)]
pub fn sin_cos_lanes(x: Lanes) -> (Lanes, Lanes) {
    const PIO2_HI: f64 = 1.570_796_326_734_125_6; // first 33 bits of π/2
    const PIO2_LO: f64 = 6.077_100_506_506_192e-11; // π/2 - PIO2_HI
    const S: [f64; 6] = [
        1.589_623_015_765_465_7e-10,
        -2.505_074_776_285_780_7e-8,
        2.755_731_362_138_572_5e-6,
        -1.984_126_982_958_954e-4,
        8.333_333_333_322_118e-3,
        -1.666_666_666_666_663e-1,
    ];
    const C: [f64; 6] = [
        -1.135_853_652_138_768_2e-11,
        2.087_570_084_197_473e-9,
        -2.755_731_417_929_674e-7,
        2.480_158_728_885_170_5e-5,
        -1.388_888_888_887_305_6e-3,
        4.166_666_666_666_659_3e-2,
    ];
    let mut sin = [0.0; LANES];
    let mut cos = [0.0; LANES];
    for l in 0..LANES {
        let q = (x[l] * std::f64::consts::FRAC_2_PI).round();
        let r = (x[l] - q * PIO2_HI) - q * PIO2_LO;
        let z = r * r;
        let horner = |p: &[f64; 6]| p[1..].iter().fold(p[0], |acc, &k| acc.mul_add(z, k));
        let (ps, pc) = (horner(&S), horner(&C));
        let s = (r * z).mul_add(ps, r);
        let c = (z * z).mul_add(pc, (-0.5f64).mul_add(z, 1.0));
        // Quadrant 0..3 of q (as f64, branch-free selects).
        let quad = q - 4.0 * (q * 0.25).floor();
        let odd = quad == 1.0 || quad == 3.0;
        let (s1, c1) = if odd { (c, s) } else { (s, c) };
        sin[l] = if quad >= 2.0 { -s1 } else { s1 };
        cos[l] = if quad == 1.0 || quad == 2.0 { -c1 } else { c1 };
    }
    (sin, cos)
}

/// Newton–Euler inverse dynamics of [`LANES`] states at once (see the module docs), with its
/// scratch. Built from the same model as the scalar [`crate::robot::rne`] it mirrors.
#[derive(Clone, Debug)]
pub struct LaneDynamics {
    links: Vec<LinkConst>,
    gravity: [f64; 3],
    cs: Vec<(Lanes, Lanes)>,
    force: Vec<L3>,
    moment: Vec<L3>,
}

impl LaneDynamics {
    /// Precomputes the link constants of `model` (as [`crate::robot::RneWorkspace::new`]).
    pub fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        let links = LinkConst::of_model(model);
        Self {
            links,
            gravity: model.gravity,
            cs: vec![(splat(1.0), splat(0.0)); n],
            force: vec![[splat(0.0); 3]; n],
            moment: vec![[splat(0.0); 3]; n],
        }
    }

    /// Joint torques [N·m] per joint and lane for angles `q` \[rad\], velocities `qd` [rad/s] and
    /// accelerations `qdd` [rad/s²] (each `n` lane vectors).
    #[inline(always)]
    pub fn torques(&mut self, q: &[Lanes], qd: &[Lanes], qdd: &[Lanes], tau: &mut [Lanes]) {
        let n = self.links.len();
        assert!(q.len() == n && qd.len() == n && qdd.len() == n && tau.len() == n);
        let (links, cs, force, moment) =
            (&self.links, &mut self.cs, &mut self.force, &mut self.moment);
        let mut w: L3 = [splat(0.0); 3];
        let mut wd: L3 = [splat(0.0); 3];
        let mut vd: L3 = self.gravity.map(|g| splat(-g));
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

/// Scratch for the lane torque sampling (`sample_torques_lanes`): transposed span
/// coefficients and kinematic bounds, lane states, and the running torque maxima and peak
/// choices.
#[derive(Clone, Debug, Default)]
pub struct LaneScratch {
    /// `coef[(span·n + joint)·STRIDE + k][lane]`: the [`N_COEF`] coefficients of `q`, then
    /// those of `q̇` (5) and `q̈` (4), in the local time of the span.
    coef: Vec<Lanes>,
    /// `bounds[(span·n + joint)·3 + quantity][lane]`: the Bernstein bounds of `q`, `q̇`, `q̈`
    /// ([`crate::trajectory::kinematic_maxima`]), for the kinematic maxima.
    bounds: Vec<Lanes>,
    h: Vec<Lanes>,
    t0: Vec<Lanes>,
    q: Vec<Lanes>,
    qd: Vec<Lanes>,
    qdd: Vec<Lanes>,
    tau: Vec<Lanes>,
    /// Running maximum of `|τ_j|` [N·m] per joint, and its time \[s\].
    max_abs: Vec<Lanes>,
    t_at: Vec<Lanes>,
    /// `τ_j` [N·m] (signed) of the last two samples per joint, oldest first.
    last_f: Vec<[Lanes; 2]>,
    /// Per joint: the second difference [N·m/s²] at the last sample but one.
    last_d2: Vec<Lanes>,
    /// `peaks[joint·LANES + lane]`: the peak of `|τ_joint|` to refine in that lane.
    peaks: Vec<PeakChoice>,
    /// `searches[joint·LANES + lane]`: the candidate intervals of the error bound.
    searches: Vec<IntervalSearch>,
    /// Sample intervals per span and lane.
    k_span: Vec<[usize; LANES]>,
}

impl LaneScratch {
    /// The bounds of `q`, `q̇`, `q̈` of `joint` on `span` in `lane` from the last sampling, as
    /// [`crate::trajectory::kinematic_maxima`] computes them for one trajectory (bit for bit).
    pub(crate) fn kinematic_bounds(
        &self,
        n: usize,
        span: usize,
        joint: usize,
        lane: usize,
    ) -> [f64; 3] {
        let b = &self.bounds[(span * n + joint) * 3..][..3];
        [b[0][lane], b[1][lane], b[2][lane]]
    }
}

/// Samples the torques of `LANES` trajectories (same joint and span counts) at the layout of
/// `sampling` and refines them, into each lane's maxima `out` (reset first): what
/// [`crate::trajectory::torque_maxima_into`] does for one (same samples, same peak choice,
/// same steps). Uses AVX-512 or AVX2 code when the CPU has it (same results).
pub fn sample_torques_lanes(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    match SimdPath::current() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `current` returns only a path the CPU supports (AVX-512F and FMA).
        SimdPath::Avx512 => unsafe { sample_avx512(splines, sampling, dynamics, ls, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above (AVX2 and FMA).
        SimdPath::Avx2 => unsafe { sample_avx2(splines, sampling, dynamics, ls, out) },
        _ => sample_generic::<Portable>(splines, sampling, dynamics, ls, out),
    }
}

/// Fits [`LANES`] splines at once ([`LaneFit::fit`], same arguments) in the AVX-512 or AVX2
/// code when the CPU has it (same results).
pub fn fit_lanes(
    fit: &mut LaneFit<LANES>,
    times: &[Lanes],
    via: &[f64],
    n: usize,
    bc: &BoundaryConditions,
) -> [bool; LANES] {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn avx512(
        f: &mut LaneFit<LANES>,
        t: &[Lanes],
        v: &[f64],
        n: usize,
        bc: &BoundaryConditions,
    ) -> [bool; LANES] {
        f.fit(t, v, n, bc)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn avx2(
        f: &mut LaneFit<LANES>,
        t: &[Lanes],
        v: &[f64],
        n: usize,
        bc: &BoundaryConditions,
    ) -> [bool; LANES] {
        f.fit(t, v, n, bc)
    }
    match SimdPath::current() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `current` returns only a path the CPU supports (AVX-512F and FMA).
        SimdPath::Avx512 => unsafe { avx512(fit, times, via, n, bc) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above (AVX2 and FMA).
        SimdPath::Avx2 => unsafe { avx2(fit, times, via, n, bc) },
        _ => fit.fit(times, via, n, bc),
    }
}

/// The instruction set the lane code runs with: the best the CPU has, chosen at run time.
/// Every path does the same IEEE operations in the same order (fused multiply-adds are
/// `f64::mul_add` everywhere), so the results do not depend on the path; a test forces each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimdPath {
    /// AVX-512F with FMA (x86-64).
    Avx512,
    /// AVX2 with FMA (x86-64).
    Avx2,
    /// Any CPU: the compiler's baseline target.
    Portable,
}

impl SimdPath {
    /// Every path, best first.
    pub const ALL: [SimdPath; 3] = [SimdPath::Avx512, SimdPath::Avx2, SimdPath::Portable];

    /// Whether this CPU can run the path.
    pub fn runs_here(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            match self {
                SimdPath::Avx512 => has!("avx512f") && has!("fma"),
                SimdPath::Avx2 => has!("avx2") && has!("fma"),
                SimdPath::Portable => true,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self == SimdPath::Portable
        }
    }

    /// The best path this CPU has.
    pub fn detected() -> SimdPath {
        let best = SimdPath::ALL.into_iter().find(|p| p.runs_here());
        best.unwrap_or(SimdPath::Portable)
    }

    /// The path the lane code takes now: [`SimdPath::detected`], or in tests the one forced
    /// on this thread by [`with_simd_path`].
    fn current() -> SimdPath {
        #[cfg(test)]
        if let Some(p) = FORCED_PATH.get() {
            return p;
        }
        SimdPath::detected()
    }
}

#[cfg(test)]
thread_local! {
    static FORCED_PATH: std::cell::Cell<Option<SimdPath>> = const { std::cell::Cell::new(None) };
}

/// Runs `f` with the lane code of this thread forced onto `path` (tests only: CI's machine
/// has AVX-512, so the other paths would never run). Panics if the CPU lacks `path`.
#[cfg(test)]
pub(crate) fn with_simd_path<R>(path: SimdPath, f: impl FnOnce() -> R) -> R {
    assert!(path.runs_here(), "this CPU cannot run {path:?}");
    let before = FORCED_PATH.replace(Some(path));
    let r = f();
    FORCED_PATH.set(before);
    r
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn sample_avx512(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    sample_generic::<Avx2>(splines, sampling, dynamics, ls, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn sample_avx2(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    sample_generic::<Avx2>(splines, sampling, dynamics, ls, out)
}

/// The lane operation the compiler does not vectorise by itself (it splits the comparisons
/// and the packing of their results into scalar pieces), per instruction set.
trait PeakMask {
    /// Bit `l` set where lane `l` of three consecutive samples is a sampled peak
    /// ([`is_peak`]`(fa[l], fb[l], fc[l])`).
    ///
    /// # Safety
    /// The CPU must have the instruction set of the implementation.
    unsafe fn peak_mask(fa: &Lanes, fb: &Lanes, fc: &Lanes) -> u32;
}

/// Any CPU: one lane at a time.
struct Portable;

impl PeakMask for Portable {
    #[inline(always)]
    unsafe fn peak_mask(fa: &Lanes, fb: &Lanes, fc: &Lanes) -> u32 {
        let mut bits = 0;
        for l in 0..LANES {
            bits |= u32::from(is_peak(fa[l], fb[l], fc[l])) << l;
        }
        bits
    }
}

/// AVX2 (and the AVX-512 build, which implies it): each condition compared for 4 lanes at
/// once, the results packed by `movemask`.
#[cfg(target_arch = "x86_64")]
struct Avx2;

#[cfg(target_arch = "x86_64")]
impl PeakMask for Avx2 {
    #[inline(always)]
    unsafe fn peak_mask(fa: &Lanes, fb: &Lanes, fc: &Lanes) -> u32 {
        use std::arch::x86_64::*;
        let mut bits = 0;
        for o in [0, 4] {
            // SAFETY: the caller guarantees AVX2; the loads read 4 f64 at offset 0 or 4.
            unsafe {
                let (a, b, c) = (
                    _mm256_loadu_pd(fa[o..].as_ptr()),
                    _mm256_loadu_pd(fb[o..].as_ptr()),
                    _mm256_loadu_pd(fc[o..].as_ptr()),
                );
                let ge = _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(b, a),
                    _mm256_cmp_pd::<_CMP_GE_OQ>(b, c),
                );
                let gt = _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(b, a),
                    _mm256_cmp_pd::<_CMP_GT_OQ>(b, c),
                );
                bits |= (_mm256_movemask_pd(_mm256_and_pd(ge, gt)) as u32) << o;
            }
        }
        bits
    }
}

#[inline(always)]
fn sample_generic<I: PeakMask>(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    let (n, m) = (splines[0].n_joints(), splines[0].n_spans());
    ls.coef.clear();
    ls.coef.resize(m * n * STRIDE, splat(0.0));
    ls.h.clear();
    ls.h.resize(m, splat(0.0));
    ls.t0.clear();
    ls.t0.resize(m, splat(0.0));
    for (lane, sp) in splines.iter().enumerate() {
        for span in 0..m {
            ls.h[span][lane] = sp.span_length(span);
            ls.t0[span][lane] = sp.times()[span];
            for j in 0..n {
                let c = sp.span_coefficients(span, j);
                let (vel, acc) = derivative_coefficients(c);
                let dst = &mut ls.coef[(span * n + j) * STRIDE..][..STRIDE];
                for (d, &v) in dst.iter_mut().zip(c.iter().chain(&vel).chain(&acc)) {
                    d[lane] = v;
                }
            }
        }
    }
    ls.bounds.clear();
    for span in 0..m {
        let h = ls.h[span];
        for j in 0..n {
            let c = &ls.coef[(span * n + j) * STRIDE..][..STRIDE];
            ls.bounds.extend([
                bernstein_bounds(&c[..N_COEF], h),
                bernstein_bounds(&c[N_COEF..N_COEF + 5], h),
                bernstein_bounds(&c[N_COEF + 5..], h),
            ]);
        }
    }
    for v in [&mut ls.q, &mut ls.qd, &mut ls.qdd, &mut ls.tau] {
        v.clear();
        v.resize(n, splat(0.0));
    }
    ls.max_abs.clear();
    ls.max_abs.resize(n, splat(f64::NEG_INFINITY));
    ls.t_at.clear();
    ls.t_at.resize(n, splat(0.0));
    ls.last_f.clear();
    ls.last_f.resize(n, [splat(0.0); 2]);
    ls.last_d2.clear();
    ls.last_d2.resize(n, splat(0.0));
    ls.peaks.clear();
    ls.peaks.resize(n * LANES, PeakChoice::default());
    ls.searches.resize_with(n * LANES, IntervalSearch::default);
    ls.searches.iter_mut().for_each(IntervalSearch::clear);
    let tol = sampling.tolerance;
    let mut last_t = [splat(0.0); 2];
    // Sample intervals per span and lane: TorqueSampling's K, or more where the joints sweep
    // fast (torque_bound::resolved_per_span, as torque_maxima_into).
    ls.k_span.clear();
    for span in 0..m {
        let k: [usize; LANES] = std::array::from_fn(|l| {
            let sweep: f64 = (0..n).map(|j| ls.bounds[(span * n + j) * 3 + 1][l]).sum();
            resolved_per_span(sampling.per_span, ls.h[span][l], sweep)
        });
        ls.k_span.push(k);
    }
    // Samples taken per lane (lanes with fewer samples in a span ride along, unused).
    let mut count = [0usize; LANES];
    for step in 0..=m {
        // Span `step` at `h · i / K_span`, then (step = m) the end point t_m.
        let (span, rounds) = if step < m {
            (step, ls.k_span[step].iter().copied().max().unwrap_or(0))
        } else {
            (m - 1, 1)
        };
        for i in 0..rounds {
            let active: [bool; LANES] =
                std::array::from_fn(|l| step == m || i < ls.k_span[step][l]);
            let s: Lanes = if step == m {
                ls.h[m - 1]
            } else {
                std::array::from_fn(|l| {
                    let k = ls.k_span[step][l];
                    if active[l] {
                        ls.h[span][l] * i as f64 / k as f64
                    } else {
                        0.0
                    }
                })
            };
            sample_step::<I>(span, s, active, &count, &mut last_t, tol, dynamics, ls);
            for l in 0..LANES {
                count[l] += usize::from(active[l]);
            }
        }
    }
    // The last interval, as TorqueScratch::finish_samples.
    for j in 0..n {
        #[allow(clippy::needless_range_loop)] // l indexes five lane arrays
        for l in 0..LANES {
            let d2 = ls.last_d2[j][l];
            let c = Candidate::new(
                [last_t[0][l], last_t[1][l]],
                [ls.last_f[j][0][l], ls.last_f[j][1][l]],
                interval_curvature(d2, d2),
            );
            ls.searches[j * LANES + l].offer(c, ls.max_abs[j][l] * (1.0 + tol));
        }
    }
    for (lane, o) in out.iter_mut().enumerate().take(LANES) {
        o.reset(n);
        for j in 0..n {
            o.max_abs[j] = ls.max_abs[j][lane];
            o.t_at[j] = ls.t_at[j][lane];
        }
    }
    refine_lanes(splines, sampling, dynamics, ls, out);
}

/// One sample of every active lane at local time `s` \[s\] of `span`: the torques, then as
/// `TorqueScratch::push_sample`, lane-wise: running maximum (strictly larger values replace
/// it), the triple ending here offered to the peak choice when it is a peak, and the interval
/// before the last sample offered to the error bound. `count[l]`: samples lane `l` took
/// before; inactive lanes are left as they were.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sample_step<I: PeakMask>(
    span: usize,
    s: Lanes,
    active: [bool; LANES],
    count: &[usize; LANES],
    last_t: &mut [Lanes; 2],
    tol: f64,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
) {
    let n = ls.q.len();
    for j in 0..n {
        let c = &ls.coef[(span * n + j) * STRIDE..][..STRIDE];
        // Horner from the highest coefficient.
        let horner = |a: &[Lanes]| {
            a[..a.len() - 1]
                .iter()
                .rev()
                .fold(a[a.len() - 1], |acc, k| fma(acc, s, *k))
        };
        ls.q[j] = horner(&c[..N_COEF]);
        ls.qd[j] = horner(&c[N_COEF..N_COEF + 5]);
        ls.qdd[j] = horner(&c[N_COEF + 5..]);
    }
    dynamics.torques(&ls.q, &ls.qd, &ls.qdd, &mut ls.tau);
    let t = add(ls.t0[span], s);
    let sel = |new: Lanes, old: Lanes| -> Lanes {
        std::array::from_fn(|l| if active[l] { new[l] } else { old[l] })
    };
    let mut ready = 0u32;
    for l in 0..LANES {
        ready |= u32::from(active[l] && count[l] >= 2) << l;
    }
    let r: [Lanes; 3] = {
        let w: [[f64; 3]; LANES] =
            std::array::from_fn(|l| difference_weights([last_t[0][l], last_t[1][l], t[l]]));
        std::array::from_fn(|i| std::array::from_fn(|l| w[l][i]))
    };
    let w = zip(last_t[1], last_t[0], |b, a| b - a);
    for j in 0..n {
        let fc = ls.tau[j];
        let ac = fc.map(f64::abs);
        let (mx, at) = (ls.max_abs[j], ls.t_at[j]);
        let up: [bool; LANES] = std::array::from_fn(|l| active[l] && ac[l] > mx[l]);
        ls.max_abs[j] = std::array::from_fn(|l| if up[l] { ac[l] } else { mx[l] });
        ls.t_at[j] = std::array::from_fn(|l| if up[l] { t[l] } else { at[l] });
        let [fa, fb] = ls.last_f[j];
        if ready != 0 {
            let (aa, ab) = (fa.map(f64::abs), fb.map(f64::abs));
            // SAFETY: `I` is the instruction set this copy of the function was compiled
            // for, detected at run time by sample_torques_lanes.
            let mut peaks = unsafe { I::peak_mask(&aa, &ab, &ac) } & ready;
            while peaks != 0 {
                let l = peaks.trailing_zeros() as usize;
                ls.peaks[j * LANES + l]
                    .offer([last_t[0][l], last_t[1][l], t[l]], [aa[l], ab[l], ac[l]]);
                peaks &= peaks - 1;
            }
            let d2: Lanes = std::array::from_fn(|l| {
                second_difference([r[0][l], r[1][l], r[2][l]], [fa[l], fb[l], fc[l]])
            });
            // The first interval has no sample before it: its left end takes d2 too.
            let left: Lanes = std::array::from_fn(|l| {
                if count[l] == 2 {
                    d2[l]
                } else {
                    ls.last_d2[j][l]
                }
            });
            let curv: Lanes = std::array::from_fn(|l| interval_curvature(left[l], d2[l]));
            let quick: Lanes = std::array::from_fn(|l| quick_bound(w[l], fa[l], fb[l], curv[l]));
            let mx = ls.max_abs[j];
            for l in 0..LANES {
                let threshold = mx[l] * (1.0 + tol);
                if ready >> l & 1 == 1
                    && quick[l] > threshold
                    && interval_bound(w[l], fa[l], fb[l], curv[l]) > threshold
                {
                    let c = Candidate::new([last_t[0][l], last_t[1][l]], [fa[l], fb[l]], curv[l]);
                    ls.searches[j * LANES + l].offer(c, threshold);
                }
            }
            ls.last_d2[j] = std::array::from_fn(|l| {
                if ready >> l & 1 == 1 {
                    d2[l]
                } else {
                    ls.last_d2[j][l]
                }
            });
        }
        ls.last_f[j] = [sel(fb, fa), sel(fc, fb)];
    }
    *last_t = [sel(last_t[1], last_t[0]), sel(t, last_t[1])];
}

/// The refinement of [`crate::trajectory::torque_maxima`] (same brackets, same steps) with one
/// lane Newton–Euler call per joint and step for all lanes, instead of one scalar call per
/// lane. A lane whose refinement of a joint has stopped rides along (its result unused).
#[inline(always)]
fn refine_lanes(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    let n = splines[0].n_joints();
    for joint in 0..n {
        let mut brackets: [Option<Bracket>; LANES] =
            std::array::from_fn(|l| ls.peaks[joint * LANES + l].bracket());
        for _ in 0..sampling.refine_steps {
            let xv: [Option<f64>; LANES] = std::array::from_fn(|l| brackets[l]?.vertex());
            if xv.iter().all(Option::is_none) {
                break;
            }
            torques_at_lanes(splines, &xv, dynamics, ls);
            for lane in 0..LANES {
                let (Some(t), Some(b)) = (xv[lane], brackets[lane].as_mut()) else {
                    brackets[lane] = None;
                    continue;
                };
                for j in 0..n {
                    out[lane].update(j, ls.tau[j][lane], t);
                }
                b.step(t, ls.tau[joint][lane].abs());
            }
        }
    }
    // The error bound, as in torque_maxima_into: each lane's search of each joint, one lane
    // Newton–Euler call per round for all the lanes still searching.
    let tol = sampling.tolerance;
    for joint in 0..n {
        let searches = &mut ls.searches[joint * LANES..(joint + 1) * LANES];
        searches
            .iter_mut()
            .for_each(|s| s.start(CPU_EVALUATION_BUDGET));
        let mut active = [true; LANES];
        loop {
            let xv: [Option<f64>; LANES] = std::array::from_fn(|l| {
                let s = &mut ls.searches[joint * LANES + l];
                let x = if active[l] {
                    s.next_point(out[l].max_abs[joint], tol)
                } else {
                    None
                };
                active[l] = x.is_some();
                x
            });
            if xv.iter().all(Option::is_none) {
                break;
            }
            torques_at_lanes(splines, &xv, dynamics, ls);
            for lane in 0..LANES {
                let Some(t) = xv[lane] else { continue };
                for j in 0..n {
                    out[lane].update(j, ls.tau[j][lane], t);
                }
                ls.searches[joint * LANES + lane].take(ls.tau[joint][lane]);
            }
        }
        for (lane, o) in out.iter_mut().enumerate().take(LANES) {
            let s = &ls.searches[joint * LANES + lane];
            if let Some((bound, t)) = s.unresolved(o.max_abs[joint], tol) {
                o.update(joint, bound, t);
            }
        }
    }
}

/// Torques (into `ls.tau`) of each lane's trajectory at its time `xv[lane]` \[s\]; a lane
/// with none evaluates its start (any valid point; its result is unused).
#[inline(always)]
fn torques_at_lanes(
    splines: [&QuinticBSpline; LANES],
    xv: &[Option<f64>; LANES],
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
) {
    let n = splines[0].n_joints();
    for (lane, sp) in splines.iter().enumerate() {
        let t = xv[lane].unwrap_or(sp.start_time());
        let span = sp.span_of(t);
        let s = t - sp.times()[span];
        for j in 0..n {
            let [p, v, a, _] = eval_poly(sp.span_coefficients(span, j), s);
            (ls.q[j][lane], ls.qd[j][lane], ls.qdd[j][lane]) = (p, v, a);
        }
    }
    dynamics.torques(&ls.q, &ls.qd, &ls.qdd, &mut ls.tau);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{RneWorkspace, rne};
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    fn sweep() -> usize {
        std::env::var("TRAJSWARM_SWEEP")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(2000)
    }

    #[test]
    fn sin_cos_matches_libm() {
        let mut rng = Pcg64::seed_from_u64(11);
        for _ in 0..sweep() {
            let x: Lanes = std::array::from_fn(|l| {
                let r: f64 = rng.random_range(-1.0..1.0);
                r * [1.0, 4.0, 10.0, 100.0, 1e3, 1e4, 1e5, 0.01][l]
            });
            let (s, c) = sin_cos_lanes(x);
            for l in 0..LANES {
                let (es, ec) = x[l].sin_cos();
                assert!(
                    (s[l] - es).abs() <= 4.5e-16,
                    "sin({}) {} vs {es}",
                    x[l],
                    s[l]
                );
                assert!(
                    (c[l] - ec).abs() <= 4.5e-16,
                    "cos({}) {} vs {ec}",
                    x[l],
                    c[l]
                );
            }
        }
        let (s, c) = sin_cos_lanes(splat(0.0));
        assert_eq!((s[0], c[0]), (0.0, 1.0));
    }

    /// Every implementation of the peak mask against `is_peak` lane by lane, on values with
    /// many ties (and NaN, which is never a peak).
    #[test]
    fn peak_masks_match_is_peak() {
        let mut rng = Pcg64::seed_from_u64(9);
        let values = [0.0, 1.0, 2.0, f64::NAN];
        for _ in 0..sweep() {
            let mut draw = || -> Lanes { std::array::from_fn(|_| values[rng.random_range(0..4)]) };
            let (fa, fb, fc) = (draw(), draw(), draw());
            let want = (0..LANES)
                .filter(|&l| is_peak(fa[l], fb[l], fc[l]))
                .fold(0u32, |bits, l| bits | 1 << l);
            // SAFETY: the portable version needs nothing.
            assert_eq!(unsafe { Portable::peak_mask(&fa, &fb, &fc) }, want);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (just detected).
                assert_eq!(unsafe { Avx2::peak_mask(&fa, &fb, &fc) }, want);
            }
        }
    }

    /// The lane recursion against `crate::robot::rne`, for the rigid body and with armature.
    #[test]
    fn lane_dynamics_match_robot_rne() {
        let mut rng = Pcg64::seed_from_u64(5);
        for armature in [false, true] {
            let mut model = RobotModel::puma560();
            model.include_motor_inertia = armature;
            let mut lanes = LaneDynamics::new(&model);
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
                lanes.torques(&q, &qd, &qdd, &mut tau);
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
