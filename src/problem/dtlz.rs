//! DTLZ2 (Deb, Thiele, Laumanns & Zitzler 2002), scalable in the number of objectives `M`, with
//! a sample of its true front (the positive orthant of the unit sphere) for IGD.
//!
//! With `x ∈ [0,1]^n`, `n = M - 1 + k` (`k = 10` by default) and
//! `g = Σ_{i=M}^{n} (x_i - 0.5)²` (1-based indices):
//! `f_1 = (1+g) Π_{j=1}^{M-1} cos(x_j π/2)`,
//! `f_m = (1+g) Π_{j=1}^{M-m} cos(x_j π/2) · sin(x_{M-m+1} π/2)` for `m = 2..M`.
//! The true front is `g = 0`: `Σ f_m² = 1`, `f_m >= 0`.
//!
//! ## References
//! K. Deb, L. Thiele, M. Laumanns, E. Zitzler, "Scalable multi-objective optimization test
//! problems", CEC 2002, doi:10.1109/CEC.2002.1007032.

use std::f64::consts::FRAC_PI_2;

use super::Problem;
use crate::error::{Error, Result};

/// DTLZ2 with `M` objectives, no constraints.
#[derive(Clone, Debug)]
pub struct Dtlz2 {
    n_objectives: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Dtlz2 {
    /// The standard 3-objective instance with 12 variables (`k = 10`).
    pub fn three() -> Self {
        Self::new(3, 12).expect("standard sizes are valid")
    }

    /// `n_objectives >= 2` objectives and `n_vars >= n_objectives` variables.
    pub fn new(n_objectives: usize, n_vars: usize) -> Result<Self> {
        if n_objectives < 2 {
            return Err(Error::invalid(
                "n_objectives",
                format!("{n_objectives} (DTLZ2 needs at least 2)"),
            ));
        }
        if n_vars < n_objectives {
            return Err(Error::invalid(
                "n_vars",
                format!("{n_vars} (DTLZ2 needs at least n_objectives = {n_objectives})"),
            ));
        }
        Ok(Self {
            n_objectives,
            lower: vec![0.0; n_vars],
            upper: vec![1.0; n_vars],
        })
    }

    /// Points of the true front (`count × M`, row-major): the simplex lattice with `divisions`
    /// steps per objective (Das & Dennis 1998; `C(divisions + M - 1, M - 1)` points) projected
    /// radially onto the unit sphere.
    pub fn true_front(&self, divisions: usize) -> Vec<f64> {
        let m = self.n_objectives;
        let h = divisions.max(1);
        let mut out = Vec::new();
        let mut current = vec![0usize; m];
        lattice(&mut current, 0, h, &mut |p| {
            let norm = p.iter().map(|&a| (a * a) as f64).sum::<f64>().sqrt();
            out.extend(p.iter().map(|&a| a as f64 / norm));
        });
        out
    }
}

/// Calls `emit` with every vector of `m` non-negative integers summing to `left + Σ fixed`.
fn lattice(current: &mut [usize], pos: usize, left: usize, emit: &mut impl FnMut(&[usize])) {
    if pos == current.len() - 1 {
        current[pos] = left;
        emit(current);
        return;
    }
    for a in 0..=left {
        current[pos] = a;
        lattice(current, pos + 1, left - a, emit);
    }
}

impl Problem for Dtlz2 {
    type Workspace = ();

    fn name(&self) -> &str {
        "dtlz2"
    }
    fn n_vars(&self) -> usize {
        self.lower.len()
    }
    fn n_objectives(&self) -> usize {
        self.n_objectives
    }
    fn lower_bounds(&self) -> &[f64] {
        &self.lower
    }
    fn upper_bounds(&self) -> &[f64] {
        &self.upper
    }
    fn workspace(&self) {}

    fn evaluate(&self, x: &[f64], _: &mut (), objectives: &mut [f64], _: &mut [f64]) {
        let m = self.n_objectives;
        let g: f64 = x[m - 1..].iter().map(|xi| (xi - 0.5) * (xi - 0.5)).sum();
        for (idx, f) in objectives.iter_mut().enumerate() {
            // objective idx + 1: cos over x_1..x_{M-1-idx}, times sin(x_{M-idx}) unless idx = 0
            let mut v = 1.0 + g;
            for xj in &x[..m - 1 - idx] {
                v *= (xj * FRAC_PI_2).cos();
            }
            if idx > 0 {
                v *= (x[m - 1 - idx] * FRAC_PI_2).sin();
            }
            *f = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values_and_front() {
        let p = Dtlz2::three();
        let mut f = [0.0; 3];
        // x1 = x2 = 0, tail at 0.5: (1, 0, 0)
        let mut x = vec![0.5; 12];
        x[0] = 0.0;
        x[1] = 0.0;
        p.evaluate(&x, &mut (), &mut f, &mut []);
        assert!((f[0] - 1.0).abs() < 1e-15 && f[1].abs() < 1e-15 && f[2].abs() < 1e-15);
        // x1 = 1: f3 = 1 (pole)
        x[0] = 1.0;
        p.evaluate(&x, &mut (), &mut f, &mut []);
        assert!((f[2] - 1.0).abs() < 1e-15 && f[0].abs() < 1e-15);
        // x1 = x2 = 0.5, tail 0: g = 10 · 0.25 = 2.5; f = 3.5 (1/2, 1/2, 1/sqrt2)
        let mut y = vec![0.0; 12];
        y[0] = 0.5;
        y[1] = 0.5;
        p.evaluate(&y, &mut (), &mut f, &mut []);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        for (a, b) in f.iter().zip([3.5 * s * s, 3.5 * s * s, 3.5 * s]) {
            assert!((a - b).abs() < 1e-12, "{f:?}");
        }
        // random decision vectors with g = 0 lie on the sphere
        let front = p.true_front(12);
        assert_eq!(front.len() / 3, 13 * 14 / 2);
        for q in front.chunks(3) {
            assert!((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(q.iter().all(|&v| v >= 0.0));
        }
        assert!(Dtlz2::new(1, 5).is_err());
        assert!(Dtlz2::new(3, 2).is_err());
    }
}
