//! The paper's published numbers (Wang et al., Sensors 2024, 24, 7663, Section 4), for marking
//! them on pictures and comparing against them in `REPORT.md`. Objective vectors are
//! `[S1 [s], S2 [rad/s²], S3 [rad/s³]]`.

use crate::pareto::dominates;

/// Table 4: four points A-D of the improved MOPSO's Pareto front.
///
/// D (`S1 = 39.58 s`) lies outside the paper's own decision bounds: five intervals of at most
/// 7 s allow `T <= 35 s`.
pub const TABLE4: [(&str, [f64; 3]); 4] = [
    ("A", [3.7566, 3.2251, 8.2585]),
    ("B", [4.8760, 1.6688, 3.0157]),
    ("C", [9.0883, 0.4932, 0.4656]),
    ("D", [39.5825, 0.0286, 0.0069]),
];

/// [`TABLE4`] as `(name, objectives)` rows.
pub fn table4_points() -> Vec<(String, Vec<f64>)> {
    TABLE4
        .iter()
        .map(|(name, p)| (name.to_string(), p.to_vec()))
        .collect()
}

/// Points below the paper's B and C that the independent reference implementation reaches
/// (`shared/reference/README.md`): the same `S1` and `S2`, all constraints met, and the `S3`
/// given here (paper: 3.0157 and 0.4656).
pub const REACHABLE: [(&str, [f64; 3]); 2] = [
    ("B", [4.8760, 1.6688, 2.770]),
    ("C", [9.0883, 0.4932, 0.4216]),
];

/// Table 5: solution C after optimisation and E before.
pub const TABLE5: [(&str, [f64; 3]); 2] = [
    ("C", [9.0883, 0.4932, 0.4656]),
    ("E", [10.4, 1.1457, 1.8733]),
];

/// Via times \[s\] of C (the solution the paper executes, Fig. 6).
pub const TIMES_C: [f64; 6] = [0.0, 1.1990, 3.6445, 5.3612, 7.2749, 9.0883];
/// Via times \[s\] of E (the trajectory before optimisation, Table 5, Fig. 7).
pub const TIMES_E: [f64; 6] = [0.0, 1.3, 2.4, 5.3, 8.4, 10.4];
/// Via times \[s\] of the solution the paper calls D in Fig. 8 (not Table 4's D).
pub const TIMES_FIG8: [f64; 6] = [0.0, 1.7255, 4.5821, 6.1810, 7.7798, 10.0];

/// The paper's errata, as established by the independent reference implementation
/// (`shared/reference/README.md`), one Markdown bullet each.
pub const ERRATA: [&str; 6] = [
    "Eq. 12 is garbled. Correct: `r = px² + py² + pz²` (wrist centre), `C = r - (a2² + a3² + d4² + \
     d2² + d3² + 2 d2 d3)`, `theta3 = atan2(C/rho3, ±sqrt(1 - (C/rho3)²)) - atan2(a3, d4)`.",
    "Eq. 41 lacks the factor (k - l + 1): `d_r^l = (k-l+1)(d_r^{l-1} - d_{r-1}^{l-1}) / \
     (u_{r+k+1-l} - u_r)`.",
    "In eq. 43, `a_e2` is garbled; the correct value is `a_e2 = -(a_e1 + a_e3)`. Taken as printed \
     it gives S2 ≈ 21 instead of 0.49.",
    "Text: \"the jerk of point C is 0.4932\" should read 0.4656 (84.56 % lower than B).",
    "Text (on Table 5): C's travel time is 12.61 % lower than E's, not \"higher\"; its energy \
     consumption S2 is 56.95 % lower and its jerk S3 75.15 % lower, not \"increased\".",
    "Table 4's D (S1 = 39.58 s) lies outside the paper's own bounds dt ∈ [0.75, 7] s, which allow \
     T ≤ 35 s.",
];

/// A front member set against a reference point (e.g. one of [`TABLE4`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Counterpart {
    /// Index of the member in the front given.
    pub index: usize,
    /// Whether the member Pareto-dominates the point.
    pub dominates: bool,
    /// Relative distance `sqrt(Σ_i ((f_i - p_i) / p_i)²)` (objectives with `p_i = 0` are left out).
    pub distance: f64,
}

/// The member of `front` (objective vectors, minimised) that dominates `point` with the least
/// relative distance to it; when none dominates it, the member nearest to it in relative
/// distance (see [`Counterpart`]). `None` for an empty front. Ties go to the lowest index.
pub fn counterpart<R: AsRef<[f64]>>(front: &[R], point: &[f64]) -> Option<Counterpart> {
    let candidates = front.iter().enumerate().map(|(index, f)| {
        let f = f.as_ref();
        let distance = f
            .iter()
            .zip(point)
            .filter(|(_, p)| **p != 0.0)
            .map(|(v, p)| ((v - p) / p).powi(2))
            .sum::<f64>()
            .sqrt();
        Counterpart {
            index,
            dominates: dominates(f, point),
            distance,
        }
    });
    // Dominating members first, then by distance; `min_by` keeps the first of equal ones.
    candidates.min_by(|a, b| {
        b.dominates
            .cmp(&a.dominates)
            .then(a.distance.total_cmp(&b.distance))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Table 5 erratum's three percentages are C's decreases against E, `(E - C) / E`,
    /// computed from the table itself.
    #[test]
    fn table5_erratum_states_the_three_decreases() {
        let [(_, c), (_, e)] = TABLE5;
        let erratum = ERRATA
            .iter()
            .find(|s| s.contains("Table 5"))
            .expect("a Table 5 erratum");
        for k in 0..3 {
            let pct = format!("{:.2} % lower", 100.0 * (e[k] - c[k]) / e[k]);
            assert!(erratum.contains(&pct), "{pct} missing from {erratum}");
        }
        assert!(erratum.contains("not \"increased\""), "{erratum}");
    }

    #[test]
    fn counterpart_prefers_a_dominating_member_then_the_nearest() {
        let p = [10.0, 1.0, 1.0];
        // 0: nearest (+1 % in S1) but does not dominate; 1 and 2 dominate, 2 is nearer.
        let front = [[10.1, 1.0, 1.0], [5.0, 0.5, 0.5], [9.0, 0.9, 1.0]];
        let c = counterpart(&front, &p).unwrap();
        assert_eq!((c.index, c.dominates), (2, true));
        assert!((c.distance - (0.01f64 + 0.01).sqrt()).abs() < 1e-15);
        let c = counterpart(&front[..1], &p).unwrap();
        assert_eq!((c.index, c.dominates), (0, false));
        assert!((c.distance - 0.01).abs() < 1e-15);
        assert_eq!(counterpart::<[f64; 3]>(&[], &p), None);
    }
}
