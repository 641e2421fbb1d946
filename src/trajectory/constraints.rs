//! Constraint maxima (paper eq. 48): per joint, the maximum over `[t_0, t_m]` of `|q|`, `|q̇|`,
//! `|q̈|` and `|τ|`, and where it occurs. Eq. 48 states each limit as a pair
//! `x_min <= x(t) <= x_max`; with symmetric limits (Table 2) the pair is `max |x| <= limit`.
//!
//! ## Kinematic maxima: exact
//!
//! On each span the joint angle is a quintic in the local time, so the maxima are found from the
//! polynomial's critical points, by isolating roots through the chain of derivatives:
//! the jerk `q⃛` is a quadratic (closed-form roots); they split the span into intervals where
//! `q̈` is monotone, each holding at most one root of `q̈`, found by safeguarded Newton
//! (bisection fallback) to machine precision; those split the span into intervals where `q̇` is
//! monotone, giving the roots of `q̇` the same way. The candidates (span ends and all the roots of
//! the derivatives) include every local extremum, so the maxima are the continuous ones up to
//! rounding; a root found to `δ` changes the value only by `O(δ²)` (the derivative vanishes
//! there). A derivative within rounding of zero at an interval end (the rest conditions at the
//! trajectory ends) counts as a root there, without a search of the noise's sign change. Spans
//! whose Bernstein bound shows that a quantity cannot exceed its maximum so far skip that
//! search (same result, most spans skip most of it).
//!
//! ## Torque maxima: sampled and refined
//!
//! Torques come from Newton–Euler at samples laid out per span ([`TorqueSampling`]): `K` samples
//! per span at `s = h_j · i / K`, `i = 0..K`, plus the end point `t_m`. For each joint, every
//! local maximum of the sampled `|τ_j|` is scored by the vertex of the parabola through it and
//! its two neighbours, and the best-scoring one is refined by `refine_steps` steps of
//! successive parabolic interpolation on the true `|τ_j(t)|` (one Newton–Euler call each; every
//! such call also updates the other joints' maxima).
//!
//! **Error bound.** Every reported value is a true `|τ_j(t)|` at some `t`, so the result never
//! exceeds the continuous maximum `M`. From the samples alone, `M - M_sampled <= (Δ/2)² ·
//! max|τ̈_j| / 2`, `Δ` the largest sample spacing (the peak lies within `Δ/2` of a sample).
//! Each parabolic step shrinks the distance `δ` to the peak superlinearly (`δ' ≈ C δ²`-like with
//! `C ~ |τ⃛ / τ̈|`), and the value error is `|τ̈| δ² / 2`. On the reference cases with the
//! default density (≈ 200 samples, 2 steps) the refined maxima agree with the reference
//! continuous maxima to better than 1e-6 relative (tests/trajectory_reference.rs checks 1e-4);
//! unrefined samples at this density are off by up to ~1e-3. The only way to miss by more is a
//! second peak whose parabolic score is lower but whose true value is higher, i.e. two peaks
//! whose values differ by less than the score error (`O(Δ³ |τ⃛|)`), which bounds the miss too.

use super::bspline::{N_COEF, QuinticBSpline, eval_poly};

/// Per joint: the maximum of `|x_j(t)|` over the trajectory and a time where it occurs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointMaxima {
    /// `max_t |x_j(t)|` per joint (unit of the quantity).
    pub max_abs: Vec<f64>,
    /// Time of the maximum per joint \[s\].
    pub t_at: Vec<f64>,
}

impl JointMaxima {
    /// Resets to `n` joints with maxima `-inf` (no allocation if the capacity suffices).
    pub fn reset(&mut self, n: usize) {
        self.max_abs.clear();
        self.max_abs.resize(n, f64::NEG_INFINITY);
        self.t_at.clear();
        self.t_at.resize(n, 0.0);
    }

    #[inline]
    pub(crate) fn update(&mut self, j: usize, value: f64, t: f64) {
        let v = value.abs();
        if v > self.max_abs[j] {
            self.max_abs[j] = v;
            self.t_at[j] = t;
        }
    }
}

/// Maxima of `|q|` \[rad\], `|q̇|` [rad/s] and `|q̈|` [rad/s²] per joint.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KinematicMaxima {
    /// Joint angle maxima \[rad\].
    pub angle: JointMaxima,
    /// Joint velocity maxima [rad/s].
    pub velocity: JointMaxima,
    /// Joint acceleration maxima [rad/s²].
    pub acceleration: JointMaxima,
}

/// Roots of `a s² + b s + c` inside `(0, h)`, ascending; returns the count.
fn quadratic_roots_in(a: f64, b: f64, c: f64, h: f64, out: &mut [f64; 2]) -> usize {
    let mut n = 0;
    let mut push = |r: f64| {
        if r > 0.0 && r < h {
            out[n] = r;
            n += 1;
        }
    };
    if a == 0.0 {
        if b != 0.0 {
            push(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            // Numerically stable form (no cancellation).
            let q = -0.5 * (b + b.signum() * disc.sqrt());
            if q != 0.0 {
                let (r1, r2) = (q / a, c / q);
                let (lo, hi) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
                push(lo);
                if hi != lo {
                    push(hi);
                }
            } else {
                push(0.0); // b = c = 0: double root at 0, never inside (0, h)
            }
        }
    }
    n
}

/// A root of `f` in `[a, b]` where `f(a)` and `f(b)` have opposite signs; `f` returns the value
/// and the derivative. Newton steps, with bisection whenever a step leaves the bracket.
/// Stops when a step is below `1e-10` of the bracket: at a root of the derivative the value
/// of the quantity itself is then exact to `~1e-20` relative.
fn bracketed_root(f: impl Fn(f64) -> (f64, f64), mut a: f64, mut b: f64, fa: f64, fb: f64) -> f64 {
    let tol = 1e-10 * (b - a);
    // Start from the secant (regula falsi) point.
    let mut x = a - fa * (b - a) / (fb - fa);
    if !(x > a && x < b) {
        x = 0.5 * (a + b);
    }
    for _ in 0..100 {
        let (fx, dfx) = f(x);
        if fx == 0.0 {
            return x;
        }
        if (fx > 0.0) == (fa > 0.0) {
            a = x;
        } else {
            b = x;
        }
        let newton = x - fx / dfx;
        let next = if newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if (next - x).abs() <= tol || b - a <= tol {
            return next;
        }
        x = next;
    }
    x
}

/// Roots of `f` (value, derivative) in `[0, h]`, where `f` is monotone between consecutive
/// `breaks` (ascending, from `0` to `h`); appended to `out[count..]`, returns the new count.
///
/// A break where `|f| <= zero` (the rounding level of `f`, see [`rounding_level`]) is taken
/// as the root of both intervals it bounds, without a search: `f` is monotone there, so a root
/// of `f` within them lies where `|f|` stays below `zero`, and the quantity whose derivative
/// `f` is differs there from its value at the break by at most `zero · h`, below rounding.
/// (Such breaks are the rest conditions `q̇ = q̈ = 0` at the trajectory ends, where the fitted
/// `f` is rounding noise of either sign: searching its spurious sign change near a multiple
/// root took ~30 Newton or bisection steps.)
fn monotone_roots<const N: usize>(
    f: impl Fn(f64) -> (f64, f64) + Copy,
    breaks: &[f64],
    zero: f64,
    out: &mut [f64; N],
) -> usize {
    let mut n = 0;
    let mut fa = f(breaks[0]).0;
    for w in breaks.windows(2) {
        let fb = f(w[1]).0;
        if n < N {
            if fa.abs() <= zero {
                out[n] = w[0];
                n += 1;
            } else if (fa > 0.0) != (fb > 0.0) && fb.abs() > zero {
                out[n] = bracketed_root(f, w[0], w[1], fa, fb);
                n += 1;
            }
        }
        fa = fb;
    }
    if n < N && fa.abs() <= zero {
        out[n] = breaks[breaks.len() - 1];
        n += 1;
    }
    n
}

/// Rounding level of `p(s) = Σ_k a_k s^k` on `[0, h]`: `16 ε Σ_k |a_k| h^k`, above the
/// rounding error of a Horner value and the noise of fitted coefficients that vanish exactly.
fn rounding_level(a: &[f64], h: f64) -> f64 {
    16.0 * f64::EPSILON * a.iter().rev().fold(0.0, |acc, v| acc * h + v.abs())
}

/// Bounds on `|p_l(s)|` over `s ∈ [0, h_l]` for `L` polynomials at once,
/// `p_l(s) = Σ_k a[k][l] s^k` (degree `a.len() - 1 <= 5`): the largest Bernstein coefficient on
/// `[0, h_l]` (the polynomial lies in their convex hull), plus `1e-12 Σ_k |a_k| h^k`, far above
/// the rounding of either the bound or a Horner value. Each lane's operations are the same
/// whatever `L`: `L = 1` for one trajectory, `L = LANES` for the lane path
/// ([`crate::trajectory::lanes`]), which gets the same bounds bit for bit.
#[inline(always)]
pub(crate) fn bernstein_bounds<const L: usize>(a: &[[f64; L]], h: [f64; L]) -> [f64; L] {
    const BINOM: [[f64; N_COEF]; N_COEF] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
        [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
    ];
    let d = a.len() - 1;
    let mut w = [[0.0; L]; N_COEF];
    let (mut hk, mut abs_sum) = ([1.0; L], [0.0; L]);
    for (k, ak) in a.iter().enumerate() {
        for l in 0..L {
            let t = ak[l] * hk[l];
            abs_sum[l] += t.abs();
            w[k][l] = t / BINOM[d][k];
            hk[l] *= h[l];
        }
    }
    // b_i = Σ_k C(i, k) w_k, by repeated neighbour sums.
    for j in 0..d {
        for i in (j + 1..=d).rev() {
            let (lo, hi) = w.split_at_mut(i);
            for (x, y) in hi[0].iter_mut().zip(&lo[i - 1]) {
                *x += y;
            }
        }
    }
    let mut bound = [0.0f64; L];
    for wk in &w[..=d] {
        for (b, x) in bound.iter_mut().zip(wk) {
            *b = b.max(x.abs());
        }
    }
    for (b, s) in bound.iter_mut().zip(abs_sum) {
        *b += 1e-12 * s;
    }
    bound
}

/// Coefficients of `q̇` and `q̈` in the span's local time from those of `q` (`c_k`, see
/// [`QuinticBSpline::span_coefficients`]): `k c_k` and `k (k - 1) c_k`.
pub(crate) fn derivative_coefficients(c: &[f64; N_COEF]) -> ([f64; 5], [f64; 4]) {
    (
        [c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 5.0 * c[5]],
        [2.0 * c[2], 6.0 * c[3], 12.0 * c[4], 20.0 * c[5]],
    )
}

/// [`bernstein_bounds`] of `q`, `q̇` and `q̈` of joint `j` on `span`.
pub(crate) fn span_bounds(spline: &QuinticBSpline, span: usize, j: usize) -> [f64; 3] {
    let c = spline.span_coefficients(span, j);
    let h = [spline.span_length(span)];
    let (vel, acc) = derivative_coefficients(c);
    [
        bernstein_bounds(&c.map(|x| [x]), h)[0],
        bernstein_bounds(&vel.map(|x| [x]), h)[0],
        bernstein_bounds(&acc.map(|x| [x]), h)[0],
    ]
}

/// Exact maxima of `|q|`, `|q̇|`, `|q̈|` of every joint of `spline` into `out`.
///
/// The span ends are taken first; then, per joint, the span with the largest Bernstein bound
/// (`bernstein_bounds`) of each quantity, then the others. Root isolation is skipped for a
/// quantity in a span whose bound does not exceed the maximum found so far: no candidate
/// there could raise it (maxima are replaced only by strictly larger values), so the result
/// is the one the full search gives.
pub fn kinematic_maxima_into(spline: &QuinticBSpline, out: &mut KinematicMaxima) {
    kinematic_maxima_with(spline, |span, j| span_bounds(spline, span, j), out);
}

/// [`kinematic_maxima_into`] with the span bounds `bounds(span, joint)` (of `q`, `q̇`, `q̈`)
/// given, e.g. computed for several trajectories at once by the lane path. They must be the
/// bounds of [`bernstein_bounds`] (any valid upper bounds give the same maxima).
pub(crate) fn kinematic_maxima_with(
    spline: &QuinticBSpline,
    bounds: impl Fn(usize, usize) -> [f64; 3],
    out: &mut KinematicMaxima,
) {
    let n = spline.n_joints();
    out.angle.reset(n);
    out.velocity.reset(n);
    out.acceleration.reset(n);
    let m = spline.n_spans();
    let times = spline.times();
    for (span, &t0) in times[..m].iter().enumerate() {
        let h = spline.span_length(span);
        for j in 0..n {
            let c = spline.span_coefficients(span, j);
            for s in [0.0, h] {
                out.update_all(j, eval_poly(c, s), t0 + s);
            }
        }
    }
    for j in 0..n {
        // The likeliest span of each quantity's maximum first.
        let mut first = [(0usize, f64::NEG_INFINITY); 3];
        for span in 0..m {
            for (f, b) in first.iter_mut().zip(bounds(span, j)) {
                if b > f.1 {
                    *f = (span, b);
                }
            }
        }
        let order = first.iter().map(|f| f.0).chain(0..m);
        for (i, span) in order.enumerate() {
            if first[..i.min(3)].iter().any(|f| f.0 == span) {
                continue; // already searched
            }
            let [ba, bv, bacc] = bounds(span, j);
            let need = [
                ba > out.angle.max_abs[j],
                bv > out.velocity.max_abs[j],
                bacc > out.acceleration.max_abs[j],
            ];
            if need.contains(&true) {
                span_extrema(spline, span, j, need[0], need[0] || need[1], out);
            }
        }
    }
}

/// Root isolation on one span of joint `j` (see the module docs): the roots of `q⃛`, then of
/// `q̈` when `roots2` (or `roots1`), then of `q̇` when `roots1`; every root found is a
/// candidate for all three maxima.
fn span_extrema(
    spline: &QuinticBSpline,
    span: usize,
    j: usize,
    roots1: bool,
    roots2: bool,
    out: &mut KinematicMaxima,
) {
    let t0 = spline.times()[span];
    let h = spline.span_length(span);
    let c: &[f64; N_COEF] = spline.span_coefficients(span, j);
    let at = |s: f64| eval_poly(c, s);
    let (vel, acc) = derivative_coefficients(c);
    // Critical points of q̈: roots of q⃛ (quadratic).
    let mut r3 = [0.0; 2];
    let n3 = quadratic_roots_in(60.0 * c[5], 24.0 * c[4], 6.0 * c[3], h, &mut r3);
    let mut breaks = [0.0; 6];
    let mut r2 = [0.0; 3];
    let mut n2 = 0;
    if roots2 || roots1 {
        // Roots of q̈, isolated by the roots of q⃛.
        breaks[1..=n3].copy_from_slice(&r3[..n3]);
        breaks[n3 + 1] = h;
        n2 = monotone_roots(
            |s| {
                let d = at(s);
                (d[2], d[3])
            },
            &breaks[..n3 + 2],
            rounding_level(&acc, h),
            &mut r2,
        );
    }
    let mut r1 = [0.0; 4];
    let mut n1 = 0;
    if roots1 {
        // Roots of q̇, isolated by the roots of q̈.
        breaks[1..=n2].copy_from_slice(&r2[..n2]);
        breaks[n2 + 1] = h;
        n1 = monotone_roots(
            |s| {
                let d = at(s);
                (d[1], d[2])
            },
            &breaks[..n2 + 2],
            rounding_level(&vel, h),
            &mut r1,
        );
    }
    // Candidates: the roots of all derivatives (a superset of the critical points of each
    // quantity, so a near-tangent root missed by rounding still leaves its neighbourhood
    // represented); the span ends were taken already.
    for &s in r3[..n3].iter().chain(&r2[..n2]).chain(&r1[..n1]) {
        out.update_all(j, at(s), t0 + s);
    }
}

impl KinematicMaxima {
    /// Offers `d = [q, q̇, q̈, _]` at time `t` \[s\] to joint `j`'s three maxima.
    #[inline]
    fn update_all(&mut self, j: usize, d: [f64; 4], t: f64) {
        self.angle.update(j, d[0], t);
        self.velocity.update(j, d[1], t);
        self.acceleration.update(j, d[2], t);
    }
}

/// Where the torques are sampled: `per_span` samples in each span at `s = h_j · i / per_span`,
/// `i = 0..per_span`, then the end point `t_m` (span `m-1`, `s = h_{m-1}`): `m · per_span + 1`
/// samples, span-major. This layout (the same sample index of the same span for every
/// trajectory) is what a GPU or SIMD backend mirrors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TorqueSampling {
    /// Samples per span (`K >= 1`).
    pub per_span: usize,
    /// Parabolic refinement steps per joint (0 = sampled maximum only).
    pub refine_steps: usize,
}

impl TorqueSampling {
    /// `K = ceil(total / m)` samples per span for about `total` samples over `m` spans, with
    /// the default 2 refinement steps.
    pub fn from_total(total: usize, m: usize) -> Self {
        Self {
            per_span: total.div_ceil(m.max(1)).max(1),
            refine_steps: 2,
        }
    }

    /// Number of samples for `m` spans: `m · per_span + 1`.
    pub fn n_samples(&self, m: usize) -> usize {
        m * self.per_span + 1
    }

    /// Span index and local time \[s\] of sample `k` on `spline`.
    #[inline]
    pub fn sample_point(&self, spline: &QuinticBSpline, k: usize) -> (usize, f64) {
        let m = spline.n_spans();
        if k >= m * self.per_span {
            (m - 1, spline.span_length(m - 1))
        } else {
            let (span, i) = (k / self.per_span, k % self.per_span);
            (
                span,
                spline.span_length(span) * i as f64 / self.per_span as f64,
            )
        }
    }
}

/// Scratch memory for [`torque_maxima_into`], sized for `n` joints: the state of one sample and
/// the running choice of each joint's peak to refine (the samples themselves are not kept).
#[derive(Clone, Debug, Default)]
pub struct TorqueScratch {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    /// Times \[s\] of the last two samples, oldest first.
    last_t: [f64; 2],
    /// `|τ_j|` [N·m] of the last two samples per joint, oldest first.
    last_abs: Vec<[f64; 2]>,
    /// Samples taken since [`TorqueScratch::begin`].
    count: usize,
    /// Per joint: the best-scoring sampled peak so far.
    peaks: Vec<PeakChoice>,
}

impl TorqueScratch {
    /// Starts a new trajectory: no samples, maxima reset to `n` joints.
    fn begin(&mut self, n: usize, out: &mut JointMaxima) {
        out.reset(n);
        self.count = 0;
        self.last_abs.clear();
        self.last_abs.resize(n, [0.0; 2]);
        self.peaks.clear();
        self.peaks.resize(n, PeakChoice::default());
    }

    /// Takes the torques (in `self.tau`, [N·m]) of the sample at time `t` [s]: updates `out`
    /// and, once three samples are known, offers each joint's last triple to its peak choice.
    fn push_sample(&mut self, t: f64, out: &mut JointMaxima) {
        for (j, &v) in self.tau.iter().enumerate() {
            out.update(j, v, t);
            let fc = v.abs();
            let [fa, fb] = self.last_abs[j];
            if self.count >= 2 && is_peak(fa, fb, fc) {
                self.peaks[j].offer([self.last_t[0], self.last_t[1], t], [fa, fb, fc]);
            }
            self.last_abs[j] = [fb, fc];
        }
        self.last_t = [self.last_t[1], t];
        self.count += 1;
    }

    /// Scratch for `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            tau: vec![0.0; n],
            ..Self::default()
        }
    }
}

/// Evaluates the torque at `t` through `dynamics`, updating every joint's maximum; returns
/// `|τ_joint(t)|`.
fn torque_at<F>(
    spline: &QuinticBSpline,
    t: f64,
    ws: &mut TorqueScratch,
    dynamics: &mut F,
    out: &mut JointMaxima,
    joint: usize,
) -> f64
where
    F: FnMut(&[f64], &[f64], &[f64], &mut [f64]),
{
    let span = spline.span_of(t);
    let s = t - spline.times()[span];
    spline.kinematics_in_span(span, s, &mut ws.q, &mut ws.qd, &mut ws.qdd);
    dynamics(&ws.q, &ws.qd, &ws.qdd, &mut ws.tau);
    for (j, &v) in ws.tau.iter().enumerate() {
        out.update(j, v, t);
    }
    ws.tau[joint].abs()
}

/// Abscissa of the vertex of the parabola through three points (`x0 < x1 < x2`), clamped into
/// `[x0, x2]`; `None` when the points are collinear.
fn parabola_vertex(x0: f64, f0: f64, x1: f64, f1: f64, x2: f64, f2: f64) -> Option<f64> {
    let (d0, d2) = (x1 - x0, x1 - x2);
    let num = d0 * d0 * (f1 - f2) - d2 * d2 * (f1 - f0);
    let den = d0 * (f1 - f2) - d2 * (f1 - f0);
    if den == 0.0 || !den.is_finite() {
        return None;
    }
    Some((x1 - 0.5 * num / den).clamp(x0, x2))
}

/// Value at the vertex of the parabola through three points (the score of a sampled peak).
fn parabola_peak(x0: f64, f0: f64, x1: f64, f1: f64, x2: f64, f2: f64) -> f64 {
    match parabola_vertex(x0, f0, x1, f1, x2, f2) {
        None => f1,
        Some(xv) => {
            // Lagrange form at xv.
            let l0 = (xv - x1) * (xv - x2) / ((x0 - x1) * (x0 - x2));
            let l1 = (xv - x0) * (xv - x2) / ((x1 - x0) * (x1 - x2));
            let l2 = (xv - x0) * (xv - x1) / ((x2 - x0) * (x2 - x1));
            (f0 * l0 + f1 * l1 + f2 * l2).max(f1)
        }
    }
}

/// Maxima of `|τ_j(t)|` over the trajectory (see the module docs for the sampling, the
/// refinement and the error bound). `dynamics(q, q̇, q̈, τ)` is the inverse dynamics [N·m],
/// normally [`crate::robot::rne`] with its workspace.
pub fn torque_maxima_into<F>(
    spline: &QuinticBSpline,
    sampling: TorqueSampling,
    ws: &mut TorqueScratch,
    mut dynamics: F,
    out: &mut JointMaxima,
) where
    F: FnMut(&[f64], &[f64], &[f64], &mut [f64]),
{
    let n = spline.n_joints();
    let n_samples = sampling.n_samples(spline.n_spans());
    ws.begin(n, out);
    let times = spline.times();
    for k in 0..n_samples {
        let (span, s) = sampling.sample_point(spline, k);
        spline.kinematics_in_span(span, s, &mut ws.q, &mut ws.qd, &mut ws.qdd);
        dynamics(&ws.q, &ws.qd, &ws.qdd, &mut ws.tau);
        ws.push_sample(times[span] + s, out);
    }
    if sampling.refine_steps == 0 {
        return;
    }
    // Refinement: for each joint, parabolic steps around the best-scoring sampled peak.
    for joint in 0..n {
        let Some(mut bracket) = ws.peaks[joint].bracket() else {
            continue;
        };
        for _ in 0..sampling.refine_steps {
            let Some(xv) = bracket.vertex() else { break };
            let fv = torque_at(spline, xv, ws, &mut dynamics, out, joint);
            bracket.step(xv, fv);
        }
    }
}

/// Whether the middle one of three consecutive samples `fa, fb, fc` of `|τ_j|` is a sampled
/// peak: not below either neighbour and above at least one. (Non-short-circuit `&`, `|`: no
/// branches, so that the lane version compiles to vector compares.)
#[inline(always)]
pub(crate) fn is_peak(fa: f64, fb: f64, fc: f64) -> bool {
    (fb >= fa) & (fb >= fc) & ((fb > fa) | (fb > fc))
}

/// Of the sampled peaks of one joint's `|τ|` offered so far (in sample order), the one with
/// the best parabolic score (the first of equal scores): where its refinement starts. Only
/// interior samples can be peaks: a maximum on an end sample is the end point itself, exact.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PeakChoice {
    /// The peak's bracket and its score [N·m].
    best: Option<(Bracket, f64)>,
}

impl PeakChoice {
    /// Offers three consecutive samples, times `x` \[s\] and values `f = |τ_j|` [N·m], whose
    /// middle one [`is_peak`].
    pub(crate) fn offer(&mut self, x: [f64; 3], f: [f64; 3]) {
        let score = parabola_peak(x[0], f[0], x[1], f[1], x[2], f[2]);
        if self.best.is_none_or(|(_, s)| score > s) {
            self.best = Some((Bracket { x, f }, score));
        }
    }

    /// The bracket of the chosen peak; `None` when no peak was offered.
    pub(crate) fn bracket(&self) -> Option<Bracket> {
        self.best.map(|(b, _)| b)
    }
}

/// Three times `x0 < x1 < x2` \[s\] around a peak of `|τ_j|`, with their values (`f1` the
/// largest): the state of the parabolic refinement of one joint.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bracket {
    x: [f64; 3],
    f: [f64; 3],
}

impl Bracket {
    /// The next point to evaluate [s]: the vertex of the parabola, or `None` when it is not
    /// strictly inside the bracket (or is `x1`): refinement stops.
    pub(crate) fn vertex(&self) -> Option<f64> {
        let ([x0, x1, x2], [f0, f1, f2]) = (self.x, self.f);
        let xv = parabola_vertex(x0, f0, x1, f1, x2, f2)?;
        (xv > x0 && xv < x2 && xv != x1).then_some(xv)
    }

    /// Takes the value `fv = |τ_j(xv)|`, keeping a bracket around the peak.
    pub(crate) fn step(&mut self, xv: f64, fv: f64) {
        let ([x0, x1, x2], [f0, f1, f2]) = (self.x, self.f);
        (self.x, self.f) = if xv < x1 {
            if fv >= f1 {
                ([x0, xv, x1], [f0, fv, f1])
            } else {
                ([xv, x1, x2], [fv, f1, f2])
            }
        } else if fv >= f1 {
            ([x1, xv, x2], [f1, fv, f2])
        } else {
            ([x0, x1, xv], [f0, f1, fv])
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::BoundaryConditions;

    #[test]
    fn quadratic_roots_are_stable() {
        let mut r = [0.0; 2];
        // (s - 0.25)(s - 0.75) = s² - s + 0.1875
        assert_eq!(quadratic_roots_in(1.0, -1.0, 0.1875, 1.0, &mut r), 2);
        assert!((r[0] - 0.25).abs() < 1e-15 && (r[1] - 0.75).abs() < 1e-15);
        // Tiny leading coefficient: the root near -c/b survives.
        assert_eq!(quadratic_roots_in(1e-20, 2.0, -1.0, 1.0, &mut r), 1);
        assert!((r[0] - 0.5).abs() < 1e-15);
        assert_eq!(quadratic_roots_in(0.0, 0.0, 1.0, 1.0, &mut r), 0);
        assert_eq!(quadratic_roots_in(1.0, 0.0, 1.0, 1.0, &mut r), 0);
    }

    /// The streamed peak choice: the best parabolic score, the first of equal ones.
    #[test]
    fn peak_choice_keeps_the_first_best_score() {
        let mut choice = PeakChoice::default();
        assert!(choice.bracket().is_none());
        assert!(is_peak(1.0, 2.0, 2.0) && !is_peak(2.0, 2.0, 2.0) && !is_peak(1.0, 2.0, 3.0));
        // Equal triples (equal scores) at different times, then a lower one.
        for (t, f) in [(1.0, 2.0), (3.0, 2.0), (5.0, 1.5)] {
            choice.offer([t - 0.5, t, t + 0.5], [1.0, f, 1.0]);
        }
        let b = choice.bracket().unwrap();
        assert_eq!(
            b.vertex(),
            None,
            "a symmetric peak's vertex is its middle sample"
        );
        assert_eq!((b.x, b.f), ([0.5, 1.0, 1.5], [1.0, 2.0, 1.0]));
        choice.offer([6.0, 6.5, 7.0], [1.0, 2.5, 1.0]);
        assert_eq!(choice.bracket().unwrap().x, [6.0, 6.5, 7.0]);
    }

    /// Kinematic maxima against a dense scan (which can only be lower, and close).
    #[test]
    fn kinematic_maxima_bound_a_dense_scan() {
        let times = [0.0, 0.9, 2.2, 2.9, 4.5];
        let via = [0.0, 1.0, -0.5, 0.7, 0.2, -0.3, 1.2, 0.4, -1.0, 0.0];
        let s = QuinticBSpline::new(&times, &via, 2, &BoundaryConditions::zero(2)).unwrap();
        let mut km = KinematicMaxima::default();
        kinematic_maxima_into(&s, &mut km);
        let (mut q, mut qd, mut qdd, mut qddd) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        let mut scan = [[0.0f64; 2]; 3];
        let count = 200_001;
        for i in 0..count {
            let t = 4.5 * i as f64 / (count - 1) as f64;
            s.state(t, &mut q, &mut qd, &mut qdd, &mut qddd);
            for j in 0..2 {
                scan[0][j] = scan[0][j].max(q[j].abs());
                scan[1][j] = scan[1][j].max(qd[j].abs());
                scan[2][j] = scan[2][j].max(qdd[j].abs());
            }
        }
        for (cat, m) in [&km.angle, &km.velocity, &km.acceleration]
            .iter()
            .enumerate()
        {
            for (j, (&exact, &sampled)) in m.max_abs.iter().zip(&scan[cat]).enumerate() {
                assert!(
                    exact >= sampled - 1e-13,
                    "cat {cat} joint {j}: {exact} < {sampled}"
                );
                assert!(
                    exact - sampled < 1e-8 * exact,
                    "cat {cat} joint {j}: {exact} vs {sampled}"
                );
            }
        }
    }

    /// Kinematic maxima of random rest-to-rest trajectories (where the end derivatives are
    /// rounding noise) against a brute-force search: every sign change of each derivative on
    /// a fine grid, bisected to the last bit.
    #[test]
    fn kinematic_maxima_match_a_brute_force_search() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        let (n, m) = (3, 5);
        for _ in 0..50 {
            let mut times = vec![0.0];
            for _ in 0..m {
                times.push(times.last().unwrap() + rng.random_range(0.3..4.0));
            }
            let via: Vec<f64> = (0..(m + 1) * n)
                .map(|_| rng.random_range(-2.0..2.0))
                .collect();
            let s = QuinticBSpline::new(&times, &via, n, &BoundaryConditions::zero(n)).unwrap();
            let mut km = KinematicMaxima::default();
            kinematic_maxima_into(&s, &mut km);
            for j in 0..n {
                let mut want = [0.0f64; 3];
                for span in 0..m {
                    let c = s.span_coefficients(span, j);
                    let h = s.span_length(span);
                    for (order, w) in want.iter_mut().enumerate() {
                        let x = |t: f64| eval_poly(c, t)[order];
                        let dx = |t: f64| eval_poly(c, t)[order + 1];
                        *w = w.max(x(0.0).abs()).max(x(h).abs());
                        let grid = 4000;
                        for i in 0..grid {
                            let (mut a, mut b) =
                                (h * i as f64 / grid as f64, h * (i + 1) as f64 / grid as f64);
                            if (dx(a) > 0.0) == (dx(b) > 0.0) {
                                continue;
                            }
                            for _ in 0..200 {
                                let mid = 0.5 * (a + b);
                                if (dx(mid) > 0.0) == (dx(a) > 0.0) {
                                    a = mid;
                                } else {
                                    b = mid;
                                }
                            }
                            *w = w.max(x(a).abs());
                        }
                    }
                }
                let got = [
                    km.angle.max_abs[j],
                    km.velocity.max_abs[j],
                    km.acceleration.max_abs[j],
                ];
                for (q, (g, w)) in got.iter().zip(want).enumerate() {
                    assert!(
                        (g - w).abs() <= 1e-13 * w.max(1.0),
                        "joint {j} quantity {q}: {g} vs brute force {w}"
                    );
                }
            }
        }
    }

    /// Refinement with a synthetic "torque" `τ = (q̇, q̈)`, whose continuous maxima the exact
    /// kinematic maxima give independently.
    #[test]
    fn refinement_reaches_the_continuous_maximum() {
        let times = [0.0, 1.3, 2.0, 3.1];
        let s = QuinticBSpline::new(
            &times,
            &[0.0, 1.0, 0.6, -0.4],
            1,
            &BoundaryConditions::zero(1),
        )
        .unwrap();
        let dynamics = |_: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]| {
            tau[0] = qd[0];
            tau[1] = qdd[0];
        };
        let two = QuinticBSpline::new(
            &times,
            &[0.0, 0.0, 1.0, 1.0, 0.6, 0.6, -0.4, -0.4],
            2,
            &BoundaryConditions::zero(2),
        )
        .unwrap();
        let mut km = KinematicMaxima::default();
        kinematic_maxima_into(&s, &mut km);
        let exact = [km.velocity.max_abs[0], km.acceleration.max_abs[0]];
        let mut ws = TorqueScratch::new(2);
        let mut out = JointMaxima::default();
        let coarse = TorqueSampling {
            per_span: 5,
            refine_steps: 0,
        };
        torque_maxima_into(&two, coarse, &mut ws, dynamics, &mut out);
        let sampled = out.max_abs.clone();
        let fine = TorqueSampling {
            per_span: 5,
            refine_steps: 3,
        };
        torque_maxima_into(&two, fine, &mut ws, dynamics, &mut out);
        for j in 0..2 {
            let (e, r, smp) = (exact[j], out.max_abs[j], sampled[j]);
            assert!(
                e - smp > 1e-4 * e,
                "the test needs a peak the samples miss ({smp} vs {e})"
            );
            assert!(
                r <= e * (1.0 + 1e-12),
                "refined {r} above the continuous {e}"
            );
            assert!(
                e - r < 1e-6 * e,
                "joint {j}: refined {r} vs continuous {e} (sampled {smp})"
            );
        }
    }
}
