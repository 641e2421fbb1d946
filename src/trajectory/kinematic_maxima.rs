//! Exact maxima of `|q|`, `|q̇|`, `|q̈|` per joint (paper eq. 48; with the symmetric limits of
//! Table 2 each pair `x_min <= x(t) <= x_max` is `max |x| <= limit`), and where they occur.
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

use super::bspline::{N_COEF, QuinticBSpline};
use super::poly::{
    bernstein_bounds, derivative_coefficients, eval_poly, monotone_roots, quadratic_roots_in,
    rounding_level,
};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::BoundaryConditions;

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
}
