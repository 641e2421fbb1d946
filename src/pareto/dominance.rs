//! Pareto dominance and constraint-domination (all objectives minimised).
//!
//! ## Constraint-domination (Deb, 2000)
//! A solution carries its *total violation* `V = Σ_j max(0, g_j)` (constraint values `g_j <= 0`
//! are satisfied; see [`violation`]). Solution `a` constraint-dominates `b` when
//! * both are feasible (`V = 0`) and `a` Pareto-dominates `b`, or
//! * `a` is feasible and `b` is not, or
//! * both are infeasible and `V_a < V_b`, or `V_a = V_b` and `a` Pareto-dominates `b`.
//!
//! The violation is a plain sum, so the problem is expected to normalise its constraint values
//! (the trajectory problem's `g = ratio - 1` is already relative to each limit).
//!
//! ## References
//! K. Deb, "An efficient constraint handling method for genetic algorithms", *Comput. Methods
//! Appl. Mech. Eng.* 186 (2000) 311–338, doi:10.1016/S0045-7825(99)00389-8.

/// Total constraint violation `Σ_j max(0, g_j)` (0 = feasible). A non-finite constraint value
/// counts as an infinite violation, so a NaN never passes for feasible.
pub fn violation(g: &[f64]) -> f64 {
    let mut v = 0.0;
    for &gj in g {
        if gj.is_nan() {
            return f64::INFINITY;
        }
        if gj > 0.0 {
            v += gj;
        }
    }
    v
}

/// `a` Pareto-dominates `b`: no worse in every objective and strictly better in at least one.
/// A NaN on either side makes the comparison false.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut strictly = false;
    for (&ai, &bi) in a.iter().zip(b) {
        if ai > bi || ai.is_nan() || bi.is_nan() {
            return false;
        }
        if ai < bi {
            strictly = true;
        }
    }
    strictly
}

/// `a` weakly dominates `b`: no worse in every objective (equal vectors included).
pub fn weakly_dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(ai, bi)| ai <= bi)
}

/// Constraint-domination of `(fa, va)` over `(fb, vb)`: objectives `f`, total violations `v`
/// from [`violation`] (see the module docs for the rule).
pub fn constrained_dominates(fa: &[f64], va: f64, fb: &[f64], vb: f64) -> bool {
    match (va == 0.0, vb == 0.0) {
        (true, true) => dominates(fa, fb),
        (true, false) => true,
        (false, true) => false,
        (false, false) => va < vb || (va == vb && dominates(fa, fb)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn violation_sums_positive_parts_and_flags_nan() {
        assert_eq!(violation(&[-1.0, 0.0, -0.5]), 0.0);
        assert_eq!(violation(&[0.25, -3.0, 0.5]), 0.75);
        assert_eq!(violation(&[f64::NAN, -1.0]), f64::INFINITY);
        assert_eq!(violation(&[]), 0.0);
    }

    #[test]
    fn pareto_dominance() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert!(weakly_dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert!(!dominates(&[1.0, 4.0], &[2.0, 3.0]));
        assert!(!dominates(&[2.0, 3.0], &[1.0, 4.0]));
        assert!(!dominates(&[f64::NAN, 0.0], &[1.0, 1.0]));
    }

    #[test]
    fn feasible_beats_infeasible_and_smaller_violation_wins() {
        let good = [10.0, 10.0];
        let bad = [0.0, 0.0];
        assert!(constrained_dominates(&good, 0.0, &bad, 0.1));
        assert!(!constrained_dominates(&bad, 0.1, &good, 0.0));
        assert!(constrained_dominates(&good, 0.1, &bad, 0.2));
        assert!(!constrained_dominates(&bad, 0.2, &good, 0.1));
        assert!(constrained_dominates(&bad, 0.1, &good, 0.1));
        assert!(!constrained_dominates(&good, 0.1, &bad, 0.1));
        assert!(constrained_dominates(&bad, 0.0, &good, 0.0));
    }
}
