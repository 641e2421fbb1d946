//! The stated error bound on the torque maxima (paper eq. 48): which sample intervals could
//! still hold a larger `|τ_j|` than the one found, and their branch-and-bound refinement.
//!
//! **The bound on one interval.** Let `f = τ_j` on a sample interval `[a, b]` of width `w` \[s\]
//! with end values `f_a`, `f_b` [N·m], and let `|f''| <= M` [N·m/s²] on it. Then `f` lies below
//! the parabola through the ends with curvature `-M`, `f(a + u) <= f_a + s u + M u (w - u) / 2`
//! (`s = (f_b - f_a) / w`), and so does `-f`. With `A = M w² / 8` and `d = f_b - f_a`:
//!
//! ```text
//! max |f| <= U = |f_a + f_b| / 2 + A + d² / (16 A)    when |d| < 4 A,
//!              = max(|f_a|, |f_b|)                   otherwise (the parabola is monotone),
//! ```
//!
//! the maximum of the parabola (tight: the parabola itself attains it). (`interval_bound`).
//!
//! **The curvature `M`.** `M = S · max(|D₂(t_a)|, |D₂(t_b)|)` with `D₂(t_k) = 2 f[t_{k-1}, t_k,
//! t_{k+1}]` the second divided difference of the samples around each end (one-sided at the
//! trajectory's ends: the neighbouring sample's) and the safety factor `S` =
//! [`CURVATURE_SAFETY`]. `D₂(t_k) = f''(ξ)` for some `ξ` in `[t_{k-1}, t_{k+1}]`, and is exact
//! (`= f''(t_k)`) when `f` is a cubic there, whose `|f''|` on `[a, b]` is largest at an end: so
//! `M` bounds `|f''|` exactly for cubics, and `S` leaves room for quartic and higher terms.
//! `τ` is `C²` in time (the quintic B-spline is `C⁴`, `τ` a smooth function of `q, q̇, q̈`), so
//! the differences across a knot are valid. **This `M` is an estimate, not a proof**: it
//! assumes that the samples resolve `τ''` (that `|τ''|` on an interval is at most `S` times
//! what the neighbouring samples show). Everything below is certified *given* that
//! assumption, and tests hold the result to a dense brute-force scan of violent trajectories.
//!
//! **Refinement.** An interval whose bound exceeds `R (1 + tol)`, `R` the largest `|τ_j|` found
//! so far, is a *candidate* (`IntervalSearch`); each is split at the maximiser of its bound
//! (clamped to its middle half, so that widths shrink by at least 3/4 per split) with one
//! Newton–Euler call, the two pieces keep the candidate's `M`, and a piece is dropped once
//! its bound is at most `R (1 + tol)` (Piyavskii–Shubert with a curvature bound). When no
//! piece is left, every point of the trajectory has `|τ_j| <= R (1 + tol)`: the reported
//! maximum `R` (a true `|τ_j(t)|`, never above the continuous maximum) is within
//! `tol / (1 + tol) < tol` of it, relative. A search that reaches its evaluation budget
//! reports the largest bound it could not resolve instead: an over-estimate, on the safe side
//! of the limit check.
//!
//! **On the GPU** (`shaders/sample_rne.wgsl`, `shaders/refine.wgsl`, float32) the same rules
//! run in fixed-size memory: stage 2 takes the `resolved_per_span` samples and keeps at most
//! `MAX_CANDIDATES` candidates per joint (when more qualify, the smallest bounds are dropped
//! and the largest bound dropped is reported where it stays unresolved); stage 3 refines them
//! depth first with at most `STACK_DEPTH` open pieces and `GPU_EVALUATION_BUDGET` calls,
//! reporting a piece it cannot split as unresolved (constants in `eval::gpu`, feature `gpu`).
//! The result holds to `tol` plus float32's rounding of Newton–Euler
//! (`tests/gpu_torque_bound.rs`).

/// The safety factor `S` on the curvature estimate (see the module docs): the smallest power
/// of two with which the bound holds on the dense-scan tests (`tests/torque_bound.rs`) at the
/// default density, with a margin of 2 over the worst miss there.
pub const CURVATURE_SAFETY: f64 = 2.0;

/// Default relative tolerance `tol` on each joint's torque maximum.
pub const DEFAULT_TORQUE_TOLERANCE: f64 = 1e-3;
/// Smallest tolerance accepted: below it the float64 rounding of Newton–Euler (about 1e-15
/// relative to the largest torque term) is no longer far below the tolerance of small torques.
pub const MIN_TORQUE_TOLERANCE: f64 = 1e-9;
/// Largest tolerance accepted (10 %).
pub const MAX_TORQUE_TOLERANCE: f64 = 0.1;

/// Largest sweep \[rad\] of the angles' sum per sample interval: a span of length `h` \[s\]
/// whose joint speeds could sum to `Ω` [rad/s] gets at least `Ω h / RESOLVED_SWEEP` sample
/// intervals (`resolved_per_span`).
pub const RESOLVED_SWEEP: f64 = std::f64::consts::FRAC_PI_8;
/// Most sample intervals per span the resolution rule adds up to (beyond it a span's samples
/// may not resolve its torque, and the bound is not certified there).
pub const MAX_RESOLVED_PER_SPAN: usize = 4096;

/// Newton–Euler calls the refinement of one joint may make on the CPU before it reports the
/// largest unresolved bound instead (never reached on the tests at the default tolerance).
pub const CPU_EVALUATION_BUDGET: usize = 4096;

/// Sample intervals of a span of length `h` \[s\] for the error bound: `per_span`, or more
/// where the joint angles sweep fast, `ceil(Ω h / RESOLVED_SWEEP)` (at most
/// [`MAX_RESOLVED_PER_SPAN`]), `Ω` [rad/s] the sum over the joints of the Bernstein bounds of
/// `|q̇_i|` on the span.
///
/// Why: Newton–Euler torques are products of `sin`/`cos` of the joint angles (and of their
/// sums, through the chained rotations) with polynomials in `q̇`, `q̈`; their fastest
/// oscillation has angular frequency at most `Ω`. A trajectory that overshoots (a long
/// interval beside a short one) can sweep a joint through many turns within one span; at
/// `K` samples per span the torque is then aliased and no difference of samples sees its
/// curvature. With at most π/8 of sweep per interval (16 samples per period of the fastest
/// term), `D₂` is within 1.3 % of `τ''` for such a term.
#[inline]
pub(crate) fn resolved_per_span(per_span: usize, h: f64, sweep_rate: f64) -> usize {
    let need = (sweep_rate * h / RESOLVED_SWEEP).ceil();
    (need.min(MAX_RESOLVED_PER_SPAN as f64) as usize).max(per_span)
}

/// The interval rules for one float type: `$bound`, the upper bound [N·m] on `|f|` over an
/// interval of width `w` \[s\] with end values `fa`, `fb` [N·m], given `|f''| <= m`
/// [N·m/s²] on it (module docs; branch-free but for one select, so that the lane version
/// vectorises), and `$split`, the point where a candidate interval is split, as an offset
/// \[s\] from its left end: the maximiser of its bound (of `f` when `fa + fb >= 0`, else of
/// `-f`), `w/2 ± d / (w m)`, clamped into `[w/4, 3w/4]`. One body for the float64 CPU path and
/// the float32 twin of the GPU shaders (`eval::gpu::twin`, `shaders/peaks.wgsl`).
macro_rules! interval_rules {
    ($f:ty, $bound:ident, $split:ident) => {
        /// The interval bound (see [`interval_rules`]).
        #[inline(always)]
        pub(crate) fn $bound(w: $f, fa: $f, fb: $f, m: $f) -> $f {
            let a = 0.125 * m * w * w;
            let d = fb - fa;
            let ends = fa.abs().max(fb.abs());
            let inner = 0.5 * (fa + fb).abs() + a + d * d / (16.0 * a);
            if d.abs() < 4.0 * a { inner } else { ends }
        }

        /// The split point (see [`interval_rules`]).
        #[inline]
        pub(crate) fn $split(w: $f, fa: $f, fb: $f, m: $f) -> $f {
            let shift = (fb - fa) / (w * m);
            let u = if fa + fb >= 0.0 {
                0.5 * w + shift
            } else {
                0.5 * w - shift
            };
            u.clamp(0.25 * w, 0.75 * w)
        }
    };
}

interval_rules!(f64, interval_bound, split_offset);
#[cfg(feature = "gpu")]
interval_rules!(f32, interval_bound_f32, split_offset_f32);

/// The weights `[1/h0, 1/h1, 2/(h0 + h1)]` \[1/s\] of [`second_difference`] for sample times
/// `t` \[s\], `h0 = t1 - t0`, `h1 = t2 - t1`: the same for every joint of a sample.
#[inline(always)]
pub(crate) fn difference_weights(t: [f64; 3]) -> [f64; 3] {
    let (h0, h1) = (t[1] - t[0], t[2] - t[1]);
    [1.0 / h0, 1.0 / h1, 2.0 / (h0 + h1)]
}

/// Second divided difference `2 f[t0, t1, t2]` [N·m/s²] of three samples `f` with the
/// [`difference_weights`] `r` of their times: `f''` somewhere in `[t0, t2]` (exact at `t1`
/// for a cubic on equal spacings).
#[inline(always)]
pub(crate) fn second_difference(r: [f64; 3], f: [f64; 3]) -> f64 {
    ((f[2] - f[1]) * r[1] - (f[1] - f[0]) * r[0]) * r[2]
}

/// A cheap upper bound of [`interval_bound`] [N·m] (`max(|fa|, |fb|) + M w² / 8`, since
/// `max(|fa|, |fb|) = (|fa + fb| + |fb - fa|) / 2` and `d² / (16 A) <= |d| / 2` where the
/// inner form applies): the lane sampling computes the exact bound only above it.
#[inline(always)]
pub(crate) fn quick_bound(w: f64, fa: f64, fb: f64, m: f64) -> f64 {
    fa.abs().max(fb.abs()) + 0.125 * m * w * w
}

/// The curvature bound `M` [N·m/s²] of a sample interval from the second differences at its
/// ends [N·m/s²]: `S · max(|D₂(t_a)|, |D₂(t_b)|)`.
#[inline(always)]
pub(crate) fn interval_curvature(d2_left: f64, d2_right: f64) -> f64 {
    CURVATURE_SAFETY * d2_left.abs().max(d2_right.abs())
}

/// A sample interval `[t0, t1]` \[s\] with `τ_j` [N·m] (signed) at its ends and its curvature
/// bound `M` [N·m/s²].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Candidate {
    t: [f64; 2],
    f: [f64; 2],
    curvature: f64,
    bound: f64,
}

impl Candidate {
    /// The interval `t` with end values `f` and curvature bound `curvature`.
    pub(crate) fn new(t: [f64; 2], f: [f64; 2], curvature: f64) -> Self {
        let bound = interval_bound(t[1] - t[0], f[0], f[1], curvature);
        Self {
            t,
            f,
            curvature,
            bound,
        }
    }
}

/// A piece of a candidate interval still open: ends \[s\] and `τ_j` there [N·m].
#[derive(Clone, Copy, Debug)]
struct Piece {
    t: [f64; 2],
    f: [f64; 2],
}

/// The branch-and-bound refinement of one joint of one trajectory (module docs): candidates
/// collected while sampling ([`IntervalSearch::offer`]), then refined in order of decreasing
/// bound, depth first, one Newton–Euler call per [`IntervalSearch::next_point`] /
/// [`IntervalSearch::take`] pair. The caller evaluates the points, so that a lane backend can
/// evaluate the points of several searches in one call.
#[derive(Clone, Debug, Default)]
pub(crate) struct IntervalSearch {
    candidates: Vec<Candidate>,
    /// Next candidate to open.
    next: usize,
    /// Open pieces of the candidate being refined, the next one to look at last.
    stack: Vec<Piece>,
    curvature: f64,
    /// The piece split at the point last returned, and that point \[s\].
    pending: Option<(Piece, f64)>,
    evaluations: usize,
    budget: usize,
    /// The largest bound [N·m] given up for the budget, and its split point \[s\].
    unresolved: Option<(f64, f64)>,
}

impl IntervalSearch {
    /// Forgets everything: a new trajectory.
    pub(crate) fn clear(&mut self) {
        self.candidates.clear();
        self.stack.clear();
        self.next = 0;
        self.pending = None;
        self.evaluations = 0;
        self.unresolved = None;
    }

    /// Keeps `c` if its bound exceeds `threshold` [N·m] (the running maximum times `1 + tol`:
    /// the candidates kept are a superset of those at the final maximum).
    #[inline]
    pub(crate) fn offer(&mut self, c: Candidate, threshold: f64) {
        if c.bound > threshold {
            self.candidates.push(c);
        }
    }

    /// Ends the sampling: candidates in order of decreasing bound (the earliest of equal
    /// bounds first), with `budget` Newton–Euler calls for the refinement.
    pub(crate) fn start(&mut self, budget: usize) {
        self.candidates.sort_by(|a, b| b.bound.total_cmp(&a.bound));
        self.budget = budget;
    }

    /// The next point \[s\] to evaluate, given the largest `|τ_j|` found so far `best` [N·m]
    /// and the tolerance `tol`; `None` when every candidate is resolved.
    pub(crate) fn next_point(&mut self, best: f64, tol: f64) -> Option<f64> {
        debug_assert!(self.pending.is_none(), "take the last point's value first");
        let threshold = best * (1.0 + tol);
        loop {
            let piece = match self.stack.pop() {
                Some(p) => p,
                None => {
                    let c = self.candidates.get(self.next)?;
                    self.next += 1;
                    self.curvature = c.curvature;
                    Piece { t: c.t, f: c.f }
                }
            };
            let ([a, b], [fa, fb]) = (piece.t, piece.f);
            let w = b - a;
            let bound = interval_bound(w, fa, fb, self.curvature);
            // Also drops a NaN bound (a non-finite torque: the result is poisoned anyway).
            if bound.partial_cmp(&threshold) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            let x = a + split_offset(w, fa, fb, self.curvature);
            if self.evaluations >= self.budget || !(x > a && x < b) {
                // Out of budget, or a piece too narrow to split in float64.
                if self.unresolved.is_none_or(|(u, _)| bound > u) {
                    self.unresolved = Some((bound, x));
                }
                continue;
            }
            self.evaluations += 1;
            self.pending = Some((piece, x));
            return Some(x);
        }
    }

    /// Takes `τ_j` [N·m] (signed) at the point last returned by [`IntervalSearch::next_point`].
    pub(crate) fn take(&mut self, value: f64) {
        let (p, x) = self.pending.take().expect("a point was returned");
        let left = Piece {
            t: [p.t[0], x],
            f: [p.f[0], value],
        };
        let right = Piece {
            t: [x, p.t[1]],
            f: [value, p.f[1]],
        };
        let m = self.curvature;
        let bound = |q: &Piece| interval_bound(q.t[1] - q.t[0], q.f[0], q.f[1], m);
        // The piece with the larger bound is looked at first (the left one of equal bounds).
        if bound(&right) > bound(&left) {
            self.stack.extend([left, right]);
        } else {
            self.stack.extend([right, left]);
        }
    }

    /// When the budget ran out: the largest bound [N·m] left unresolved and a time \[s\] in its
    /// interval, if it exceeds `best (1 + tol)`.
    pub(crate) fn unresolved(&self, best: f64, tol: f64) -> Option<(f64, f64)> {
        self.unresolved.filter(|&(u, _)| u > best * (1.0 + tol))
    }

    /// Newton–Euler calls made by the refinement so far.
    #[cfg(test)]
    pub(crate) fn evaluations(&self) -> usize {
        self.evaluations
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound against a dense scan of functions with known `|f''|` bounds: parabolas (where
    /// it is attained) and sines (where it is not).
    #[test]
    fn interval_bound_holds_and_is_tight_for_parabolas() {
        for (c, x0, w) in [(3.0, 0.3, 1.0), (-2.0, -0.5, 0.7), (0.5, 2.0, 0.1)] {
            // f = 1 + c (x - x0)² on [0, w]: |f''| = 2|c|.
            let f = |x: f64| 1.0 + c * (x - x0) * (x - x0);
            let u = interval_bound(w, f(0.0), f(w), 2.0 * c.abs());
            let scan = (0..=10_000)
                .map(|i| f(w * i as f64 / 1e4).abs())
                .fold(0.0, f64::max);
            assert!(u >= scan * (1.0 - 1e-12), "{u} below {scan}");
            if c < 0.0 && x0 > 0.0 && x0 < w {
                assert!((u - scan).abs() < 1e-6 * scan, "not tight: {u} vs {scan}");
            }
        }
        for (om, ph, w) in [(7.0, 0.2, 0.4), (2.0, -1.0, 1.5), (30.0, 0.0, 0.05)] {
            let f = |x: f64| (om * x + ph).sin() - 0.2;
            let u = interval_bound(w, f(0.0), f(w), om * om);
            let scan = (0..=10_000)
                .map(|i| f(w * i as f64 / 1e4).abs())
                .fold(0.0, f64::max);
            assert!(u >= scan, "{u} below {scan} (ω {om})");
        }
        // No curvature: the ends.
        assert_eq!(interval_bound(1.0, 2.0, -3.0, 0.0), 3.0);
    }

    #[test]
    fn second_difference_is_exact_for_parabolas() {
        let f = |x: f64| 2.0 - 1.5 * x * x + 0.25 * x;
        let t = [0.1, 0.4, 0.5];
        let d = second_difference(difference_weights(t), t.map(f));
        assert!((d + 3.0).abs() < 1e-12, "{d}");
    }

    /// The search on `f = sin(ω t)` sampled coarsely: it finds the maximum 1 within the
    /// tolerance, in few evaluations, and reports the unresolved bound when out of budget.
    #[test]
    fn search_reaches_the_tolerance() {
        let (om, tol) = (5.0, 1e-4);
        let f = |t: f64| (om * t).sin();
        // The interval around the peak at π / (2ω), its neighbours' samples off by 0.1 s.
        let peak = std::f64::consts::FRAC_PI_2 / om;
        let t = [peak - 0.13, peak + 0.07];
        let mut s = IntervalSearch::default();
        let c = Candidate::new(t, t.map(f), om * om);
        let best0 = f(t[0]).max(f(t[1]));
        s.offer(c, best0 * (1.0 + tol));
        s.start(100);
        let mut best = best0;
        while let Some(x) = s.next_point(best, tol) {
            assert!(x > t[0] && x < t[1]);
            best = best.max(f(x).abs());
            s.take(f(x));
        }
        assert!(1.0 - best <= tol, "{best}");
        assert!(s.evaluations() < 20, "{} evaluations", s.evaluations());
        assert_eq!(s.unresolved(best, tol), None);
        // One evaluation allowed (at a tolerance it cannot reach with one): the bound of
        // what is left comes back.
        let tol = 1e-12;
        s.clear();
        s.offer(c, best0 * (1.0 + tol));
        s.start(1);
        let x = s.next_point(best0, tol).unwrap();
        s.take(f(x));
        let b = best0.max(f(x));
        assert_eq!(s.next_point(b, tol), None);
        let (u, at) = s.unresolved(b, tol).expect("unresolved");
        assert!(u >= 1.0 && at > t[0] && at < t[1], "{u} at {at}");
    }
}
