//! The three objectives of the paper (eq. 45-47), computed exactly.
//!
//! * `S1 = T = t_m - t_0` \[s\] (eq. 45, travel time);
//! * `S2 = Σ_i sqrt((1/T) ∫_0^T q̈_i² dt)` [rad/s²] (eq. 46, "energy": RMS acceleration summed
//!   over joints);
//! * `S3 = Σ_i sqrt((1/T) ∫_0^T q⃛_i² dt)` [rad/s³] (eq. 47, smoothness: RMS jerk summed over
//!   joints; the paper prints `θ̈` in eq. 47, the text says jerk).
//!
//! On each knot span `q̈²` is a polynomial of degree 6 and `q⃛²` of degree 4, so 4-point
//! Gauss–Legendre quadrature per span (exact to degree 7) gives the integrals exactly up to
//! rounding.

use super::basis::N_COEF;
use super::bspline::{LaneSplines, QuinticBSpline};
use super::poly::eval_poly_lanes;

/// 4-point Gauss–Legendre nodes on `[-1, 1]`.
pub const GL_X: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
/// 4-point Gauss–Legendre weights.
pub const GL_W: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// Objective values of one trajectory with their per-joint terms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Objectives {
    /// `S1 = T` \[s\] (eq. 45).
    pub s1: f64,
    /// `S2` [rad/s²] (eq. 46).
    pub s2: f64,
    /// `S3` [rad/s³] (eq. 47).
    pub s3: f64,
    /// Per-joint RMS acceleration `sqrt((1/T) ∫ q̈_i² dt)` [rad/s²] (the terms of S2).
    pub rms_acc: Vec<f64>,
    /// Per-joint RMS jerk `sqrt((1/T) ∫ q⃛_i² dt)` [rad/s³] (the terms of S3).
    pub rms_jerk: Vec<f64>,
}

impl Objectives {
    /// `[S1, S2, S3]`.
    pub fn as_array(&self) -> [f64; 3] {
        [self.s1, self.s2, self.s3]
    }
}

/// Computes the objectives of `spline` into `out` (its vectors are resized to `n`, reusing
/// their allocation): the one-lane case of the sums the lane path runs
/// ([`crate::trajectory::lanes::objectives_and_maxima_of_lanes`]).
pub fn objectives_into(spline: &QuinticBSpline, out: &mut Objectives) {
    objectives_lanes(&spline.as_lanes(), std::slice::from_mut(out));
}

/// The objectives of the first `out.len()` (at most `L`) lanes of `splines` into `out`: the
/// Gauss–Legendre sums of all lanes at once, each lane with the operations of one spline in
/// the same order (so the same values bit for bit).
#[inline(always)]
pub(crate) fn objectives_lanes<const L: usize>(splines: &LaneSplines<L>, out: &mut [Objectives]) {
    let (n, m) = (splines.n, splines.times.len() - 1);
    assert!(out.len() <= L);
    for o in out.iter_mut() {
        o.rms_acc.clear();
        o.rms_acc.resize(n, 0.0);
        o.rms_jerk.clear();
        o.rms_jerk.resize(n, 0.0);
    }
    let times = splines.times;
    for span in 0..m {
        let half: [f64; L] = std::array::from_fn(|l| 0.5 * (times[span + 1][l] - times[span][l]));
        for j in 0..n {
            let c = &splines.coef[(span * n + j) * splines.stride..];
            let c: [[f64; L]; N_COEF] = std::array::from_fn(|k| c[k]);
            let (mut ia, mut ij) = ([0.0; L], [0.0; L]);
            for (x, w) in GL_X.iter().zip(GL_W) {
                let s = half.map(|h| h * (1.0 + x));
                let [_, _, a, jk] = eval_poly_lanes(&c, s);
                for l in 0..L {
                    ia[l] += w * a[l] * a[l];
                    ij[l] += w * jk[l] * jk[l];
                }
            }
            for (l, o) in out.iter_mut().enumerate() {
                o.rms_acc[j] += half[l] * ia[l];
                o.rms_jerk[j] += half[l] * ij[l];
            }
        }
    }
    for (l, o) in out.iter_mut().enumerate() {
        let t = times[m][l] - times[0][l];
        o.s1 = t;
        o.s2 = 0.0;
        o.s3 = 0.0;
        for j in 0..n {
            o.rms_acc[j] = (o.rms_acc[j] / t).sqrt();
            o.rms_jerk[j] = (o.rms_jerk[j] / t).sqrt();
            o.s2 += o.rms_acc[j];
            o.s3 += o.rms_jerk[j];
        }
    }
}

/// The objectives of `spline` (allocating; see [`objectives_into`]).
pub fn objectives(spline: &QuinticBSpline) -> Objectives {
    let mut o = Objectives::default();
    objectives_into(spline, &mut o);
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::BoundaryConditions;

    /// Closed form for one rest-to-rest quintic span of length `T` and amplitude `d`:
    /// `∫ q̈² = 120/7 d²/T³`, `∫ q⃛² = 720 d²/T⁵`.
    #[test]
    fn single_span_closed_form() {
        let (t, d) = (1.7, 0.9);
        let s = QuinticBSpline::new(&[0.0, t], &[0.2, 0.2 + d], 1, &BoundaryConditions::zero(1))
            .unwrap();
        let o = objectives(&s);
        let s2 = (120.0 / 7.0 * d * d / t.powi(3) / t).sqrt();
        let s3 = (720.0 * d * d / t.powi(5) / t).sqrt();
        assert!((o.s1 - t).abs() < 1e-15);
        assert!((o.s2 - s2).abs() < 1e-12 * s2, "{} vs {s2}", o.s2);
        assert!((o.s3 - s3).abs() < 1e-12 * s3, "{} vs {s3}", o.s3);
    }
}
