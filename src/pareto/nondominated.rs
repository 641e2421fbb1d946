//! The non-dominated subset of a set of points under constraint-domination, in
//! `O(n log n)` for 2 and 3 objectives.
//!
//! Under constraint-domination ([`super::dominance`]) the non-dominated subset of a set is:
//! the Pareto-non-dominated feasible points if any point is feasible; otherwise the
//! Pareto-non-dominated points among those of least total violation. Points with a non-finite
//! objective or an infinite violation are never kept.
//!
//! The Pareto filter sorts the candidates lexicographically (objective 1, then 2, …, then
//! index; `-0.0` equals `0.0`). A point can then only be weakly dominated by points before it, so one sweep decides:
//! * 2 objectives: keep a point iff its `f2` is below every earlier kept `f2` — `O(n log n)`;
//! * 3 objectives: keep a point iff no earlier kept point weakly dominates it in `(f2, f3)`,
//!   tested as a prefix minimum (the 2-D staircase of Kung, Luccio & Preparata 1975): the least
//!   `f3` of the kept points with `f2` at most this one's, from a Fenwick tree over the ranks of
//!   `f2` — `O(n log n)`, arrays only (a staircase in a sorted vector or a B-tree was 3-5 times
//!   slower on 10⁵ points near a simplex, whose staircase holds a large part of the points);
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
    keyed: Vec<(u64, usize)>,
    order: Vec<usize>,
    rank: Vec<usize>,
    tree: Vec<f64>,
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
        // sort by (f1, index) on integer keys, then order runs of equal f1 by the remaining
        // objectives: much faster than a lexicographic comparator over 10⁵ points
        self.keyed.clear();
        self.keyed.extend(
            (0..n)
                .filter(|&i| usable(i) && violations[i] == least)
                .map(|i| (order_key(objectives[i * k]), i)),
        );
        self.keyed.sort_unstable();
        self.order.extend(self.keyed.iter().map(|&(_, i)| i));
        let mut start = 0;
        while start < self.keyed.len() {
            let key = self.keyed[start].0;
            let mut end = start + 1;
            while end < self.keyed.len() && self.keyed[end].0 == key {
                end += 1;
            }
            if end - start > 1 {
                self.order[start..end].sort_unstable_by(|&a, &b| {
                    row(a)[1..]
                        .iter()
                        .zip(&row(b)[1..])
                        .map(|(x, y)| x.partial_cmp(y).unwrap_or(Ordering::Equal))
                        .find(|o| o.is_ne())
                        .unwrap_or(Ordering::Equal)
                        .then(a.cmp(&b))
                });
            }
            start = end;
        }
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
                // rank of f2 among the candidates (equal values share a rank)
                self.keyed.clear();
                self.keyed.extend(
                    self.order
                        .iter()
                        .map(|&i| (order_key(objectives[i * 3 + 1]), i)),
                );
                self.keyed.sort_unstable();
                self.rank.clear();
                self.rank.resize(n, 0);
                let mut r = 0;
                for j in 0..self.keyed.len() {
                    if j > 0 && self.keyed[j].0 != self.keyed[j - 1].0 {
                        r += 1;
                    }
                    self.rank[self.keyed[j].1] = r;
                }
                // prefix minimum of f3 over f2 ranks (Fenwick tree, 1-based)
                self.tree.clear();
                self.tree.resize(r + 2, f64::INFINITY);
                for &i in &self.order {
                    let f3 = objectives[i * 3 + 2];
                    let mut p = self.rank[i] + 1;
                    let mut least = f64::INFINITY;
                    while p > 0 {
                        least = least.min(self.tree[p]);
                        p &= p - 1;
                    }
                    if least <= f3 {
                        continue;
                    }
                    out.push(i);
                    let mut p = self.rank[i] + 1;
                    while p < self.tree.len() {
                        self.tree[p] = self.tree[p].min(f3);
                        p += p & p.wrapping_neg();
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

/// A `u64` whose order is the numeric order of the finite `f` (`-0.0` and `0.0` map to the same
/// key, so equal values compare equal as the dominance tests do).
fn order_key(f: f64) -> u64 {
    let bits = (f + 0.0).to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::SwarmRng;
    use crate::pareto::constrained_dominates;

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
                    let duplicate_before = j < i && row(j) == row(i) && v[j] == v[i];
                    !(constrained_dominates(row(j), v[j], row(i), v[i]) || duplicate_before)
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
    fn order_key_is_numeric_order() {
        let v = [-1e300, -2.5, -1e-310, -0.0, 0.0, 1e-310, 3.0, 1e300];
        for w in v.windows(2) {
            assert!(order_key(w[0]) <= order_key(w[1]));
            assert_eq!(order_key(w[0]) == order_key(w[1]), w[0] == w[1]);
        }
        // -0 and +0 are the same value for dominance: (0, -0, 5) is dominated by (0, 0, 3)
        let f = [0.0, -0.0, 5.0, -0.0, 0.0, 3.0];
        let mut out = Vec::new();
        NonDominated::default().filter(&f, &[0.0, 0.0], 3, &mut out);
        assert_eq!(out, vec![1]);
    }

    #[test]
    fn nan_is_never_kept() {
        let f = [0.0, f64::NAN, 1.0, 1.0];
        let mut out = Vec::new();
        NonDominated::default().filter(&f, &[0.0, 0.0], 2, &mut out);
        assert_eq!(out, vec![1]);
    }
}
