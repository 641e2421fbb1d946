//! Iteration schedules of the improved MOPSO (paper Section 3.3): inertia weight (eq. 58),
//! learning factors (eq. 59) and mutation rate (eq. 55).
//!
//! `k` is the iteration number and `M` the number of iterations. The velocity update of
//! iteration `k = 1..=M` uses `w(k)`, `c1(k)`, `c2(k)` and `pm(k)`.

use std::f64::consts::FRAC_PI_2;

/// Eq. 58: `w = w_max - (w_max - w_min) · (k/M)²` (dimensionless). `w(0) = w_max`,
/// `w(M) = w_min`.
pub fn inertia(k: usize, m: usize, w_max: f64, w_min: f64) -> f64 {
    let t = k as f64 / m.max(1) as f64;
    w_max - (w_max - w_min) * t * t
}

/// Eq. 59: `c = c_s + (c_e - c_s) · sin(π k / (2M))`, the same law for `c1` (individual,
/// decreasing when `c_e < c_s`) and `c2` (group, increasing). `c(0) = c_s`, `c(M) = c_e`.
pub fn learning_factor(k: usize, m: usize, c_start: f64, c_end: f64) -> f64 {
    c_start + (c_end - c_start) * (FRAC_PI_2 * k as f64 / m.max(1) as f64).sin()
}

/// Eq. 55: mutation rate `pm_k = (1 - (k-1)/(M-1))^(1/h)` for `k = 1..=M`: 1 at the first
/// iteration, 0 at the last. `k` is clamped to `1..=M`; for `M = 1` the rate is 1 (the
/// formula is 0/0 there).
pub fn mutation_rate(k: usize, m: usize, h: f64) -> f64 {
    if m <= 1 {
        return 1.0;
    }
    let k = k.clamp(1, m);
    let t = (k - 1) as f64 / (m - 1) as f64;
    (1.0 - t).powf(1.0 / h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_at_start_middle_end() {
        let m = 200;
        assert_eq!(inertia(0, m, 0.9, 0.4), 0.9);
        // (1/2)² of the way down
        assert!((inertia(m / 2, m, 0.9, 0.4) - (0.9 - 0.5 * 0.25)).abs() < 1e-15);
        assert!((inertia(m, m, 0.9, 0.4) - 0.4).abs() < 1e-15);
        // monotone decreasing
        assert!((1..=m).all(|k| inertia(k, m, 0.9, 0.4) < inertia(k - 1, m, 0.9, 0.4)));
    }

    #[test]
    fn learning_factors_at_start_middle_end() {
        let m = 200;
        let s = std::f64::consts::FRAC_1_SQRT_2; // sin(π/4)
        assert_eq!(learning_factor(0, m, 2.5, 0.5), 2.5);
        assert!((learning_factor(m / 2, m, 2.5, 0.5) - (2.5 - 2.0 * s)).abs() < 1e-15);
        assert!((learning_factor(m, m, 2.5, 0.5) - 0.5).abs() < 1e-15);
        assert_eq!(learning_factor(0, m, 0.5, 2.5), 0.5);
        assert!((learning_factor(m / 2, m, 0.5, 2.5) - (0.5 + 2.0 * s)).abs() < 1e-15);
        assert!((learning_factor(m, m, 0.5, 2.5) - 2.5).abs() < 1e-15);
    }

    #[test]
    fn mutation_rate_at_start_middle_end() {
        let m = 201; // (k-1)/(M-1) = 1/2 at k = 101
        assert_eq!(mutation_rate(1, m, 0.5), 1.0);
        assert!((mutation_rate(101, m, 0.5) - 0.25).abs() < 1e-15); // (1/2)^(1/0.5)
        assert!((mutation_rate(101, m, 2.0) - 0.5f64.sqrt()).abs() < 1e-15);
        assert_eq!(mutation_rate(m, m, 0.5), 0.0);
        assert_eq!(mutation_rate(0, m, 0.5), 1.0); // clamped to k = 1
        assert_eq!(mutation_rate(1, 1, 0.5), 1.0);
        assert!((2..=m).all(|k| mutation_rate(k, m, 0.1) <= mutation_rate(k - 1, m, 0.1)));
    }
}
