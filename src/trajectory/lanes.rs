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
//! The torques come from [`LaneDynamics`], the Newton–Euler recursion of
//! [`crate::robot::rne`] on lanes (in [`crate::robot`], with the lane arithmetic). The
//! refinement of the maxima ([`crate::trajectory::torque_maxima`]), the objectives and the
//! exact kinematic maxima run in lanes as well.

use super::basis::N_COEF;
use super::bspline::{LaneSplines, QuinticBSpline};
use super::fit::{BoundaryConditions, LaneFit};
use super::kinematic_maxima::{
    JointMaxima, KinematicMaxima, KinematicScratch, centred, kinematic_maxima_lanes,
};
use super::objectives::{Objectives, objectives_lanes};
use super::poly::{bernstein_bounds, derivative_coefficients, eval_poly};
use super::torque_bound::{
    CPU_EVALUATION_BUDGET, Candidate, IntervalSearch, difference_weights, interval_bound,
    interval_curvature, quick_bound, resolved_per_span, second_difference,
};
use super::torque_maxima::{Bracket, PeakChoice, TorqueSampling, is_peak};
use crate::robot::lanes::{add, fma, splat, zip};
use crate::robot::{DynamicsModel, LaneDynamics};
pub use crate::robot::{LANES, Lanes};

/// Lane coefficients per span and joint: `q` (6), `q̇` (5), `q̈` (4).
const STRIDE: usize = N_COEF + 5 + 4;

/// Scratch for the lane torque sampling (`sample_torques_lanes`): transposed span
/// coefficients and kinematic bounds, lane states, and the running torque maxima and peak
/// choices.
#[derive(Clone, Debug, Default)]
pub struct LaneScratch {
    /// `coef[(span·n + joint)·STRIDE + k][lane]`: the [`N_COEF`] coefficients of `q`, then
    /// those of `q̇` (5) and `q̈` (4), in the local time of the span.
    coef: Vec<Lanes>,
    /// `bounds[(span·n + joint)·3 + quantity][lane]`: the Bernstein bounds of `q - centre`,
    /// `q̇`, `q̈` ([`crate::trajectory::kinematic_maxima`]), for the kinematic maxima.
    bounds: Vec<Lanes>,
    /// The centre of each joint's angle range \[rad\] (the angle maxima are about it).
    centre: Vec<f64>,
    /// Span lengths \[s\] and via times `t_0..=t_m` \[s\].
    h: Vec<Lanes>,
    times: Vec<Lanes>,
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

/// Samples the torques of `LANES` trajectories (same joint and span counts) at the layout of
/// `sampling` and refines them, into each lane's maxima `out` (reset first): what
/// [`crate::trajectory::torque_maxima_into`] does for one (same samples, same peak choice,
/// same steps). Uses AVX-512 or AVX2 code when the CPU has it (same results). The angle
/// maxima of [`objectives_and_maxima_of_lanes`] after it are taken about `angle_centre`
/// \[rad\], one per joint (as [`crate::trajectory::kinematic_maxima_into`]'s `centre`).
pub fn sample_torques_lanes(
    splines: [&QuinticBSpline; LANES],
    angle_centre: &[f64],
    sampling: TorqueSampling,
    model: &DynamicsModel,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    ls.centre.clear();
    ls.centre.extend_from_slice(angle_centre);
    match SimdPath::current() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `current` returns only a path the CPU supports (AVX-512F and FMA).
        SimdPath::Avx512 => unsafe { sample_avx512(splines, sampling, model, dynamics, ls, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above (AVX2 and FMA).
        SimdPath::Avx2 => unsafe { sample_avx2(splines, sampling, model, dynamics, ls, out) },
        _ => sample_generic::<Portable>(splines, sampling, model, dynamics, ls, out),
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

/// The objectives and the exact kinematic maxima of the first `objectives.len()` (at most
/// [`LANES`], as many as `kinematic.len()`) trajectories of the last [`sample_torques_lanes`]
/// with `ls`, with the scratch `ws`: what [`crate::trajectory::objectives_into`] and
/// [`crate::trajectory::kinematic_maxima_into`] give for each, bit for bit, in the AVX-512 or
/// AVX2 code when the CPU has it (same results).
pub fn objectives_and_maxima_of_lanes(
    n: usize,
    ls: &LaneScratch,
    ws: &mut KinematicScratch,
    objectives: &mut [Objectives],
    kinematic: &mut [KinematicMaxima],
) {
    type Out<'a> = (&'a mut [Objectives], &'a mut [KinematicMaxima]);
    #[inline(always)]
    fn run(n: usize, ls: &LaneScratch, ws: &mut KinematicScratch, (obj, kin): Out) {
        let splines = LaneSplines {
            n,
            times: &ls.times,
            coef: &ls.coef,
            stride: STRIDE,
        };
        objectives_lanes(&splines, obj);
        let bounds = |span: usize, j: usize, l: usize| -> [f64; 3] {
            let b = &ls.bounds[(span * n + j) * 3..][..3];
            [b[0][l], b[1][l], b[2][l]]
        };
        kinematic_maxima_lanes(&splines, &ls.centre, bounds, ws, kin);
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn avx512(n: usize, ls: &LaneScratch, ws: &mut KinematicScratch, out: Out) {
        run(n, ls, ws, out)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn avx2(n: usize, ls: &LaneScratch, ws: &mut KinematicScratch, out: Out) {
        run(n, ls, ws, out)
    }
    assert_eq!(objectives.len(), kinematic.len());
    let out = (objectives, kinematic);
    match SimdPath::current() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `current` returns only a path the CPU supports (AVX-512F and FMA).
        SimdPath::Avx512 => unsafe { avx512(n, ls, ws, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above (AVX2 and FMA).
        SimdPath::Avx2 => unsafe { avx2(n, ls, ws, out) },
        _ => run(n, ls, ws, out),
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
    model: &DynamicsModel,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    sample_generic::<Avx2>(splines, sampling, model, dynamics, ls, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn sample_avx2(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    model: &DynamicsModel,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    sample_generic::<Avx2>(splines, sampling, model, dynamics, ls, out)
}

/// The lane operations the compiler does not vectorise by itself (it splits the comparisons
/// and the packing of their results into scalar pieces), per instruction set: lane masks as
/// bits, bit `l` for lane `l`.
trait LaneMasks {
    /// Bit `l` set where lane `l` of three consecutive samples is a sampled peak
    /// ([`is_peak`]`(fa[l], fb[l], fc[l])`).
    ///
    /// # Safety
    /// The CPU must have the instruction set of the implementation.
    unsafe fn peak_mask(fa: &Lanes, fb: &Lanes, fc: &Lanes) -> u32;

    /// Bit `l` set where `a[l] > b[l]` (false where either is NaN).
    ///
    /// # Safety
    /// As [`LaneMasks::peak_mask`].
    unsafe fn gt_mask(a: &Lanes, b: &Lanes) -> u32;
}

/// Any CPU: one lane at a time.
struct Portable;

impl LaneMasks for Portable {
    #[inline(always)]
    unsafe fn peak_mask(fa: &Lanes, fb: &Lanes, fc: &Lanes) -> u32 {
        let mut bits = 0;
        for l in 0..LANES {
            bits |= u32::from(is_peak(fa[l], fb[l], fc[l])) << l;
        }
        bits
    }

    #[inline(always)]
    unsafe fn gt_mask(a: &Lanes, b: &Lanes) -> u32 {
        let mut bits = 0;
        for l in 0..LANES {
            bits |= u32::from(a[l] > b[l]) << l;
        }
        bits
    }
}

/// AVX2 (and the AVX-512 build, which implies it): each condition compared for 4 lanes at
/// once, the results packed by `movemask`.
#[cfg(target_arch = "x86_64")]
struct Avx2;

#[cfg(target_arch = "x86_64")]
impl LaneMasks for Avx2 {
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

    #[inline(always)]
    unsafe fn gt_mask(a: &Lanes, b: &Lanes) -> u32 {
        use std::arch::x86_64::*;
        let mut bits = 0;
        for o in [0, 4] {
            // SAFETY: as in peak_mask.
            unsafe {
                let (x, y) = (
                    _mm256_loadu_pd(a[o..].as_ptr()),
                    _mm256_loadu_pd(b[o..].as_ptr()),
                );
                bits |= (_mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(x, y)) as u32) << o;
            }
        }
        bits
    }
}

/// Every lane's bit of a [`LaneMasks`] mask.
const ALL_LANES: u32 = (1 << LANES) - 1;

#[inline(always)]
fn sample_generic<I: LaneMasks>(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    model: &DynamicsModel,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
    out: &mut [JointMaxima],
) {
    let (n, m) = (splines[0].n_joints(), splines[0].n_spans());
    ls.coef.clear();
    ls.coef.resize(m * n * STRIDE, splat(0.0));
    ls.h.clear();
    ls.h.resize(m, splat(0.0));
    ls.times.clear();
    ls.times.resize(m + 1, splat(0.0));
    for (lane, sp) in splines.iter().enumerate() {
        for (t, &tk) in ls.times.iter_mut().zip(sp.times()) {
            t[lane] = tk;
        }
        for span in 0..m {
            ls.h[span][lane] = sp.span_length(span);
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
            let q: [Lanes; N_COEF] = centred(std::array::from_fn(|k| c[k]), splat(ls.centre[j]));
            ls.bounds.extend([
                bernstein_bounds(&q, h),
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
    // Samples taken per lane (lanes with fewer samples in a span ride along, unused), as
    // f64 (exact) for vector compares.
    let mut count: Lanes = splat(0.0);
    for step in 0..=m {
        // Span `step` at `h · i / K_span`, then (step = m) the end point t_m: one round with
        // K = 1 and i = 0 at s = h.
        let (span, k) = if step < m {
            (step, ls.k_span[step])
        } else {
            (m - 1, [1; LANES])
        };
        let rounds = k.iter().copied().max().unwrap_or(0);
        let kf: Lanes = k.map(|k| k as f64);
        let h = ls.h[span];
        for i in 0..rounds {
            let fi = i as f64;
            // SAFETY: `I` is the instruction set this copy of the function was compiled
            // for, detected at run time by sample_torques_lanes.
            let active = unsafe { I::gt_mask(&kf, &splat(fi)) };
            let s: Lanes = if step == m {
                h
            } else {
                std::array::from_fn(|l| if fi < kf[l] { h[l] * fi / kf[l] } else { 0.0 })
            };
            let at = SampleAt {
                span,
                s,
                i: fi,
                k: kf,
                count,
            };
            // Every lane samples and has two samples before: no masks (most samples).
            if active == ALL_LANES && count.iter().all(|&c| c >= 3.0) {
                sample_step::<I, true>(&at, &mut last_t, tol, model, dynamics, ls);
            } else {
                sample_step::<I, false>(&at, &mut last_t, tol, model, dynamics, ls);
            }
            count = std::array::from_fn(|l| if fi < kf[l] { count[l] + 1.0 } else { count[l] });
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
    refine_lanes(splines, sampling, model, dynamics, ls, out);
}

/// Where the lanes sample: local time `s` \[s\] of `span`, sample `i` of each lane's `k`
/// in the span (as f64; a lane samples where `i < k`), after `count` samples (as f64).
struct SampleAt {
    span: usize,
    s: Lanes,
    i: f64,
    k: Lanes,
    count: Lanes,
}

/// One sample of every active lane at `at`: the torques, then as
/// `TorqueScratch::push_sample`, lane-wise: running maximum (strictly larger values replace
/// it), the triple ending here offered to the peak choice when it is a peak, and the interval
/// before the last sample offered to the error bound; inactive lanes are left as they were.
/// `FULL`: every lane is active and took at least three samples before (no masks).
#[inline(always)]
fn sample_step<I: LaneMasks, const FULL: bool>(
    at: &SampleAt,
    last_t: &mut [Lanes; 2],
    tol: f64,
    model: &DynamicsModel,
    dynamics: &mut LaneDynamics,
    ls: &mut LaneScratch,
) {
    let (span, s) = (at.span, at.s);
    let n = ls.q.len();
    // Every per-joint array sliced to n once: the joint loops below carry no bounds checks.
    let coef = &ls.coef[span * n * STRIDE..][..n * STRIDE];
    let (q, qd, qdd) = (&mut ls.q[..n], &mut ls.qd[..n], &mut ls.qdd[..n]);
    for (j, c) in coef.chunks_exact(STRIDE).enumerate() {
        // Horner from the highest coefficient.
        let horner = |a: &[Lanes]| {
            a[..a.len() - 1]
                .iter()
                .rev()
                .fold(a[a.len() - 1], |acc, k| fma(acc, s, *k))
        };
        q[j] = horner(&c[..N_COEF]);
        qd[j] = horner(&c[N_COEF..N_COEF + 5]);
        qdd[j] = horner(&c[N_COEF + 5..]);
    }
    dynamics.torques(model, &ls.q, &ls.qd, &ls.qdd, &mut ls.tau);
    let t = add(ls.times[span], s);
    // Lane conditions as compares of f64 lanes (vector compares and selects).
    let on = |l: usize| FULL || at.i < at.k[l];
    let sel = |new: Lanes, old: Lanes| -> Lanes {
        if FULL {
            new
        } else {
            std::array::from_fn(|l| if on(l) { new[l] } else { old[l] })
        }
    };
    let ready = if FULL {
        ALL_LANES
    } else {
        let mut bits = 0;
        for l in 0..LANES {
            bits |= u32::from(on(l) && at.count[l] >= 2.0) << l;
        }
        bits
    };
    let [t0, t1] = *last_t;
    let r: [Lanes; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|l| difference_weights([t0[l], t1[l], t[l]])[i])
    });
    let w = zip(t1, t0, |b, a| b - a);
    let (tau, max_abs, t_at) = (&ls.tau[..n], &mut ls.max_abs[..n], &mut ls.t_at[..n]);
    let (last_f, d2_before) = (&mut ls.last_f[..n], &mut ls.last_d2[..n]);
    let (peaks_all, searches_all) = (&mut ls.peaks[..n * LANES], &mut ls.searches[..n * LANES]);
    for j in 0..n {
        let fc = tau[j];
        let ac = fc.map(f64::abs);
        let (mx, at_max) = (max_abs[j], t_at[j]);
        max_abs[j] = std::array::from_fn(|l| if on(l) && ac[l] > mx[l] { ac[l] } else { mx[l] });
        t_at[j] = std::array::from_fn(|l| {
            if on(l) && ac[l] > mx[l] {
                t[l]
            } else {
                at_max[l]
            }
        });
        let [fa, fb] = last_f[j];
        if ready != 0 {
            let (aa, ab) = (fa.map(f64::abs), fb.map(f64::abs));
            // SAFETY: `I` is the instruction set this copy of the function was compiled
            // for, detected at run time by sample_torques_lanes.
            let mut peaks = unsafe { I::peak_mask(&aa, &ab, &ac) } & ready;
            while peaks != 0 {
                let l = peaks.trailing_zeros() as usize;
                peaks_all[j * LANES + l].offer([t0[l], t1[l], t[l]], [aa[l], ab[l], ac[l]]);
                peaks &= peaks - 1;
            }
            let d2: Lanes = std::array::from_fn(|l| {
                second_difference([r[0][l], r[1][l], r[2][l]], [fa[l], fb[l], fc[l]])
            });
            let last_d2 = d2_before[j];
            // The first interval has no sample before it: its left end takes d2 too.
            let left: Lanes = if FULL {
                last_d2
            } else {
                std::array::from_fn(|l| {
                    if at.count[l] == 2.0 {
                        d2[l]
                    } else {
                        last_d2[l]
                    }
                })
            };
            let curv: Lanes = std::array::from_fn(|l| interval_curvature(left[l], d2[l]));
            let quick: Lanes = std::array::from_fn(|l| quick_bound(w[l], fa[l], fb[l], curv[l]));
            let threshold = max_abs[j].map(|x| x * (1.0 + tol));
            // SAFETY: as above.
            let mut above = unsafe { I::gt_mask(&quick, &threshold) } & ready;
            while above != 0 {
                let l = above.trailing_zeros() as usize;
                if interval_bound(w[l], fa[l], fb[l], curv[l]) > threshold[l] {
                    let c = Candidate::new([t0[l], t1[l]], [fa[l], fb[l]], curv[l]);
                    searches_all[j * LANES + l].offer(c, threshold[l]);
                }
                above &= above - 1;
            }
            d2_before[j] = if FULL {
                d2
            } else {
                std::array::from_fn(|l| {
                    if ready >> l & 1 == 1 {
                        d2[l]
                    } else {
                        last_d2[l]
                    }
                })
            };
        }
        last_f[j] = [sel(fb, fa), sel(fc, fb)];
    }
    *last_t = [sel(t1, t0), sel(t, t1)];
}

/// The refinement of [`crate::trajectory::torque_maxima`] (same brackets, same steps) with one
/// lane Newton–Euler call per joint and step for all lanes, instead of one scalar call per
/// lane, and the spline evaluated for all lanes at once (each at its own time and span, the
/// values of [`crate::trajectory::eval_poly`]). A lane whose refinement of a joint has stopped rides along (its result unused).
#[inline(always)]
fn refine_lanes(
    splines: [&QuinticBSpline; LANES],
    sampling: TorqueSampling,
    model: &DynamicsModel,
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
            torques_at_lanes(splines, &xv, model, dynamics, ls);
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
            torques_at_lanes(splines, &xv, model, dynamics, ls);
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
    model: &DynamicsModel,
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
    dynamics.torques(model, &ls.q, &ls.qd, &ls.qdd, &mut ls.tau);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::lanes::sweep;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// Every implementation of the lane masks against the scalar comparisons lane by lane
    /// (`is_peak`, `>`), on values with many ties (and NaN, which is never a peak and never
    /// compares greater).
    #[test]
    fn lane_masks_match_the_scalar_comparisons() {
        let mut rng = Pcg64::seed_from_u64(9);
        let values = [0.0, 1.0, 2.0, f64::NAN];
        for _ in 0..sweep() {
            let mut draw = || -> Lanes { std::array::from_fn(|_| values[rng.random_range(0..4)]) };
            let (fa, fb, fc) = (draw(), draw(), draw());
            let bits =
                |f: &dyn Fn(usize) -> bool| (0..LANES).fold(0u32, |b, l| b | u32::from(f(l)) << l);
            let peaks = bits(&|l| is_peak(fa[l], fb[l], fc[l]));
            let greater = bits(&|l| fa[l] > fb[l]);
            // SAFETY: the portable version needs nothing.
            unsafe {
                assert_eq!(Portable::peak_mask(&fa, &fb, &fc), peaks);
                assert_eq!(Portable::gt_mask(&fa, &fb), greater);
            }
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (just detected).
                unsafe {
                    assert_eq!(Avx2::peak_mask(&fa, &fb, &fc), peaks);
                    assert_eq!(Avx2::gt_mask(&fa, &fb), greater);
                }
            }
        }
    }
}
