//! The non-dominated subset of a set of points under constraint-domination, in
//! `O(n log n)` for 2 and 3 objectives.
//!
//! Under constraint-domination ([`super::dominance`]) the non-dominated subset of a set is:
//! the Pareto-non-dominated feasible points if any point is feasible; otherwise the
//! Pareto-non-dominated points among those of least total violation. Points with a non-finite
//! objective or an infinite violation are never kept.
//!
//! The Pareto filter sorts the candidates lexicographically (objective 1, then 2, …, then
//! index). A point can then only be weakly dominated by points before it, so one sweep decides:
//! * 2 objectives: keep a point iff its `f2` is below every earlier kept `f2` — `O(n log n)`;
//! * 3 objectives: keep a point iff no earlier kept point weakly dominates it in `(f2, f3)`,
//!   tested against the 2-D staircase of the kept points (Kung, Luccio & Preparata 1975) by
//!   binary search — `O(n log n)` plus the staircase edits (a `memmove` of at most its length);
//! * more objectives: against every kept point — `O(n · front)`.
//!
//! Exact duplicates (equal objective vectors) are weakly dominated by their first copy, so only
//! the copy with the smallest index survives.
//!
//! ## References
//! H. T. Kung, F. Luccio, F. P. Preparata, "On finding the maxima of a set of vectors",
//! *J. ACM* 22 (1975) 469–476, doi:10.1145/321906.321910.

use std::cmp::Ordering;

use super::dominance::weakly_dominates;

/// Reusable buffers of the non-dominated filter.
#[derive(Clone, Debug, Default)]
pub struct NonDominated {
    order: Vec<usize>,
    stair: Vec<(f64, f64)>,
}

impl NonDominated {
    /// Writes into `out` the indices of the constraint-non-dominated points among
    /// `objectives` (`n × k`, row-major) with total violations `violations` (`n`), in
    /// lexicographic order of their objectives.
    pub fn filter(
        &mut self,
        objectives: &[f64],
        violations: &[f64],
        k: usize,
        out: &mut Vec<usize>,
    ) {
        out.clear();
        self.order.clear();
        let n = violations.len();
        debug_assert_eq!(objectives.len(), n * k);
        let row = |i: usize| &objectives[i * k..(i + 1) * k];
        let usable =
            |i: usize| violations[i] < f64::INFINITY && row(i).iter().all(|f| f.is_finite());
        let least = (0..n)
            .filter(|&i| usable(i))
            .map(|i| violations[i])
            .fold(f64::INFINITY, f64::min);
        if least == f64::INFINITY {
            return;
        }
        self.order
            .extend((0..n).filter(|&i| usable(i) && violations[i] == least));
        self.order.sort_unstable_by(|&a, &b| {
            row(a)
                .iter()
                .zip(row(b))
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(Ordering::Equal)
                .then(a.cmp(&b))
        });
        match k {
            2 => {
                let mut best = f64::INFINITY;
                for &i in &self.order {
                    let f2 = objectives[i * 2 + 1];
                    if f2 < best {
                        best = f2;
                        out.push(i);
                    }
                }
            }
            3 => {
                self.stair.clear();
                for &i in &self.order {
                    let (f2, f3) = (objectives[i * 3 + 1], objectives[i * 3 + 2]);
                    // stair: f2 increasing, f3 strictly decreasing
                    let pos = self.stair.partition_point(|s| s.0 <= f2);
                    if pos > 0 && self.stair[pos - 1].1 <= f3 {
                        continue;
                    }
                    out.push(i);
                    let start = self.stair.partition_point(|s| s.0 < f2);
                    let end = start + self.stair[start..].partition_point(|s| s.1 >= f3);
                    if end > start {
                        self.stair[start] = (f2, f3);
                        self.stair.drain(start + 1..end);
                    } else {
                        self.stair.insert(start, (f2, f3));
                    }
                }
            }
            _ => {
                for &i in &self.order {
                    if !out.iter().any(|&j| weakly_dominates(row(j), row(i))) {
                        out.push(i);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::dominance::constrained_dominates;
    use crate::mopso::rng::SwarmRng;

    /// The O(n²) definition: i is kept iff nothing constraint-dominates it and it is the first
    /// of its exact duplicates.
    fn brute(f: &[f64], v: &[f64], k: usize) -> Vec<usize> {
        let n = v.len();
        let row = |i: usize| &f[i * k..(i + 1) * k];
        let ok = |i: usize| v[i] < f64::INFINITY && row(i).iter().all(|x| x.is_finite());
        let mut out: Vec<usize> = (0..n)
            .filter(|&i| ok(i))
            .filter(|&i| {
                (0..n).filter(|&j| ok(j)).all(|j| {
                    !constrained_dominates(row(j), v[j], row(i), v[i])
                        && !(j < i && row(j) == row(i) && v[j] == v[i])
                })
            })
            .collect();
        out.sort();
        out
    }

    #[test]
    fn matches_brute_force_on_random_sets() {
        let cases: usize = std::env::var("TRAJSWARM_SWEEP")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(300);
        let mut rng = SwarmRng::new(11);
        let mut nd = NonDominated::default();
        let mut out = Vec::new();
        for case in 0..cases {
            let k = 1 + case % 4;
            let n = 1 + rng.index(60);
            // coarse values make ties and duplicates common
            let f: Vec<f64> = (0..n * k).map(|_| rng.index(6) as f64).collect();
            let v: Vec<f64> = (0..n)
                .map(|_| match rng.index(4) {
                    0 => 0.5 * rng.index(3) as f64,
                    1 if case % 3 == 0 => f64::INFINITY,
                    _ => 0.0,
                })
                .collect();
            nd.filter(&f, &v, k, &mut out);
            let mut got = out.clone();
            got.sort();
            assert_eq!(got, brute(&f, &v, k), "case {case}, k {k}");
        }
    }

    #[test]
    fn nan_is_never_kept() {
        let f = [0.0, f64::NAN, 1.0, 1.0];
        let mut out = Vec::new();
        NonDominated::default().filter(&f, &[0.0, 0.0], 2, &mut out);
        assert_eq!(out, vec![1]);
    }
}
