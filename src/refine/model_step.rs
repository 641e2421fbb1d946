//! The model step of the refinement: quadratic models of the objectives fitted to a member's
//! poll, and the step of sequential quadratic programming (SQP) that they give.
//!
//! **Why.** A member minimises its last objective `f_t` with its other objectives capped at
//! their own values. At such a point the caps are active, and their level sets are curved: every
//! straight pattern direction that lowers `f_t` raises a capped objective to second order, so a
//! pure pattern search shrinks its step at a point that is not the constrained minimum (the
//! known weakness of pattern search on nonlinear constraints). The optimum lies along a curved
//! path on the caps' surfaces, which only a model of that curvature finds.
//!
//! **The models.** The full poll (`n <=` [`super::FULL_PATTERN_MAX_VARS`]) evaluates every
//! `±h e_d` and every `h (e_i − e_j)` around the member `x₀`: exactly the points of central
//! second differences, which determine a quadratic model
//! `m_j(x₀ + d) = f_j(x₀) + g_jᵀ d + ½ dᵀ H_j d` of each objective (gradient `g_j`, Hessian
//! `H_j`, `n + n(n+1)/2` unknowns). It is fitted by least squares to the member's poll points
//! that are on the stencil (clamped ones included, at their actual displacement); a fit
//! whose design matrix is rank-deficient (too many points outside the box) gives no step.
//!
//! **The step** ([`sqp_proposals`]), from the member's position `x₁` after the round, over the
//! variables not at a bound:
//! 1. the caps as equalities, `A d = 0` with `A` the capped objectives' model gradients at `x₁`;
//!    the multipliers `λ` of least squares for `∇f_t + Aᵀλ = 0`;
//! 2. the null space `Z` of `A` and the reduced Hessian `Zᵀ (H_t + Σ λ_j H_j) Z` of the
//!    Lagrangian; the trust-region step `u` of `min bᵀu + ½ uᵀ R u`, `|u| <= Δ` (`b = Zᵀ ∇f_t`),
//!    by eigen-decomposition and a shift `μ` of the spectrum (Moré & Sorensen 1983);
//! 3. for each fraction `α` of [`STEP_FRACTIONS`]: `d = α Z u`, then two second-order
//!    corrections `d ← d − A⁺ r` that return the capped objectives' *model* values to
//!    slightly below their caps (`r_j = m_j(x₁ + d) − m_j(x₁) + margin_j`, the margin
//!    [`CAP_MARGIN`] of `|A_j| |d|`), so that the candidate can be acceptable;
//! 4. clamped to the box.
//!
//! The candidates are evaluated in the member's next round beside its poll, and accepted only
//! by the poll's own rule (feasible, no objective worse, `f_t` strictly lower): the model only
//! proposes.
//!
//! ## References
//! J. Nocedal, S. J. Wright, *Numerical Optimization*, 2nd ed., Springer (2006), ch. 4 (trust
//! regions), 15.6 and 18 (SQP, second-order correction). J. J. Moré, D. C. Sorensen, "Computing
//! a trust region step", *SIAM J. Sci. Stat. Comput.* 4 (1983) 553–572,
//! doi:10.1137/0904038. A. R. Conn, K. Scheinberg, L. N. Vicente, *Introduction to
//! Derivative-Free Optimization*, SIAM (2009), ch. 3–4 (quadratic interpolation models).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Fractions `α` of the trust-region step proposed (largest first): the evaluator decides
/// which, if any, is acceptable.
pub const STEP_FRACTIONS: [f64; 3] = [1.0, 0.5, 0.25];

/// Trust-region radius, in multiples of the poll's largest displacement `h` (the scale at
/// which the models were fitted).
pub const RADIUS_FACTOR: f64 = 4.0;

/// Each capped objective's model value is aimed below its cap by a margin for the model's
/// error: this multiple of the fit's largest residual `e_j` on the stencil (radius `h`), grown
/// as the cube of the distance beyond it (the error of a quadratic model is third order),
/// `margin_j = CAP_MARGIN · e_j · max(1, |d| / h)³`, ...
pub const CAP_MARGIN: f64 = 2.0;

/// ... but such that the margins cost at most this share of the step's predicted gain in the
/// target (`λ_j margin_j <= SAFETY_SHARE · gain / caps`: near the end of a trade-off the
/// target's price of a cap is steep), and at least 16 ulps of the cap (so that rounding does
/// not lift an exactly kept cap, as the travel time of an exchange step).
pub const SAFETY_SHARE: f64 = 0.1;

/// Quadratic models of every objective around a center point (see the module docs).
#[derive(Clone, Debug)]
pub struct QuadraticModels {
    center: Vec<f64>,
    values: Vec<f64>,
    gradients: Vec<DVector<f64>>,
    hessians: Vec<DMatrix<f64>>,
    /// The largest absolute residual of each objective's fit.
    residuals: Vec<f64>,
    /// The largest displacement `|d|∞` of the fitted points.
    scale: f64,
}

impl QuadraticModels {
    /// Fits the models to the objectives `f0` (`k` values) at `center` and to `points`
    /// (displacements from `center`, `n` each) with objectives `values` (`k` each), by least
    /// squares in coordinates scaled by the largest displacement; `None` when the points do not
    /// determine a quadratic (rank below `n + n(n+1)/2`) or a value is not finite.
    pub fn fit(center: &[f64], f0: &[f64], points: &[f64], values: &[f64]) -> Option<Self> {
        let (n, k) = (center.len(), f0.len());
        let p = points.len() / n.max(1);
        let q = n + n * (n + 1) / 2;
        if n == 0 || p < q || values.len() != p * k {
            return None;
        }
        if !f0.iter().chain(values).all(|v| v.is_finite()) {
            return None;
        }
        let scale = points.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if !(scale > 0.0 && scale.is_finite()) {
            return None;
        }
        let features = |z: &[f64], row: &mut [f64]| {
            row[..n].copy_from_slice(z);
            let mut c = n;
            for i in 0..n {
                for j in i..n {
                    row[c] = if i == j {
                        0.5 * z[i] * z[i]
                    } else {
                        z[i] * z[j]
                    };
                    c += 1;
                }
            }
        };
        let mut design = DMatrix::<f64>::zeros(p, q);
        let mut row = vec![0.0; q];
        let mut z = vec![0.0; n];
        for r in 0..p {
            for d in 0..n {
                z[d] = points[r * n + d] / scale;
            }
            features(&z, &mut row);
            for (c, v) in row.iter().enumerate() {
                design[(r, c)] = *v;
            }
        }
        let svd = design.clone().svd(true, true);
        let top = svd.singular_values.max();
        if svd.rank(1e-9 * top) < q {
            return None;
        }
        let mut gradients = Vec::with_capacity(k);
        let mut hessians = Vec::with_capacity(k);
        let mut residuals = Vec::with_capacity(k);
        for j in 0..k {
            let rhs = DVector::from_iterator(p, (0..p).map(|r| values[r * k + j] - f0[j]));
            let coef = svd.solve(&rhs, 1e-9 * top).ok()?;
            residuals.push((&design * &coef - &rhs).amax());
            let g = DVector::from_iterator(n, (0..n).map(|d| coef[d] / scale));
            let mut h = DMatrix::<f64>::zeros(n, n);
            let mut c = n;
            for i in 0..n {
                for l in i..n {
                    let v = coef[c] / (scale * scale);
                    h[(i, l)] = v;
                    h[(l, i)] = v;
                    c += 1;
                }
            }
            gradients.push(g);
            hessians.push(h);
        }
        Some(Self {
            center: center.to_vec(),
            values: f0.to_vec(),
            gradients,
            hessians,
            residuals,
            scale,
        })
    }

    /// Model value of objective `j` at `x`.
    pub fn value(&self, j: usize, x: &[f64]) -> f64 {
        let d = self.displacement(x);
        self.values[j] + self.gradients[j].dot(&d) + 0.5 * d.dot(&(&self.hessians[j] * &d))
    }

    /// Model gradient of objective `j` at `x`.
    pub fn gradient(&self, j: usize, x: &[f64]) -> DVector<f64> {
        &self.gradients[j] + &self.hessians[j] * self.displacement(x)
    }

    fn displacement(&self, x: &[f64]) -> DVector<f64> {
        DVector::from_iterator(x.len(), x.iter().zip(&self.center).map(|(a, c)| a - c))
    }
}

/// The model step's candidates from `x1` (see the module docs), one per fraction of
/// [`STEP_FRACTIONS`], flattened (`n` values each), inside `[lower, upper]`; the last objective
/// is minimised, the others are caps at their model values at `x1` (those with a negative
/// multiplier dropped: see the module docs). Empty when the variables off the bounds leave no
/// direction that keeps the caps, or the step is zero.
pub fn sqp_proposals(
    models: &QuadraticModels,
    x1: &[f64],
    lower: &[f64],
    upper: &[f64],
) -> Vec<f64> {
    let n = x1.len();
    let k = models.values.len();
    let t = k - 1;
    let free: Vec<usize> = (0..n)
        .filter(|&d| lower[d] < x1[d] && x1[d] < upper[d])
        .collect();
    let nf = free.len();
    if nf == 0 {
        return Vec::new();
    }
    let restrict = |v: &DVector<f64>| DVector::from_iterator(nf, free.iter().map(|&d| v[d]));
    let gradients: Vec<DVector<f64>> = (0..k).map(|j| models.gradient(j, x1)).collect();
    let gt = restrict(&gradients[t]);
    // the caps active at the optimum: all, less those whose multiplier comes out negative
    // (a cap that the descent of f_t does not press against), the most negative first
    let mut active: Vec<usize> = (0..t).collect();
    let (a, lambda) = loop {
        let a = DMatrix::from_fn(active.len(), nf, |j, c| gradients[active[j]][free[c]]);
        let lambda = if active.is_empty() {
            DVector::zeros(0)
        } else {
            match a.transpose().svd(true, true).solve(&(-&gt), 1e-12) {
                Ok(l) => l,
                Err(_) => return Vec::new(),
            }
        };
        match (0..active.len()).min_by(|&i, &j| lambda[i].total_cmp(&lambda[j])) {
            Some(i) if lambda[i] < 0.0 => {
                active.remove(i);
            }
            _ => break (a, lambda),
        }
    };
    let hessian =
        |j: usize| DMatrix::from_fn(nf, nf, |r, c| models.hessians[j][(free[r], free[c])]);
    let mut hl = hessian(t);
    for (i, &j) in active.iter().enumerate() {
        hl += hessian(j) * lambda[i];
    }
    // null space of A: the eigenvectors of the projector I − A⁺A with eigenvalue 1
    let a_pinv = if active.is_empty() {
        DMatrix::zeros(nf, 0)
    } else {
        match a.clone().pseudo_inverse(1e-12) {
            Ok(p) => p,
            Err(_) => return Vec::new(),
        }
    };
    let projector = DMatrix::<f64>::identity(nf, nf) - &a_pinv * &a;
    let eig = SymmetricEigen::new(projector);
    let cols: Vec<usize> = (0..nf).filter(|&i| eig.eigenvalues[i] > 0.5).collect();
    if cols.is_empty() {
        return Vec::new();
    }
    let z = DMatrix::from_fn(nf, cols.len(), |r, c| eig.eigenvectors[(r, cols[c])]);
    let reduced = z.transpose() * &hl * &z;
    let b = z.transpose() * &gt;
    let u = trust_region_step(&reduced, &b, RADIUS_FACTOR * models.scale);
    if u.iter().all(|v| *v == 0.0) || !u.iter().all(|v| v.is_finite()) {
        return Vec::new();
    }
    let step = &z * u;
    let base: Vec<f64> = active.iter().map(|&j| models.value(j, x1)).collect();
    let mut out = Vec::with_capacity(STEP_FRACTIONS.len() * n);
    let mut y = x1.to_vec();
    let target_now = models.value(t, x1);
    for alpha in STEP_FRACTIONS {
        let mut d = &step * alpha;
        for (c, &v) in free.iter().enumerate() {
            y[v] = x1[v] + d[c];
        }
        let gain = (target_now - models.value(t, &y)).max(0.0);
        let growth = (d.amax() / models.scale).max(1.0).powi(3);
        let margins: Vec<f64> = active
            .iter()
            .enumerate()
            .map(|(i, &j)| {
                let error = CAP_MARGIN * models.residuals[j] * growth;
                let price = SAFETY_SHARE * gain / (active.len() as f64 * lambda[i].max(0.0));
                error.min(price).max(16.0 * f64::EPSILON * base[i].abs())
            })
            .collect();
        for _ in 0..2 {
            for (c, &v) in free.iter().enumerate() {
                y[v] = x1[v] + d[c];
            }
            let r = DVector::from_iterator(
                active.len(),
                active
                    .iter()
                    .enumerate()
                    .map(|(i, &j)| models.value(j, &y) - base[i] + margins[i]),
            );
            d -= &a_pinv * r;
        }
        for (c, &v) in free.iter().enumerate() {
            y[v] = (x1[v] + d[c]).clamp(lower[v], upper[v]);
        }
        if y.iter().all(|v| v.is_finite()) {
            out.extend_from_slice(&y);
        }
    }
    out
}

/// The minimiser of `bᵀu + ½ uᵀ R u` over `|u| <= radius` (`R` symmetric), through the
/// eigen-decomposition `R = W diag(e) Wᵀ`: `u(μ) = −W (Wᵀb / (e + μ))` with the least shift
/// `μ >= max(0, −min e)` that keeps `|u(μ)| <= radius`, found by bisection (the "hard case",
/// `b` orthogonal to the lowest eigenvector, is left at that bound).
fn trust_region_step(r: &DMatrix<f64>, b: &DVector<f64>, radius: f64) -> DVector<f64> {
    let eig = SymmetricEigen::new(r.clone());
    let beta = eig.eigenvectors.transpose() * b;
    let e = &eig.eigenvalues;
    let norm_at = |mu: f64| -> f64 {
        beta.iter()
            .zip(e.iter())
            .map(|(bi, ei)| (bi / (ei + mu)).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let scale = e.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    let mut lo = (-e.min()).max(0.0) + 1e-12 * scale;
    let mu = if e.min() > 0.0 && norm_at(0.0) <= radius {
        0.0
    } else if norm_at(lo) <= radius {
        lo
    } else {
        let mut hi = lo + b.norm() / radius + scale;
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if norm_at(mid) > radius {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    };
    let coef = DVector::from_iterator(
        beta.len(),
        beta.iter().zip(e.iter()).map(|(bi, ei)| -bi / (ei + mu)),
    );
    &eig.eigenvectors * coef
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The points of a full poll at step `h` around `x` in `n` variables (coordinate and
    /// exchange), as displacements.
    fn stencil(n: usize, h: f64) -> Vec<f64> {
        let mut p = Vec::new();
        for d in 0..n {
            for s in [1.0, -1.0] {
                let mut v = vec![0.0; n];
                v[d] = s * h;
                p.extend(v);
            }
        }
        for i in 0..n {
            for j in (0..n).filter(|&j| j != i) {
                let mut v = vec![0.0; n];
                v[i] = h;
                v[j] = -h;
                p.extend(v);
            }
        }
        p
    }

    #[test]
    fn a_quadratic_is_fitted_exactly() {
        // f(x) = c + gᵀx + ½ xᵀHx in 4 variables: the fit returns g and H at the center
        let n = 4;
        let h = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                2.0 + i as f64
            } else {
                0.3 * (i + j) as f64
            }
        });
        let g = DVector::from_fn(n, |i, _| 1.0 - 0.5 * i as f64);
        let f = |x: &[f64]| {
            let v = DVector::from_column_slice(x);
            0.7 + g.dot(&v) + 0.5 * v.dot(&(&h * &v))
        };
        let center = vec![0.2, -0.1, 0.4, 0.05];
        let disp = stencil(n, 0.01);
        let values: Vec<f64> = disp
            .chunks(n)
            .map(|d| {
                let x: Vec<f64> = d.iter().zip(&center).map(|(a, c)| a + c).collect();
                f(&x)
            })
            .collect();
        let m = QuadraticModels::fit(&center, &[f(&center)], &disp, &values).unwrap();
        let probe = [0.5, 0.3, -0.2, 0.1];
        assert!((m.value(0, &probe) - f(&probe)).abs() < 1e-9);
        let grad = m.gradient(0, &probe);
        let exact = &g + &h * DVector::from_column_slice(&probe);
        assert!((grad - exact).norm() < 1e-8);
        // too few points: no model
        assert!(QuadraticModels::fit(&center, &[0.0], &disp[..8 * n], &values[..8]).is_none());
    }

    /// Caps `f0 = Σx <= c0` (flat) and `f1 = |x|² <= c1` (curved) and target
    /// `f2 = (x0 − 3)² + 2 (x1 − 2)² + x2² / 2`, both caps binding at the minimum.
    fn curved(x: &[f64]) -> [f64; 3] {
        [
            x[0] + x[1] + x[2],
            x[0] * x[0] + x[1] * x[1] + x[2] * x[2],
            (x[0] - 3.0).powi(2) + 2.0 * (x[1] - 2.0).powi(2) + 0.5 * x[2] * x[2],
        ]
    }

    /// The poll's loop on [`curved`] from `x`: stencil at `h` (and the model step when
    /// `model`), the best acceptable point taken and `h` doubled (at most 0.1), or `h` halved.
    fn descend(mut x: Vec<f64>, model: bool, rounds: usize) -> Vec<f64> {
        let (lower, upper) = (vec![-5.0; 3], vec![5.0; 3]);
        let mut h = 0.01;
        for _ in 0..rounds {
            let fx = curved(&x);
            let disp = stencil(3, h);
            let values: Vec<f64> = disp
                .chunks(3)
                .flat_map(|d| curved(&[x[0] + d[0], x[1] + d[1], x[2] + d[2]]))
                .collect();
            let mut candidates: Vec<Vec<f64>> = disp
                .chunks(3)
                .map(|d| vec![x[0] + d[0], x[1] + d[1], x[2] + d[2]])
                .collect();
            if model {
                let m = QuadraticModels::fit(&x, &fx, &disp, &values).unwrap();
                let pr = sqp_proposals(&m, &x, &lower, &upper);
                candidates.extend(pr.chunks(3).map(<[f64]>::to_vec));
            }
            let best = candidates
                .into_iter()
                .filter(|y| {
                    let fy = curved(y);
                    fy[0] <= fx[0] && fy[1] <= fx[1] && fy[2] < fx[2]
                })
                .min_by(|a, b| curved(a)[2].total_cmp(&curved(b)[2]));
            match best {
                Some(y) => {
                    x = y;
                    h = (2.0 * h).min(0.1);
                }
                None => h *= 0.5,
            }
        }
        x
    }

    /// The least [`curved`] `f2` on the circle `{Σx = c0, |x|² = c1}`, by a scan of its angle
    /// refined by golden sections.
    fn least_on_circle(c0: f64, c1: f64) -> f64 {
        let m = c0 / 3.0;
        let rho = (c1 - 3.0 * m * m).sqrt();
        let e1 = [1.0 / 2f64.sqrt(), -1.0 / 2f64.sqrt(), 0.0];
        let e2 = [1.0 / 6f64.sqrt(), 1.0 / 6f64.sqrt(), -2.0 / 6f64.sqrt()];
        let f2 = |th: f64| {
            let x: Vec<f64> = (0..3)
                .map(|i| m + rho * (th.cos() * e1[i] + th.sin() * e2[i]))
                .collect();
            curved(&x)[2]
        };
        let n = 100_000;
        let step = 2.0 * std::f64::consts::PI / n as f64;
        let th0 = (0..n)
            .map(|i| step * i as f64)
            .min_by(|a, b| f2(*a).total_cmp(&f2(*b)))
            .unwrap();
        let (mut lo, mut hi) = (th0 - step, th0 + step);
        for _ in 0..100 {
            let (a, b) = (lo + 0.382 * (hi - lo), hi - 0.382 * (hi - lo));
            if f2(a) < f2(b) { hi = b } else { lo = a }
        }
        f2(0.5 * (lo + hi))
    }

    #[test]
    fn the_model_step_reaches_the_minimum_on_curved_caps() {
        // both searches lower the caps as they go (every accepted move dominates); each is
        // judged at its own final caps, as the S3 excess is
        let start = vec![0.9, 0.6, -0.3];
        let [c0, c1, f2] = curved(&descend(start.clone(), true, 60));
        let best = least_on_circle(c0, c1);
        assert!((f2 - best).abs() < 1e-6 * best, "{f2} vs {best}");
        // the pattern alone stalls well above its own minimum
        let [c0, c1, f2] = curved(&descend(start, false, 60));
        let best = least_on_circle(c0, c1);
        assert!(f2 - best > 1e-3 * best, "{f2} vs {best}");
    }

    #[test]
    fn trust_region_step_solves_small_problems() {
        // positive definite, inside the radius: the Newton step
        let r = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 4.0]);
        let b = DVector::from_row_slice(&[-2.0, 4.0]);
        let u = trust_region_step(&r, &b, 10.0);
        assert!((u - DVector::from_row_slice(&[1.0, -1.0])).norm() < 1e-12);
        // indefinite: on the boundary, and lower than the model at −b scaled to the radius
        let r = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let b = DVector::from_row_slice(&[1.0, 1.0]);
        let u = trust_region_step(&r, &b, 0.5);
        assert!((u.norm() - 0.5).abs() < 1e-9);
        let q = |u: &DVector<f64>| b.dot(u) + 0.5 * u.dot(&(&r * u));
        let sd = -&b * (0.5 / b.norm());
        assert!(q(&u) <= q(&sd) + 1e-12);
    }
}
