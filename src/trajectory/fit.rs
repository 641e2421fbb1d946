//! The fit of [`super::QuinticBSpline`] (paper eq. 36-44) for `L` trajectories at once, one per
//! lane: knots, the basis derivatives ([`super::basis`]) at the via times, the banded
//! collocation matrix, its LU with partial pivoting, the solve and the span Taylor
//! coefficients; and the fit's inputs: the [`BoundaryConditions`] and the checks of the via
//! times and values that the callers run before it.
//!
//! Every lane has the same matrix structure and its own times, so each step is a plain loop
//! over `[f64; L]` arrays that the compiler turns into SIMD instructions (in the dispatched
//! AVX-512/AVX2 code of [`super::lanes`] for `L = 8`). Pivoting differs between lanes: the row
//! interchanges are per-lane selects. The lanes do the operations of the one-trajectory fit
//! (`L = 1`, what [`super::QuinticBSpline::refit`] runs) in the same order, without fused
//! multiply-adds, so a lane's result is that fit's bit for bit (tested).

use super::basis::{DEGREE, N_COEF, V, basis_derivatives, mul, reciprocal_differences, zip};
use crate::error::{Error, Result};

/// Start and end velocity and acceleration of every joint (paper eq. 40), with respect to
/// physical time. The paper (and the default) uses zero for all four.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryConditions {
    /// Joint velocities at `t_0` [rad/s], length `n`.
    pub start_velocity: Vec<f64>,
    /// Joint accelerations at `t_0` [rad/s²], length `n`.
    pub start_acceleration: Vec<f64>,
    /// Joint velocities at `t_m` [rad/s], length `n`.
    pub end_velocity: Vec<f64>,
    /// Joint accelerations at `t_m` [rad/s²], length `n`.
    pub end_acceleration: Vec<f64>,
}

impl BoundaryConditions {
    /// Rest at both ends (`q̇ = q̈ = 0`) for `n` joints: the paper's choice.
    pub fn zero(n: usize) -> Self {
        Self {
            start_velocity: vec![0.0; n],
            start_acceleration: vec![0.0; n],
            end_velocity: vec![0.0; n],
            end_acceleration: vec![0.0; n],
        }
    }

    /// Checks that each vector has length `n` and holds finite numbers.
    pub fn validate(&self, n: usize) -> Result<()> {
        for (name, v) in [
            ("start_velocity", &self.start_velocity),
            ("start_acceleration", &self.start_acceleration),
            ("end_velocity", &self.end_velocity),
            ("end_acceleration", &self.end_acceleration),
        ] {
            check_finite(name, v, n)?;
        }
        Ok(())
    }
}

/// Checks length `n` and finiteness of `v`, naming `name` in the error.
pub(crate) fn check_finite(name: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::invalid(
            name,
            format!("expected {n} values, got {}", v.len()),
        ));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(Error::invalid(
            format!("{name}[{i}]"),
            format!("not a finite number ({})", v[i]),
        ));
    }
    Ok(())
}

/// Checks via times for a fit: at least 2, finite and strictly increasing (the error names
/// the first offending entry).
pub(crate) fn check_times(times: &[f64]) -> Result<()> {
    if times.len() < 2 {
        return Err(Error::invalid(
            "times",
            format!("at least 2 via times are needed, got {}", times.len()),
        ));
    }
    for (j, w) in times.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(Error::invalid(
                format!("times[{}]", j + 1),
                format!(
                    "times must be finite and strictly increasing ({} after {})",
                    w[1], w[0]
                ),
            ));
        }
    }
    Ok(())
}

/// `a - l·b` (not fused: the rounding of the one-trajectory code).
#[inline(always)]
fn sub_mul<const L: usize>(a: V<L>, l: V<L>, b: V<L>) -> V<L> {
    std::array::from_fn(|k| a[k] - l[k] * b[k])
}

/// LU factorisation with partial pivoting of `L` banded square matrices of one structure
/// (`kl` sub-, `ku` super-diagonals), one per lane, stored densely but eliminated only inside
/// the band; the row interchanges are applied to the right-hand sides during the solve, as in
/// LAPACK `gbtrf`/`gbtrs`, so the upper factor has bandwidth `kl + ku`. Reusable:
/// [`BandedLu::reset`] keeps the allocation. `BandedLu` (one lane) has the plain `f64` API
/// ([`BandedLu::set`], [`BandedLu::factor`], [`BandedLu::solve`]).
#[derive(Clone, Debug, Default)]
pub struct BandedLu<const L: usize = 1> {
    n: usize,
    kl: usize,
    ku: usize,
    a: Vec<V<L>>,
    /// Pivot row of each column, per lane.
    piv: Vec<[usize; L]>,
}

impl<const L: usize> BandedLu<L> {
    /// Clears to `n × n` zero matrices with the given bandwidths (no allocation if the
    /// capacity suffices).
    pub fn reset(&mut self, n: usize, kl: usize, ku: usize) {
        self.n = n;
        self.kl = kl;
        self.ku = ku;
        self.a.clear();
        self.a.resize(n * n, [0.0; L]);
        self.piv.clear();
        self.piv.resize(n, [0; L]);
    }

    /// Sets entry `(i, j)` of every lane, which must lie inside the band.
    #[inline(always)]
    pub fn set_lanes(&mut self, i: usize, j: usize, v: V<L>) {
        debug_assert!(
            j + self.kl >= i && j <= i + self.ku,
            "entry outside the band"
        );
        self.a[i * self.n + j] = v;
    }

    /// Factorises in place; per lane, whether every pivot is non-zero and finite (a lane
    /// without is singular and its factors are meaningless).
    #[inline(always)]
    pub fn factor_lanes(&mut self) -> [bool; L] {
        let (n, kl) = (self.n, self.kl);
        let width = self.kl + self.ku;
        let a = &mut self.a;
        let mut ok = [true; L];
        for k in 0..n {
            let last_row = (k + kl).min(n - 1);
            let last_col = (k + width).min(n - 1);
            // The first row of largest |a[i][k]| (strictly larger replaces).
            let mut p = [k; L];
            let mut pivot = a[k * n + k];
            for i in k + 1..=last_row {
                let v = a[i * n + k];
                for l in 0..L {
                    if v[l].abs() > pivot[l].abs() {
                        (p[l], pivot[l]) = (i, v[l]);
                    }
                }
            }
            self.piv[k] = p;
            for l in 0..L {
                ok[l] &= pivot[l] != 0.0 && pivot[l].is_finite();
            }
            for i in k + 1..=last_row {
                let swap: [bool; L] = std::array::from_fn(|l| p[l] == i);
                if swap.contains(&true) {
                    for j in k..=last_col {
                        let (x, y) = (a[k * n + j], a[i * n + j]);
                        a[k * n + j] = std::array::from_fn(|l| if swap[l] { y[l] } else { x[l] });
                        a[i * n + j] = std::array::from_fn(|l| if swap[l] { x[l] } else { y[l] });
                    }
                }
            }
            let inv = pivot.map(|x| 1.0 / x);
            for i in k + 1..=last_row {
                let f = mul(a[i * n + k], inv);
                a[i * n + k] = f;
                if f.iter().any(|&x| x != 0.0) {
                    for j in k + 1..=last_col {
                        let (x, u) = (a[i * n + j], a[k * n + j]);
                        // A zero multiplier leaves the row as it is (the one-lane code skips it).
                        let y = sub_mul(x, f, u);
                        a[i * n + j] =
                            std::array::from_fn(|l| if f[l] != 0.0 { y[l] } else { x[l] });
                    }
                }
            }
        }
        ok
    }

    /// Solves `A X = B` in place per lane for `nrhs` right-hand sides; `b` is `n × nrhs`,
    /// row-major.
    #[inline(always)]
    pub fn solve_lanes(&self, b: &mut [V<L>], nrhs: usize) {
        let (n, kl) = (self.n, self.kl);
        let width = self.kl + self.ku;
        let a = &self.a;
        for k in 0..n {
            let p = self.piv[k];
            for i in k + 1..=(k + kl).min(n - 1) {
                let swap: [bool; L] = std::array::from_fn(|l| p[l] == i);
                if swap.contains(&true) {
                    for c in 0..nrhs {
                        let (x, y) = (b[k * nrhs + c], b[i * nrhs + c]);
                        b[k * nrhs + c] =
                            std::array::from_fn(|l| if swap[l] { y[l] } else { x[l] });
                        b[i * nrhs + c] =
                            std::array::from_fn(|l| if swap[l] { x[l] } else { y[l] });
                    }
                }
            }
            for i in k + 1..=(k + kl).min(n - 1) {
                let f = a[i * n + k];
                for c in 0..nrhs {
                    b[i * nrhs + c] = sub_mul(b[i * nrhs + c], f, b[k * nrhs + c]);
                }
            }
        }
        for k in (0..n).rev() {
            for j in k + 1..=(k + width).min(n - 1) {
                let u = a[k * n + j];
                for c in 0..nrhs {
                    b[k * nrhs + c] = sub_mul(b[k * nrhs + c], u, b[j * nrhs + c]);
                }
            }
            let inv = a[k * n + k].map(|x| 1.0 / x);
            for c in 0..nrhs {
                b[k * nrhs + c] = mul(b[k * nrhs + c], inv);
            }
        }
    }
}

impl BandedLu {
    /// Sets entry `(i, j)`, which must lie inside the band.
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.set_lanes(i, j, [v]);
    }

    /// Factorises in place. Fails if a pivot is exactly zero or not finite (singular matrix).
    pub fn factor(&mut self) -> crate::error::Result<()> {
        if self.factor_lanes()[0] {
            Ok(())
        } else {
            Err(singular())
        }
    }

    /// Solves `A X = B` in place for `nrhs` right-hand sides; `b` is `n × nrhs`, row-major
    /// (allocating a copy: the fit itself uses [`BandedLu::solve_lanes`]).
    pub fn solve(&self, b: &mut [f64], nrhs: usize) {
        let mut lanes: Vec<[f64; 1]> = b.iter().map(|&x| [x]).collect();
        self.solve_lanes(&mut lanes, nrhs);
        b.copy_from_slice(lanes.as_flattened());
    }
}

/// The error of a fit whose collocation matrix is singular.
pub(super) fn singular() -> crate::error::Error {
    crate::error::Error::invalid(
        "times",
        "the spline collocation matrix is singular (coincident or non-finite times)",
    )
}

/// The fit of `L` splines of `n` joints through the same via points at their own times, with
/// its results: knots, control points and span coefficients per lane.
#[derive(Clone, Debug, Default)]
pub struct LaneFit<const L: usize> {
    /// Knot vector \[s\], `m + 11` values (`[t_0 ×6, t_1, …, t_{m-1}, t_m ×6]`).
    pub(crate) knots: Vec<V<L>>,
    /// Control points, `(m + 5) × n` row-major \[rad\].
    pub(crate) ctrl: Vec<V<L>>,
    /// Taylor coefficients at each span start, `m × n × N_COEF` (span, joint, power).
    pub(crate) coef: Vec<V<L>>,
    lu: BandedLu<L>,
    /// Reciprocal knot differences (see [`reciprocal_differences`]).
    inv: Vec<V<L>>,
    /// Basis derivatives at each span start (`m` entries).
    span_ders: Vec<[[V<L>; N_COEF]; N_COEF]>,
}

impl<const L: usize> LaneFit<L> {
    /// Fits every lane through `via` (`(m+1) × n` row-major \[rad\], the same for all lanes) at
    /// the lane's `times` (`m + 1` rows, strictly increasing finite values per lane \[s\], as
    /// checked by the caller; `m >= 1`) with the boundary conditions `bc` (eq. 40, checked by
    /// the caller). Per lane, whether the collocation matrix was regular (otherwise that lane's
    /// results are meaningless).
    #[inline(always)]
    pub fn fit(
        &mut self,
        times: &[V<L>],
        via: &[f64],
        n: usize,
        bc: &BoundaryConditions,
    ) -> [bool; L] {
        let m = times.len() - 1;
        self.knots.clear();
        self.knots.extend(std::iter::repeat_n(times[0], DEGREE + 1));
        self.knots.extend_from_slice(&times[1..m]);
        self.knots.extend(std::iter::repeat_n(times[m], DEGREE + 1));

        // Collocation matrix (eq. 39, 40, 42), banded with 3 sub- and 3 super-diagonals.
        let size = m + DEGREE;
        self.lu.reset(size, 3, 3);
        reciprocal_differences(&self.knots, &mut self.inv);
        // Basis derivatives at each span start t_j (span j+5); they give the start rows, the
        // interpolation rows and, after the solve, the span polynomials.
        self.span_ders.clear();
        self.span_ders.resize(m, [[[0.0; L]; N_COEF]; N_COEF]);
        for (span, ders) in self.span_ders.iter_mut().enumerate() {
            basis_derivatives(&self.knots, &self.inv, span + DEGREE, times[span], ders);
        }
        let put_row = |lu: &mut BandedLu<L>, row: usize, first_col: usize, vals: &[V<L>]| {
            for (r, &v) in vals.iter().enumerate() {
                let col = first_col + r;
                // Entries outside the band are zero in exact arithmetic (basis functions that
                // vanish at the row's time).
                if col < size && col + 3 >= row && col <= row + 3 {
                    lu.set_lanes(row, col, v);
                }
            }
        };
        for (row, d) in self.span_ders[0].iter().take(3).enumerate() {
            put_row(&mut self.lu, row, 0, d);
        }
        for (j, ders) in self.span_ders.iter().enumerate().skip(1) {
            put_row(&mut self.lu, j + 2, j, &ders[0]);
        }
        let mut ders = [[[0.0; L]; N_COEF]; N_COEF];
        let last_span = m + DEGREE - 1;
        basis_derivatives(&self.knots, &self.inv, last_span, times[m], &mut ders);
        for (row, order) in [(m + 2, 2), (m + 3, 1), (m + 4, 0)] {
            put_row(&mut self.lu, row, m - 1, &ders[order]);
        }
        let ok = self.lu.factor_lanes();

        // Right-hand sides, one column per joint, in the row order above.
        let ctrl = &mut self.ctrl;
        ctrl.clear();
        ctrl.resize(size * n, [0.0; L]);
        let rows = |dst: &mut [V<L>], src: &[f64]| {
            for (d, &s) in dst.iter_mut().zip(src) {
                *d = [s; L];
            }
        };
        rows(&mut ctrl[..n], &via[..n]);
        rows(&mut ctrl[n..2 * n], &bc.start_velocity);
        rows(&mut ctrl[2 * n..3 * n], &bc.start_acceleration);
        rows(&mut ctrl[3 * n..(m + 2) * n], &via[n..m * n]);
        rows(&mut ctrl[(m + 2) * n..(m + 3) * n], &bc.end_acceleration);
        rows(&mut ctrl[(m + 3) * n..(m + 4) * n], &bc.end_velocity);
        rows(&mut ctrl[(m + 4) * n..], &via[m * n..]);
        self.lu.solve_lanes(ctrl, n);

        // Per-span Taylor coefficients at the span start: c_k = q^(k)(t_j) / k!.
        const INV_FACT: [f64; N_COEF] = [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0];
        self.coef.clear();
        self.coef.resize(m * n * N_COEF, [0.0; L]);
        for (span, ders) in self.span_ders.iter().enumerate() {
            for joint in 0..n {
                let c = &mut self.coef[(span * n + joint) * N_COEF..][..N_COEF];
                for (k, ck) in c.iter_mut().enumerate() {
                    let mut acc = [0.0; L];
                    for (r, &d) in ders[k].iter().enumerate() {
                        let t = mul(d, self.ctrl[(span + r) * n + joint]);
                        acc = zip(acc, t, |x, y| x + y);
                    }
                    *ck = acc.map(|x| x * INV_FACT[k]);
                }
            }
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::QuinticBSpline;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn banded_lu_solves_a_pivoting_system() {
        // Needs pivoting: zero on the first diagonal entry.
        let a = [
            [0.0, 2.0, 1.0, 0.0],
            [1.0, 1.0, 0.0, 3.0],
            [4.0, 0.5, 2.0, 1.0],
            [0.0, 1.0, 5.0, 2.0],
        ];
        let mut lu = BandedLu::default();
        lu.reset(4, 2, 3);
        for (i, row) in a.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if j + 2 >= i {
                    lu.set(i, j, v);
                }
            }
        }
        lu.factor().unwrap();
        let x = [1.0, -2.0, 0.5, 3.0, 2.0, 1.0, -1.0, 0.25];
        let mut b = [0.0; 8];
        for i in 0..4 {
            for c in 0..2 {
                b[i * 2 + c] = (0..4).map(|j| a[i][j] * x[j * 2 + c]).sum();
            }
        }
        lu.solve(&mut b, 2);
        for (bi, xi) in b.iter().zip(x) {
            assert!((bi - xi).abs() < 1e-12, "{bi} vs {xi}");
        }
    }

    /// Each lane of a lane fit is the one-trajectory fit of its times bit for bit (knots,
    /// control points, coefficients), with pivots that differ between lanes (short and long
    /// first intervals), and a singular lane (coincident times) flagged without spoiling the
    /// others.
    #[test]
    fn lanes_are_the_one_trajectory_fit_bit_for_bit() {
        const L: usize = 8;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
        for (n, m) in [(1, 1), (3, 4), (6, 5), (8, 31)] {
            let via: Vec<f64> = (0..(m + 1) * n)
                .map(|_| rng.random_range(-2.0..2.0))
                .collect();
            let mut bc = BoundaryConditions::zero(n);
            bc.start_velocity
                .iter_mut()
                .for_each(|v| *v = rng.random_range(-1.0..1.0));
            bc.end_acceleration
                .iter_mut()
                .for_each(|v| *v = rng.random_range(-1.0..1.0));
            let mut times = vec![[0.0; L]; m + 1];
            for l in 0..L {
                let mut t = rng.random_range(-1.0..1.0);
                times[0][l] = t;
                for row in times.iter_mut().skip(1) {
                    // Lane 0: very short intervals, lane 1: very long ones.
                    let d = match l {
                        0 => 0.01,
                        1 => 50.0,
                        _ => rng.random_range(0.05..8.0),
                    };
                    t += d;
                    row[l] = t;
                }
            }
            // Lane 7 singular when there is a middle time to collapse.
            if m >= 2 {
                times[1][7] = times[0][7];
            }
            let mut fit = LaneFit::<L>::default();
            let regular = fit.fit(&times, &via, n, &bc);
            for l in 0..L {
                let t: Vec<f64> = times.iter().map(|row| row[l]).collect();
                if m >= 2 && l == 7 {
                    assert!(!regular[l]);
                    assert!(QuinticBSpline::new(&t, &via, n, &bc).is_err());
                    continue;
                }
                assert!(regular[l], "lane {l}");
                let s = QuinticBSpline::new(&t, &via, n, &bc).unwrap();
                let mut from_lanes = QuinticBSpline::with_joints(n);
                from_lanes.set_from_lanes(&fit, l, &t);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                assert_eq!(bits(s.knots()), bits(from_lanes.knots()));
                assert_eq!(bits(s.control_points()), bits(from_lanes.control_points()));
                for span in 0..m {
                    for j in 0..n {
                        let (a, b) = (
                            s.span_coefficients(span, j),
                            from_lanes.span_coefficients(span, j),
                        );
                        assert_eq!(bits(a), bits(b), "lane {l} span {span} joint {j}");
                    }
                }
            }
        }
    }
}
