//! Polynomials in a span's local time `s` \[s\], `p(s) = Σ_k a_k s^k` (the span pieces of the
//! spline, [`super::QuinticBSpline::span_coefficients`], and their derivatives): derivative
//! evaluation, coefficients, rounding levels, Bernstein bounds on an interval, and the roots that the
//! kinematic maxima need (closed-form quadratic, bracketed Newton, monotone pieces).

use super::basis::N_COEF;

/// Value and first three derivatives of `Σ c_k s^k` at `s` (Horner).
#[inline]
pub fn eval_poly(c: &[f64; N_COEF], s: f64) -> [f64; 4] {
    eval_poly_lanes(&c.map(|x| [x]), [s]).map(|[v]| v)
}

/// [`eval_poly`] of `W` polynomials at once, one per lane (`c[k][lane]`, `s[lane]`): in each
/// lane the same operations in the same order, so the same values bit for bit.
#[inline(always)]
pub(crate) fn eval_poly_lanes<const W: usize>(
    c: &[[f64; W]; N_COEF],
    s: [f64; W],
) -> [[f64; W]; 4] {
    // Horner steps `acc · s + k`, and constants times coefficients, lane by lane.
    let step =
        |acc: [f64; W], k: [f64; W]| -> [f64; W] { std::array::from_fn(|l| acc[l] * s[l] + k[l]) };
    let times = |k: f64, i: usize| -> [f64; W] { std::array::from_fn(|l| k * c[i][l]) };
    let q = step(step(step(step(step(c[5], c[4]), c[3]), c[2]), c[1]), c[0]);
    let qd = step(
        step(
            step(step(times(5.0, 5), times(4.0, 4)), times(3.0, 3)),
            times(2.0, 2),
        ),
        c[1],
    );
    let qdd = step(
        step(step(times(20.0, 5), times(12.0, 4)), times(6.0, 3)),
        times(2.0, 2),
    );
    let qddd = step(step(times(60.0, 5), times(24.0, 4)), times(6.0, 3));
    [q, qd, qdd, qddd]
}

/// Roots of `a s² + b s + c` inside `(0, h)`, ascending; returns the count.
pub(super) fn quadratic_roots_in(a: f64, b: f64, c: f64, h: f64, out: &mut [f64; 2]) -> usize {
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

/// A bracket `[a, b]` of a root of the derivative of order `D` (1 or 2) of the span
/// polynomial `Σ c_k s^k` (local time `s` \[s\]), whose values `fa`, `fb` at the ends have
/// opposite signs.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct RootBracket {
    /// Coefficients of the polynomial (of `q`).
    pub(super) c: [f64; N_COEF],
    /// The bracket \[s\] and the derivative's values at its ends.
    pub(super) a: f64,
    pub(super) b: f64,
    pub(super) fa: f64,
    pub(super) fb: f64,
}

/// Brackets searched together, one per lane of the dispatched SIMD code.
pub(super) const ROOT_LANES: usize = 8;

/// The root in each of `brackets` into `roots` (same length), [`ROOT_LANES`] brackets at a
/// time: bracketed Newton on the derivative of order `D` (its derivative of order `D + 1` as
/// slope), from the secant point, with a bisection step whenever a Newton step leaves the
/// bracket. Each lane stops on its own (its state is then frozen under a mask) when `f = 0`,
/// or when a step or the bracket is below `1e-10` of the starting bracket: at a root of the
/// derivative the value of the quantity itself is then exact to `~1e-20` relative; after 100
/// steps at the latest. A lane's operations do not depend on the other lanes, so a root is the
/// same bit for bit whatever was searched beside it.
#[inline(always)]
pub(super) fn bracketed_roots<const D: usize>(brackets: &[RootBracket], roots: &mut [f64]) {
    const W: usize = ROOT_LANES;
    for (group, out) in brackets.chunks(W).zip(roots.chunks_mut(W)) {
        // Lanes past the group's end repeat its last bracket (results unused).
        let at = |l: usize| &group[l.min(group.len() - 1)];
        let c: [[f64; W]; N_COEF] = std::array::from_fn(|k| std::array::from_fn(|l| at(l).c[k]));
        let mut a: [f64; W] = std::array::from_fn(|l| at(l).a);
        let mut b: [f64; W] = std::array::from_fn(|l| at(l).b);
        let fa: [f64; W] = std::array::from_fn(|l| at(l).fa);
        let fb: [f64; W] = std::array::from_fn(|l| at(l).fb);
        let tol: [f64; W] = std::array::from_fn(|l| 1e-10 * (b[l] - a[l]));
        let mut x: [f64; W] = std::array::from_fn(|l| {
            let x = a[l] - fa[l] * (b[l] - a[l]) / (fb[l] - fa[l]);
            if x > a[l] && x < b[l] {
                x
            } else {
                0.5 * (a[l] + b[l])
            }
        });
        let mut done = [false; W];
        let mut root = x;
        for _ in 0..100 {
            let d = eval_poly_lanes(&c, x);
            let (fx, dfx) = (d[D], d[D + 1]);
            let zero: [bool; W] = std::array::from_fn(|l| fx[l] == 0.0);
            let keep_a: [bool; W] = std::array::from_fn(|l| (fx[l] > 0.0) == (fa[l] > 0.0));
            let na: [f64; W] = std::array::from_fn(|l| if keep_a[l] { x[l] } else { a[l] });
            let nb: [f64; W] = std::array::from_fn(|l| if keep_a[l] { b[l] } else { x[l] });
            let newton: [f64; W] = std::array::from_fn(|l| x[l] - fx[l] / dfx[l]);
            let next: [f64; W] = std::array::from_fn(|l| {
                let inside = (newton[l] > na[l]) & (newton[l] < nb[l]);
                if inside {
                    newton[l]
                } else {
                    0.5 * (na[l] + nb[l])
                }
            });
            let stop: [bool; W] = std::array::from_fn(|l| {
                ((next[l] - x[l]).abs() <= tol[l]) | (nb[l] - na[l] <= tol[l])
            });
            // A live lane that stops keeps x (f = 0) or next; the others go on from next.
            let go_on: [bool; W] = std::array::from_fn(|l| !done[l] & !zero[l] & !stop[l]);
            root = std::array::from_fn(|l| {
                let hit = if zero[l] { x[l] } else { next[l] };
                if !done[l] & (zero[l] | stop[l]) {
                    hit
                } else {
                    root[l]
                }
            });
            a = std::array::from_fn(|l| if go_on[l] { na[l] } else { a[l] });
            b = std::array::from_fn(|l| if go_on[l] { nb[l] } else { b[l] });
            x = std::array::from_fn(|l| if go_on[l] { next[l] } else { x[l] });
            done = std::array::from_fn(|l| done[l] | zero[l] | stop[l]);
            if done.iter().all(|&d| d) {
                break;
            }
        }
        for (l, r) in out.iter_mut().enumerate() {
            *r = if done[l] { root[l] } else { x[l] };
        }
    }
}

/// Roots of `f` in `[0, h]`, where `f` is monotone between consecutive `breaks` (ascending,
/// from `0` to `h`): written to `out`, returns their count (at most `N`). A root that needs a
/// search is handed to `search(slot, a, b, f(a), f(b))` (for [`bracketed_roots`]) and its
/// `out[slot]` left for the caller to fill.
///
/// A break where `|f| <= zero` (the rounding level of `f`, see [`rounding_level`]) is taken
/// as the root of both intervals it bounds, without a search: `f` is monotone there, so a root
/// of `f` within them lies where `|f|` stays below `zero`, and the quantity whose derivative
/// `f` is differs there from its value at the break by at most `zero · h`, below rounding.
/// (Such breaks are the rest conditions `q̇ = q̈ = 0` at the trajectory ends, where the fitted
/// `f` is rounding noise of either sign: searching its spurious sign change near a multiple
/// root took ~30 Newton or bisection steps.)
pub(super) fn monotone_roots<const N: usize>(
    f: impl Fn(f64) -> f64,
    breaks: &[f64],
    zero: f64,
    out: &mut [f64; N],
    mut search: impl FnMut(usize, f64, f64, f64, f64),
) -> usize {
    let mut n = 0;
    let mut fa = f(breaks[0]);
    for w in breaks.windows(2) {
        let fb = f(w[1]);
        if n < N {
            if fa.abs() <= zero {
                out[n] = w[0];
                n += 1;
            } else if (fa > 0.0) != (fb > 0.0) && fb.abs() > zero {
                search(n, w[0], w[1], fa, fb);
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
pub(super) fn rounding_level(a: &[f64], h: f64) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
