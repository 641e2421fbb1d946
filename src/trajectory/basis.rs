//! The quintic B-spline's basis (paper eq. 34 and 41): its degree, the coefficients of a span
//! polynomial, and the basis functions' derivatives by the de Boor–Cox recurrence (The NURBS
//! Book A2.3), per lane of `L` knot vectors. What [`super::fit`] builds the collocation
//! system from and [`super::poly`] evaluates.

/// Degree of the spline (quintic).
pub const DEGREE: usize = 5;
/// Coefficients per span polynomial (`DEGREE + 1`).
pub const N_COEF: usize = DEGREE + 1;

/// One value per lane.
pub(super) type V<const L: usize> = [f64; L];

#[inline(always)]
pub(super) fn zip<const L: usize>(a: V<L>, b: V<L>, f: impl Fn(f64, f64) -> f64) -> V<L> {
    std::array::from_fn(|l| f(a[l], b[l]))
}
#[inline(always)]
pub(super) fn mul<const L: usize>(a: V<L>, b: V<L>) -> V<L> {
    zip(a, b, |x, y| x * y)
}
#[inline(always)]
pub(super) fn sub<const L: usize>(a: V<L>, b: V<L>) -> V<L> {
    zip(a, b, |x, y| x - y)
}
/// Derivatives 0..=5 of the six degree-5 basis functions `N_{span-5..=span}` at `u`, using the
/// polynomial pieces of knot span `span` (`knots[span] <= u <= knots[span+1]`, evaluated also at
/// the span's ends), per lane. `ders[k][r]` is `d^k N_{span-5+r} / du^k`. The NURBS Book,
/// algorithm A2.3 (the de Boor–Cox recurrence eq. 34 and its derivatives eq. 41 with the
/// factor `(k-l+1)`).
///
/// Every division of A2.3 is by a knot difference; `inv` holds their reciprocals
/// (`inv[a·N_COEF + d] = 1 / (knots[a+d] - knots[a])`, see [`reciprocal_differences`]), so the
/// evaluation itself is division-free.
#[inline(always)]
pub fn basis_derivatives<const L: usize>(
    knots: &[V<L>],
    inv: &[V<L>],
    span: usize,
    u: V<L>,
    ders: &mut [[V<L>; N_COEF]; N_COEF],
) {
    const P: usize = DEGREE;
    let zero = [0.0; L];
    let mut ndu = [[zero; N_COEF]; N_COEF];
    let mut left = [zero; N_COEF];
    let mut right = [zero; N_COEF];
    ndu[0][0] = [1.0; L];
    for j in 1..=P {
        left[j] = sub(u, knots[span + 1 - j]);
        right[j] = sub(knots[span + j], u);
        let mut saved = zero;
        for r in 0..j {
            // Lower triangle: reciprocal of knots[span+r+1] - knots[span+1-j+r] (= right+left).
            ndu[j][r] = inv[(span + 1 + r - j) * N_COEF + j];
            let temp = mul(ndu[r][j - 1], ndu[j][r]);
            ndu[r][j] = std::array::from_fn(|l| saved[l] + right[r + 1][l] * temp[l]);
            saved = mul(left[j - r], temp);
        }
        ndu[j][j] = saved;
    }
    for j in 0..=P {
        ders[0][j] = ndu[j][P];
    }
    let mut a = [[zero; N_COEF]; 2];
    for r in 0..=P {
        let (mut s1, mut s2) = (0usize, 1usize);
        a[0][0] = [1.0; L];
        for k in 1..=P {
            let mut d = zero;
            let rk = r as isize - k as isize;
            let pk = P - k;
            if r >= k {
                let rk = rk as usize;
                a[s2][0] = mul(a[s1][0], ndu[pk + 1][rk]);
                d = mul(a[s2][0], ndu[rk][pk]);
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r <= pk + 1 { k - 1 } else { P - r };
            for j in j1..=j2 {
                let idx = (rk + j as isize) as usize;
                a[s2][j] = mul(sub(a[s1][j], a[s1][j - 1]), ndu[pk + 1][idx]);
                let t = mul(a[s2][j], ndu[idx][pk]);
                d = zip(d, t, |x, y| x + y);
            }
            if r <= pk {
                a[s2][k] = mul(a[s1][k - 1].map(|x| -x), ndu[pk + 1][r]);
                let t = mul(a[s2][k], ndu[r][pk]);
                d = zip(d, t, |x, y| x + y);
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut f = P as f64;
    for (k, row) in ders.iter_mut().enumerate().skip(1) {
        for v in row.iter_mut() {
            *v = v.map(|x| x * f);
        }
        f *= (P - k) as f64;
    }
}

/// Fills `inv[a·N_COEF + d] = 1 / (knots[a+d] - knots[a])` for `d = 1..=DEGREE` per lane (0
/// where the difference is not positive or beyond the end: never used as a divisor by a
/// non-empty span).
#[inline(always)]
pub fn reciprocal_differences<const L: usize>(knots: &[V<L>], inv: &mut Vec<V<L>>) {
    inv.clear();
    inv.resize(knots.len() * N_COEF, [0.0; L]);
    for a in 0..knots.len() {
        for d in 1..=DEGREE {
            if let Some(&k) = knots.get(a + d) {
                let diff = sub(k, knots[a]);
                inv[a * N_COEF + d] = diff.map(|x| if x > 0.0 { 1.0 / x } else { 0.0 });
            }
        }
    }
}
