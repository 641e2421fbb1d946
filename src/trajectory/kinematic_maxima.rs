//! Exact maxima of `|q - c|`, `|q̇|`, `|q̈|` and `|q⃛|` per joint (paper eq. 48, with a jerk
//! limit added), and where they occur. Each pair `x_min <= x(t) <= x_max` of eq. 48 is
//! `max |x - c| <= (x_max - x_min) / 2` about the centre `c = (x_min + x_max) / 2`: the angle
//! maxima are taken about the centre of each joint's angle range
//! ([`crate::robot::JointLimits::angle_centre`]; 0 for the symmetric limits of Table 2, where
//! they are `max |q|` bit for bit), the derivatives' about 0.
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
//! The jerk `q⃛` is a quadratic per span, so its maximum is exact without a search: the span
//! ends and the vertex `s* = -a_4 / (5 a_5)` of the quadratic where it lies inside the span.
//!
//! **In lanes.** One implementation serves one trajectory and the eight of a SIMD lane group
//! ([`crate::trajectory::lanes`]) alike: the span ends are evaluated for all lanes at once, the
//! spans left to search after the Bernstein pruning are gathered over all joints and lanes,
//! and their Newton searches run eight brackets at a time, one per SIMD lane, each lane frozen
//! under a mask once it has converged. Every lane does the operations of the one-trajectory search in the
//! same order (spans in the same order, the same pruning, the same candidates), so the
//! maxima are the same bit for bit whatever runs beside them and whichever SIMD path runs.

use super::basis::N_COEF;
use super::bspline::{LaneSplines, QuinticBSpline};
use super::poly::{
    RootBracket, bernstein_bounds, bracketed_roots, derivative_coefficients, eval_poly,
    eval_poly_lanes, monotone_roots, quadratic_roots_in, rounding_level,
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

/// Maxima of `|q - c|` \[rad\] (about the centre `c` of each joint's angle range), `|q̇|`
/// [rad/s], `|q̈|` [rad/s²] and `|q⃛|` [rad/s³] per joint.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KinematicMaxima {
    /// Joint angle maxima `max |q_j - c_j|` \[rad\] (`max |q_j|` for a centre 0).
    pub angle: JointMaxima,
    /// Joint velocity maxima [rad/s].
    pub velocity: JointMaxima,
    /// Joint acceleration maxima [rad/s²].
    pub acceleration: JointMaxima,
    /// Joint jerk maxima [rad/s³].
    pub jerk: JointMaxima,
}

/// [`bernstein_bounds`] of `q - centre` \[rad\], `q̇` and `q̈` of joint `j` on `span`.
pub(crate) fn span_bounds(spline: &QuinticBSpline, span: usize, j: usize, centre: f64) -> [f64; 3] {
    let c = spline.span_coefficients(span, j);
    let h = [spline.span_length(span)];
    let (vel, acc) = derivative_coefficients(c);
    [
        bernstein_bounds(&centred(c.map(|x| [x]), [centre]), h)[0],
        bernstein_bounds(&vel.map(|x| [x]), h)[0],
        bernstein_bounds(&acc.map(|x| [x]), h)[0],
    ]
}

/// The coefficients of `q - centre` from those of `q` (per lane): `a_0 - centre`, the others
/// as they are (so exactly `q`'s for a centre 0).
#[inline(always)]
pub(crate) fn centred<const L: usize>(
    mut c: [[f64; L]; N_COEF],
    centre: [f64; L],
) -> [[f64; L]; N_COEF] {
    c[0] = std::array::from_fn(|l| c[0][l] - centre[l]);
    c
}

/// Exact maxima of `|q_j - centre_j|`, `|q̇|`, `|q̈|`, `|q⃛|` of every joint `j` of `spline`
/// into `out` (`centre` \[rad\], one per joint: the angle ranges' centres, or zeros for
/// `max |q|`), with the reusable scratch `ws`: the one-lane case of the search the lane path
/// runs ([`crate::trajectory::lanes::objectives_and_maxima_of_lanes`]).
pub fn kinematic_maxima_into(
    spline: &QuinticBSpline,
    centre: &[f64],
    ws: &mut KinematicScratch,
    out: &mut KinematicMaxima,
) {
    let bounds = |span, j, _| span_bounds(spline, span, j, centre[j]);
    kinematic_maxima_lanes(
        &spline.as_lanes(),
        centre,
        bounds,
        ws,
        std::slice::from_mut(out),
    );
}

/// Scratch of the kinematic maxima ([`kinematic_maxima_into`]): the spans to search and the
/// brackets of their Newton searches. Reused, it does not allocate once grown.
#[derive(Clone, Debug, Default)]
pub struct KinematicScratch {
    /// `first[joint·lanes + lane]`: the span with the largest bound of each quantity, and it.
    first: Vec<[(usize, f64); 3]>,
    spans: Vec<SpanSearch>,
    brackets: Vec<RootBracket>,
    /// Per bracket: its span in `spans` and the slot of its root there.
    slots: Vec<(usize, usize)>,
    roots: Vec<f64>,
}

/// Exact maxima of `|q_j - centre_j|`, `|q̇|`, `|q̈|`, `|q⃛|` of every joint `j` of the first
/// `out.len()` (at most `L`) lanes of `splines`, into `out`, given the span bounds
/// `bounds(span, joint, lane)` of `q - centre`, `q̇`, `q̈` (those of [`bernstein_bounds`]: any
/// valid upper bounds give the same maxima, these give the same searches too).
///
/// The span ends and the jerk's vertices are taken first; then, per joint, the span with the largest bound of each
/// quantity, then the others. Root isolation is skipped for a quantity in a span whose bound
/// does not exceed the maximum found so far: no candidate there could raise it (maxima are
/// replaced only by strictly larger values), so the result is the one the full search gives.
/// Each step of that order is taken for every joint and lane together (see the module docs).
#[inline(always)]
pub(crate) fn kinematic_maxima_lanes<const L: usize>(
    splines: &LaneSplines<L>,
    centre: &[f64],
    bounds: impl Fn(usize, usize, usize) -> [f64; 3],
    ws: &mut KinematicScratch,
    out: &mut [KinematicMaxima],
) {
    let (n, m) = (splines.n, splines.times.len() - 1);
    let lanes = out.len();
    assert!(lanes <= L);
    for o in out.iter_mut() {
        o.angle.reset(n);
        o.velocity.reset(n);
        o.acceleration.reset(n);
        o.jerk.reset(n);
    }
    // The coefficients of `q - centre`.
    let coef = |span: usize, j: usize| -> [[f64; L]; N_COEF] {
        let c = &splines.coef[(span * n + j) * splines.stride..];
        centred(std::array::from_fn(|k| c[k]), [centre[j]; L])
    };
    let times = splines.times;
    for span in 0..m {
        let t0 = times[span];
        let h: [f64; L] = std::array::from_fn(|l| times[span + 1][l] - t0[l]);
        for j in 0..n {
            let c = coef(span, j);
            for s in [[0.0; L], h] {
                let d = eval_poly_lanes(&c, s);
                for (l, o) in out.iter_mut().enumerate() {
                    o.update_all(j, d.map(|x| x[l]), t0[l] + s[l]);
                    o.jerk.update(j, d[3][l], t0[l] + s[l]);
                }
            }
            // The vertex of the jerk's quadratic, q⁗(s*) = 24 a_4 + 120 a_5 s* = 0 (no
            // vertex inside when a_5 = 0: s* is infinite or NaN).
            let vertex: [f64; L] = std::array::from_fn(|l| -c[4][l] / (5.0 * c[5][l]));
            let inside: [bool; L] = std::array::from_fn(|l| vertex[l] > 0.0 && vertex[l] < h[l]);
            let s: [f64; L] = std::array::from_fn(|l| if inside[l] { vertex[l] } else { 0.0 });
            let jerk = eval_poly_lanes(&c, s)[3];
            for (l, o) in out.iter_mut().enumerate().filter(|(l, _)| inside[*l]) {
                o.jerk.update(j, jerk[l], t0[l] + s[l]);
            }
        }
    }
    // Per joint and lane, the likeliest span of each quantity's maximum.
    ws.first.clear();
    ws.first.resize(n * lanes, [(0, f64::NEG_INFINITY); 3]);
    for (j, first) in ws.first.chunks_exact_mut(lanes.max(1)).enumerate() {
        for span in 0..m {
            for (l, f) in first.iter_mut().enumerate() {
                for (f, b) in f.iter_mut().zip(bounds(span, j, l)) {
                    if b > f.1 {
                        *f = (span, b);
                    }
                }
            }
        }
    }
    // Step i of the order: the `first` spans (each once), then all spans.
    for i in 0..3 + m {
        ws.spans.clear();
        for (j, first) in ws.first.chunks_exact(lanes.max(1)).enumerate() {
            for (l, f) in first.iter().enumerate() {
                let span = if i < 3 { f[i].0 } else { i - 3 };
                if f[..i.min(3)].iter().any(|g| g.0 == span) {
                    continue; // already searched
                }
                let b = bounds(span, j, l);
                let o = &out[l];
                let need = [
                    b[0] > o.angle.max_abs[j],
                    b[1] > o.velocity.max_abs[j],
                    b[2] > o.acceleration.max_abs[j],
                ];
                if !need.contains(&true) {
                    continue;
                }
                let c = &splines.coef[(span * n + j) * splines.stride..][..N_COEF];
                let c = centred(std::array::from_fn(|k| [c[k][l]]), [centre[j]]);
                ws.spans.push(SpanSearch {
                    lane: l,
                    joint: j,
                    t0: times[span][l],
                    h: times[span + 1][l] - times[span][l],
                    c: c.map(|[x]| x),
                    roots1: need[0],
                    roots2: need[0] || need[1],
                    ..SpanSearch::default()
                });
            }
        }
        search_spans(ws, out);
    }
}

/// One span of one joint of one lane to search (see [`search_spans`]), and its roots.
#[derive(Clone, Copy, Debug, Default)]
struct SpanSearch {
    lane: usize,
    joint: usize,
    /// Span start and length \[s\].
    t0: f64,
    h: f64,
    /// Taylor coefficients of `q - centre` on the span.
    c: [f64; N_COEF],
    /// Whether to find the roots of `q̇` (`roots1`) and of `q̈` (`roots2`).
    roots1: bool,
    roots2: bool,
    /// Roots in the local time \[s\] of `q⃛`, `q̈`, `q̇`, and their counts.
    r3: [f64; 2],
    n3: usize,
    r2: [f64; 3],
    n2: usize,
    r1: [f64; 4],
    n1: usize,
}

/// Root isolation on the spans of `ws.spans` (see the module docs): the roots of `q⃛`, then of
/// `q̈` when `roots2` (or `roots1`), then of `q̇` when `roots1`, the Newton searches of each
/// stage for all spans together; every root found is a candidate for all three maxima of its
/// joint and lane in `out`.
#[inline(always)]
fn search_spans(ws: &mut KinematicScratch, out: &mut [KinematicMaxima]) {
    let KinematicScratch {
        spans,
        brackets,
        slots,
        roots,
        ..
    } = ws;
    if spans.is_empty() {
        return;
    }
    // Roots of q̈, isolated by the roots of q⃛ (a quadratic, closed form).
    brackets.clear();
    slots.clear();
    for (i, sp) in spans.iter_mut().enumerate() {
        let (c, h) = (sp.c, sp.h);
        sp.n3 = quadratic_roots_in(60.0 * c[5], 24.0 * c[4], 6.0 * c[3], h, &mut sp.r3);
        if sp.roots2 || sp.roots1 {
            let mut breaks = [0.0; 4];
            breaks[1..=sp.n3].copy_from_slice(&sp.r3[..sp.n3]);
            breaks[sp.n3 + 1] = h;
            let (_, acc) = derivative_coefficients(&c);
            sp.n2 = monotone_roots(
                |s| eval_poly(&c, s)[2],
                &breaks[..sp.n3 + 2],
                rounding_level(&acc, h),
                &mut sp.r2,
                |slot, a, b, fa, fb| {
                    brackets.push(RootBracket { c, a, b, fa, fb });
                    slots.push((i, slot));
                },
            );
        }
    }
    roots.resize(brackets.len(), 0.0);
    bracketed_roots::<2>(brackets, roots);
    for (&(i, slot), &r) in slots.iter().zip(roots.iter()) {
        spans[i].r2[slot] = r;
    }
    // Roots of q̇, isolated by the roots of q̈.
    brackets.clear();
    slots.clear();
    for (i, sp) in spans.iter_mut().enumerate().filter(|(_, sp)| sp.roots1) {
        let (c, h) = (sp.c, sp.h);
        let mut breaks = [0.0; 5];
        breaks[1..=sp.n2].copy_from_slice(&sp.r2[..sp.n2]);
        breaks[sp.n2 + 1] = h;
        let (vel, _) = derivative_coefficients(&c);
        sp.n1 = monotone_roots(
            |s| eval_poly(&c, s)[1],
            &breaks[..sp.n2 + 2],
            rounding_level(&vel, h),
            &mut sp.r1,
            |slot, a, b, fa, fb| {
                brackets.push(RootBracket { c, a, b, fa, fb });
                slots.push((i, slot));
            },
        );
    }
    roots.resize(brackets.len(), 0.0);
    bracketed_roots::<1>(brackets, roots);
    for (&(i, slot), &r) in slots.iter().zip(roots.iter()) {
        spans[i].r1[slot] = r;
    }
    // Candidates: the roots of all derivatives (a superset of the critical points of each
    // quantity, so a near-tangent root missed by rounding still leaves its neighbourhood
    // represented); the span ends were taken already.
    for sp in spans.iter() {
        let roots = sp.r3[..sp.n3].iter().chain(&sp.r2[..sp.n2]);
        for &s in roots.chain(&sp.r1[..sp.n1]) {
            out[sp.lane].update_all(sp.joint, eval_poly(&sp.c, s), sp.t0 + s);
        }
    }
}

impl KinematicMaxima {
    /// Offers `d = [q - centre, q̇, q̈, _]` at time `t` \[s\] to joint `j`'s angle, velocity
    /// and acceleration maxima (the jerk's are exact from the span ends and vertices alone).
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
        kinematic_maxima_into(&s, &[0.0; 2], &mut KinematicScratch::default(), &mut km);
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
            kinematic_maxima_into(&s, &[0.0; 3], &mut KinematicScratch::default(), &mut km);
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
