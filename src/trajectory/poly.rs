//! Polynomials in a span's local time `s` \[s\], `p(s) = Σ_k a_k s^k` (the span pieces of the
//! spline, [`super::QuinticBSpline::span_coefficients`], and their derivatives): derivative
//! evaluation, coefficients, rounding levels, Bernstein bounds on an interval, and the roots that the
//! kinematic maxima need (closed-form quadratic, bracketed Newton, monotone pieces).

use super::bspline::N_COEF;

/// Value and first three derivatives of `Σ c_k s^k` at `s` (Horner).
#[inline]
pub fn eval_poly(c: &[f64; N_COEF], s: f64) -> [f64; 4] {
    let q = ((((c[5] * s + c[4]) * s + c[3]) * s + c[2]) * s + c[1]) * s + c[0];
    let qd = (((5.0 * c[5] * s + 4.0 * c[4]) * s + 3.0 * c[3]) * s + 2.0 * c[2]) * s + c[1];
    let qdd = ((20.0 * c[5] * s + 12.0 * c[4]) * s + 6.0 * c[3]) * s + 2.0 * c[2];
    let qddd = (60.0 * c[5] * s + 24.0 * c[4]) * s + 6.0 * c[3];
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
pub(super) fn monotone_roots<const N: usize>(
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
