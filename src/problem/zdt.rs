//! The ZDT two-objective test problems (Zitzler, Deb & Thiele 2000): ZDT1, ZDT2, ZDT3, ZDT4 and
//! ZDT6, with samples of their true Pareto fronts for IGD.
//!
//! All have the form `f1 = f1(x1)`, `f2 = g(x2..xn) · h(f1, g)`; the true front is `g = 1`.
//!
//! | problem | n | bounds | `f1` | `g` | `h` |
//! |---|---|---|---|---|---|
//! | ZDT1 | 30 | \[0,1\] | `x1` | `1 + 9 Σ_{i≥2} x_i / (n-1)` | `1 - sqrt(f1/g)` |
//! | ZDT2 | 30 | \[0,1\] | `x1` | as ZDT1 | `1 - (f1/g)²` |
//! | ZDT3 | 30 | \[0,1\] | `x1` | as ZDT1 | `1 - sqrt(f1/g) - (f1/g) sin(10π f1)` |
//! | ZDT4 | 10 | x1 ∈ \[0,1\], x_i ∈ [-5,5] | `x1` | `1 + 10(n-1) + Σ_{i≥2} (x_i² - 10 cos(4π x_i))` | as ZDT1 |
//! | ZDT6 | 10 | \[0,1\] | `1 - exp(-4x1) sin⁶(6π x1)` | `1 + 9 (Σ_{i≥2} x_i / (n-1))^0.25` | as ZDT2 |
//!
//! ## References
//! E. Zitzler, K. Deb, L. Thiele, "Comparison of multiobjective evolutionary algorithms:
//! empirical results", *Evol. Comput.* 8 (2000) 173–195, doi:10.1162/106365600568202.

use std::f64::consts::PI;

use super::Problem;
use crate::error::{Error, Result};
use crate::pareto::NonDominated;

/// Which ZDT problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZdtKind {
    /// Convex front `f2 = 1 - sqrt(f1)`.
    Zdt1,
    /// Concave front `f2 = 1 - f1²`.
    Zdt2,
    /// Disconnected front (five pieces of `1 - sqrt(f1) - f1 sin(10π f1)`).
    Zdt3,
    /// ZDT1's front behind 21⁹ local fronts (Rastrigin-like `g`).
    Zdt4,
    /// Concave, non-uniformly distributed front `f2 = 1 - f1²`, `f1 ∈ [0.2807753191, 1]`.
    Zdt6,
}

impl ZdtKind {
    /// All five, in order.
    pub const ALL: [ZdtKind; 5] = [
        ZdtKind::Zdt1,
        ZdtKind::Zdt2,
        ZdtKind::Zdt3,
        ZdtKind::Zdt4,
        ZdtKind::Zdt6,
    ];
}

/// A ZDT problem: 2 objectives, no constraints.
#[derive(Clone, Debug)]
pub struct Zdt {
    kind: ZdtKind,
    name: &'static str,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// Smallest `f1` on ZDT6's front: the minimum of `1 - exp(-4 x1) sin⁶(6π x1)`, at
/// `x1 ≈ 0.08146`, just before `sin⁶` reaches 1.
const ZDT6_F1_MIN: f64 = 0.280_775_319_1;

impl Zdt {
    /// The problem with its standard number of variables (30 for ZDT1-3, 10 for ZDT4 and ZDT6).
    pub fn new(kind: ZdtKind) -> Self {
        let n = match kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt2 | ZdtKind::Zdt3 => 30,
            ZdtKind::Zdt4 | ZdtKind::Zdt6 => 10,
        };
        Self::with_vars(kind, n).expect("standard sizes are valid")
    }

    /// The problem with `n >= 2` variables.
    pub fn with_vars(kind: ZdtKind, n: usize) -> Result<Self> {
        if n < 2 {
            return Err(Error::invalid(
                "n_vars",
                format!("{n} (ZDT needs at least 2)"),
            ));
        }
        let mut lower = vec![0.0; n];
        let mut upper = vec![1.0; n];
        if kind == ZdtKind::Zdt4 {
            lower[1..].iter_mut().for_each(|l| *l = -5.0);
            upper[1..].iter_mut().for_each(|u| *u = 5.0);
        }
        let name = match kind {
            ZdtKind::Zdt1 => "zdt1",
            ZdtKind::Zdt2 => "zdt2",
            ZdtKind::Zdt3 => "zdt3",
            ZdtKind::Zdt4 => "zdt4",
            ZdtKind::Zdt6 => "zdt6",
        };
        Ok(Self {
            kind,
            name,
            lower,
            upper,
        })
    }

    /// Which ZDT problem this is.
    pub fn kind(&self) -> ZdtKind {
        self.kind
    }

    /// `f2` on the true front (`g = 1`) as a function of `f1`.
    fn front_f2(&self, f1: f64) -> f64 {
        match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt4 => 1.0 - f1.sqrt(),
            ZdtKind::Zdt2 | ZdtKind::Zdt6 => 1.0 - f1 * f1,
            ZdtKind::Zdt3 => 1.0 - f1.sqrt() - f1 * (10.0 * PI * f1).sin(),
        }
    }

    /// About `n` points of the true Pareto front (`n × 2`, row-major, sorted by `f1`), evenly
    /// spaced in `f1`. ZDT3's disconnected front is sampled on `[0, 1]` at ten times the density
    /// and filtered to its non-dominated points, which leaves about `n` of them.
    pub fn true_front(&self, n: usize) -> Vec<f64> {
        let n = n.max(2);
        let (lo, samples) = match self.kind {
            ZdtKind::Zdt6 => (ZDT6_F1_MIN, n),
            ZdtKind::Zdt3 => (0.0, 10 * n),
            _ => (0.0, n),
        };
        let mut f = Vec::with_capacity(2 * samples);
        for i in 0..samples {
            let f1 = lo + (1.0 - lo) * i as f64 / (samples - 1) as f64;
            f.extend_from_slice(&[f1, self.front_f2(f1)]);
        }
        if self.kind != ZdtKind::Zdt3 {
            return f;
        }
        let mut keep = Vec::new();
        NonDominated::default().filter(&f, &vec![0.0; samples], 2, &mut keep);
        keep.iter()
            .flat_map(|&i| [f[2 * i], f[2 * i + 1]])
            .collect()
    }
}

impl Problem for Zdt {
    type Workspace = ();

    fn name(&self) -> &str {
        self.name
    }
    fn n_vars(&self) -> usize {
        self.lower.len()
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn lower_bounds(&self) -> &[f64] {
        &self.lower
    }
    fn upper_bounds(&self) -> &[f64] {
        &self.upper
    }
    fn workspace(&self) {}

    fn evaluate(&self, x: &[f64], _: &mut (), objectives: &mut [f64], _: &mut [f64]) {
        let n = x.len();
        let rest = &x[1..];
        let f1 = match self.kind {
            ZdtKind::Zdt6 => 1.0 - (-4.0 * x[0]).exp() * (6.0 * PI * x[0]).sin().powi(6),
            _ => x[0],
        };
        let g = match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt2 | ZdtKind::Zdt3 => {
                1.0 + 9.0 * rest.iter().sum::<f64>() / (n - 1) as f64
            }
            ZdtKind::Zdt4 => {
                1.0 + 10.0 * (n - 1) as f64
                    + rest
                        .iter()
                        .map(|xi| xi * xi - 10.0 * (4.0 * PI * xi).cos())
                        .sum::<f64>()
            }
            ZdtKind::Zdt6 => 1.0 + 9.0 * (rest.iter().sum::<f64>() / (n - 1) as f64).powf(0.25),
        };
        let r = f1 / g;
        let h = match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt4 => 1.0 - r.sqrt(),
            ZdtKind::Zdt2 | ZdtKind::Zdt6 => 1.0 - r * r,
            ZdtKind::Zdt3 => 1.0 - r.sqrt() - r * (10.0 * PI * f1).sin(),
        };
        objectives[0] = f1;
        objectives[1] = g * h;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(p: &Zdt, x: &[f64]) -> [f64; 2] {
        let mut f = [0.0; 2];
        p.evaluate(x, &mut (), &mut f, &mut []);
        f
    }

    #[test]
    fn known_values() {
        let z1 = Zdt::new(ZdtKind::Zdt1);
        // x2.. = 0: on the front
        let mut x = vec![0.0; 30];
        x[0] = 0.25;
        assert_eq!(eval(&z1, &x), [0.25, 0.5]);
        // x = all ones: g = 10, f2 = 10 (1 - sqrt(0.1))
        let ones = vec![1.0; 30];
        let f = eval(&z1, &ones);
        assert!((f[1] - 10.0 * (1.0 - 0.1f64.sqrt())).abs() < 1e-12);
        let z2 = Zdt::new(ZdtKind::Zdt2);
        assert_eq!(eval(&z2, &x), [0.25, 1.0 - 0.0625]);
        let z3 = Zdt::new(ZdtKind::Zdt3);
        let f = eval(&z3, &x);
        assert!((f[1] - (1.0 - 0.5 - 0.25 * (2.5 * PI).sin())).abs() < 1e-12);
        // ZDT4: x_i = 0 gives the cos terms -10 each: g = 1 + 90 - 90 = 1
        let z4 = Zdt::new(ZdtKind::Zdt4);
        let mut x4 = vec![0.0; 10];
        x4[0] = 0.25;
        assert!((eval(&z4, &x4)[1] - 0.5).abs() < 1e-12);
        // a local front: x_i = 1 -> each term 1 - 10 = -9 + 10 = 1 more: g = 1 + 9 = 10
        let mut x4b = vec![1.0; 10];
        x4b[0] = 0.25;
        assert!((eval(&z4, &x4b)[1] - 10.0 * (1.0 - (0.025f64).sqrt())).abs() < 1e-9);
        let z6 = Zdt::new(ZdtKind::Zdt6);
        let mut x6 = vec![0.0; 10];
        x6[0] = 1.0 / 12.0; // sin(π/2) = 1
        let f = eval(&z6, &x6);
        let f1 = 1.0 - (-4.0f64 / 12.0).exp();
        assert!((f[0] - f1).abs() < 1e-12 && (f[1] - (1.0 - f1 * f1)).abs() < 1e-12);
    }

    /// ZDT6's `f1` at `x1` (the tail does not enter it).
    fn zdt6_f1(x1: f64) -> f64 {
        let p = Zdt::new(ZdtKind::Zdt6);
        let mut x = vec![0.0; p.n_vars()];
        x[0] = x1;
        eval(&p, &x)[0]
    }

    /// `x1` with `f1(x1) = f1` on ZDT6: `f1` falls monotonically from 1 at `x1 = 0` to its
    /// minimum near 0.0815 (found by a ternary search), and the bisection runs on that stretch.
    fn zdt6_x1(f1: f64) -> f64 {
        let (mut lo, mut hi) = (0.07, 0.09);
        for _ in 0..200 {
            let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if zdt6_f1(a) < zdt6_f1(b) {
                hi = b
            } else {
                lo = a
            }
        }
        let (mut lo, mut hi) = (0.0, hi);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if zdt6_f1(mid) > f1 {
                lo = mid
            } else {
                hi = mid
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn true_fronts_are_on_g_equals_one() {
        for kind in ZdtKind::ALL {
            let p = Zdt::new(kind);
            let front = p.true_front(200);
            assert!(front.len() / 2 >= 150, "{kind:?}: {}", front.len() / 2);
            // Each point is what the problem evaluates at a decision vector on g = 1: the
            // tail x2.. = 0 (for ZDT4 too: 1 + 10 (n-1) + Σ (0 - 10 cos 0) = 1) and x1 giving
            // its f1. A tail off zero (g > 1) gives a larger f2 at the same f1.
            for pt in front.chunks(2) {
                let mut x = vec![0.0; p.n_vars()];
                x[0] = if kind == ZdtKind::Zdt6 {
                    zdt6_x1(pt[0])
                } else {
                    pt[0]
                };
                let on = eval(&p, &x);
                assert!(
                    (on[0] - pt[0]).abs() < 1e-12 && (on[1] - pt[1]).abs() < 1e-12,
                    "{kind:?}: {pt:?} vs {on:?}"
                );
                x[1] = 0.01;
                let off = eval(&p, &x);
                assert!(
                    off[1] > on[1],
                    "{kind:?} at f1 = {}: g > 1 is not worse",
                    pt[0]
                );
            }
        }
        // ZDT6's front starts at the smallest f1 any x1 reaches (a scan of 10^5 points).
        let z6 = Zdt::new(ZdtKind::Zdt6);
        let scan_min = (0..=100_000)
            .map(|i| zdt6_f1(i as f64 * 1e-5))
            .fold(f64::INFINITY, f64::min);
        let start = z6.true_front(200)[0];
        assert!(
            start <= scan_min && scan_min - start < 1e-8,
            "{start} vs {scan_min}"
        );
        // ZDT3: five disconnected pieces, the first ends at f1 ≈ 0.0830
        let z3 = Zdt::new(ZdtKind::Zdt3).true_front(1000);
        let gaps = z3
            .chunks(2)
            .zip(z3.chunks(2).skip(1))
            .filter(|(a, b)| b[0] - a[0] > 0.05)
            .count();
        assert_eq!(gaps, 4);
        assert!(z3.chunks(2).all(|p| !(p[0] > 0.0831 && p[0] < 0.18)));
        assert!(Zdt::with_vars(ZdtKind::Zdt1, 1).is_err());
    }
}
