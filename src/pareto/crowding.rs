//! Thinning a mutually non-dominated set by crowding distance, one point at a time.
//!
//! The crowding distance of a point (NSGA-II, Deb et al. 2002) is `Σ_j (f_j(next) − f_j(prev))
//! / (f_j,max − f_j,min)` over the objectives `j`, with `prev` and `next` its neighbours in the
//! order of objective `j` (ties by index); a point first or last in some order has an infinite
//! distance, so the extremes of every objective are kept. A zero range adds 0.
//!
//! [`CrowdingPruner::prune`] removes the point of least distance (ties: the lowest index),
//! updates the distances of its neighbours, and repeats until `keep` points are left (the
//! iterative pruning of Kukkonen & Deb 2006, which avoids the holes that removing all of the
//! excess by one distance computation leaves in crowded regions). Each objective's order is a
//! doubly linked list, so a removal unlinks the point and recomputes at most `2k` distances; the
//! distances wait in a min-heap whose stale entries are skipped by a per-point version. Cost:
//! `O(k n log n)` for the sorts and the initial heap, then `O(k log n)` per removed point.
//!
//! A large excess (more than an eighth of the points, e.g. 10⁶ offers thinned to a few
//! thousand) is first removed in rounds: each round computes every distance, walks the
//! quarter of the points (at most the excess) of least distance in order and removes a point
//! unless a neighbour of it was removed earlier in the same round. A removed point's distance
//! is therefore current when it goes, no two neighbours go in one round (no holes wider than
//! one point), and each round costs one sort, `O(n log n)`; a round removes up to a quarter of
//! the points, so `O(log(n / keep))` rounds bring the excess to an eighth, and the exact
//! one-at-a-time removal does the rest. Deterministic: no random draws, and the same input
//! gives the same survivors.
//!
//! ## References
//! K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective genetic
//! algorithm: NSGA-II", *IEEE Trans. Evol. Comput.* 6 (2002) 182–197, doi:10.1109/4235.996017.
//! S. Kukkonen, K. Deb, "Improved pruning of non-dominated solutions based on crowding distance
//! for bi-objective optimization problems", IEEE CEC 2006, 1179–1186,
//! doi:10.1109/CEC.2006.1688443.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::ranked::Entry;

const NONE: usize = usize::MAX;

/// Reusable buffers of the crowding-distance pruning.
#[derive(Clone, Debug, Default)]
pub struct CrowdingPruner {
    order: Vec<usize>,
    /// `prev[j * n + i]`, `next[j * n + i]`: neighbours of `i` in objective `j` (`NONE` at an
    /// end).
    prev: Vec<usize>,
    next: Vec<usize>,
    scale: Vec<f64>,
    version: Vec<usize>,
    alive: Vec<bool>,
    heap: BinaryHeap<Reverse<Entry>>,
    /// The batch rounds: every point's current distance, the live points by distance,
    /// whether a neighbour went in this round, and the points so touched.
    dist: Vec<f64>,
    ranked: Vec<Entry>,
    touched: Vec<bool>,
    changed: Vec<usize>,
}

impl CrowdingPruner {
    /// Removes points of `objectives` (`n × k`, row-major, finite) by least crowding distance
    /// until `keep` are left (see the module docs) and returns which are kept (length `n`).
    pub fn prune(&mut self, objectives: &[f64], k: usize, keep: usize) -> &[bool] {
        let n = objectives.len().checked_div(k).unwrap_or(0);
        self.alive.clear();
        self.alive.resize(n, true);
        if keep >= n {
            return &self.alive;
        }
        let f = |i: usize, j: usize| objectives[i * k + j];
        self.prev.clear();
        self.prev.resize(k * n, NONE);
        self.next.clear();
        self.next.resize(k * n, NONE);
        self.scale.clear();
        for j in 0..k {
            self.order.clear();
            self.order.extend(0..n);
            self.order
                .sort_unstable_by(|&a, &b| f(a, j).total_cmp(&f(b, j)).then(a.cmp(&b)));
            for w in self.order.windows(2) {
                self.next[j * n + w[0]] = w[1];
                self.prev[j * n + w[1]] = w[0];
            }
            let range = f(self.order[n - 1], j) - f(self.order[0], j);
            self.scale.push(if range > 0.0 { 1.0 / range } else { 0.0 });
        }
        let mut left = n;
        if 8 * (left - keep) > left {
            self.dist.clear();
            for i in 0..n {
                let d = self.distance(objectives, k, i);
                self.dist.push(d);
            }
        }
        while 8 * (left - keep) > left {
            left -= self.round(objectives, k, left - keep);
        }
        self.version.clear();
        self.version.resize(n, 0);
        self.heap.clear();
        for i in (0..n).filter(|&i| self.alive[i]) {
            let d = self.distance(objectives, k, i);
            self.heap.push(Reverse(Entry::new(d, i, 0)));
        }
        while left > keep {
            let Reverse(e) = self.heap.pop().expect("more points than keep are alive");
            if e.stamp != self.version[e.index] {
                continue;
            }
            let i = e.index;
            self.unlink(k, i);
            left -= 1;
            for j in 0..k {
                for m in [self.prev[j * n + i], self.next[j * n + i]] {
                    if m != NONE {
                        self.version[m] += 1;
                        let d = self.distance(objectives, k, m);
                        self.heap.push(Reverse(Entry::new(d, m, self.version[m])));
                    }
                }
            }
        }
        &self.alive
    }

    /// One round of batch removal (module docs) of at most `excess` points; returns how many
    /// were removed.
    fn round(&mut self, objectives: &[f64], k: usize, excess: usize) -> usize {
        let n = self.alive.len();
        self.ranked.clear();
        self.ranked.extend(
            (0..n)
                .filter(|&i| self.alive[i])
                .map(|i| Entry::new(self.dist[i], i, 0)),
        );
        let walk = excess.min(self.ranked.len() / 4).max(1);
        self.ranked.select_nth_unstable(walk - 1);
        self.ranked[..walk].sort_unstable();
        self.touched.clear();
        self.touched.resize(n, false);
        self.changed.clear();
        let mut removed = 0;
        for r in 0..walk {
            let i = self.ranked[r].index;
            if self.touched[i] {
                continue;
            }
            for j in 0..k {
                for m in [self.prev[j * n + i], self.next[j * n + i]] {
                    if m != NONE && !self.touched[m] {
                        self.touched[m] = true;
                        self.changed.push(m);
                    }
                }
            }
            self.unlink(k, i);
            removed += 1;
        }
        // only the removed points' neighbours have new distances
        for c in 0..self.changed.len() {
            let m = self.changed[c];
            if self.alive[m] {
                self.dist[m] = self.distance(objectives, k, m);
            }
        }
        removed
    }

    /// Removes live point `i` from every objective's list.
    fn unlink(&mut self, k: usize, i: usize) {
        let n = self.alive.len();
        self.alive[i] = false;
        for j in 0..k {
            let (p, q) = (self.prev[j * n + i], self.next[j * n + i]);
            if p != NONE {
                self.next[j * n + p] = q;
            }
            if q != NONE {
                self.prev[j * n + q] = p;
            }
        }
    }

    /// Crowding distance of live point `i`.
    fn distance(&self, objectives: &[f64], k: usize, i: usize) -> f64 {
        let n = self.alive.len();
        let mut d = 0.0;
        for j in 0..k {
            let (p, q) = (self.prev[j * n + i], self.next[j * n + i]);
            if p == NONE || q == NONE {
                return f64::INFINITY;
            }
            d += (objectives[q * k + j] - objectives[p * k + j]) * self.scale[j];
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::SwarmRng;

    /// The definition, recomputing every distance and neighbour from scratch: batch rounds
    /// while the excess is above an eighth, then one point at a time.
    fn brute(f: &[f64], k: usize, keep: usize) -> Vec<bool> {
        let n = f.len() / k;
        let mut alive = vec![true; n];
        let scale: Vec<f64> = (0..k)
            .map(|j| {
                let (lo, hi) = (0..n).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
                    (lo.min(f[i * k + j]), hi.max(f[i * k + j]))
                });
                if hi > lo { 1.0 / (hi - lo) } else { 0.0 }
            })
            .collect();
        // the live points in the order of objective j
        let order = |alive: &[bool], j: usize| -> Vec<usize> {
            let mut o: Vec<usize> = (0..n).filter(|&i| alive[i]).collect();
            o.sort_by(|&a, &b| f[a * k + j].total_cmp(&f[b * k + j]).then(a.cmp(&b)));
            o
        };
        let distances = |alive: &[bool]| -> Vec<f64> {
            let mut dist = vec![0.0; n];
            for j in 0..k {
                let o = order(alive, j);
                dist[o[0]] = f64::INFINITY;
                dist[o[o.len() - 1]] = f64::INFINITY;
                for w in o.windows(3) {
                    dist[w[1]] += (f[w[2] * k + j] - f[w[0] * k + j]) * scale[j];
                }
            }
            dist
        };
        let by_distance = |alive: &[bool], dist: &[f64]| -> Vec<usize> {
            let mut live: Vec<usize> = (0..n).filter(|&i| alive[i]).collect();
            live.sort_by(|&a, &b| dist[a].total_cmp(&dist[b]).then(a.cmp(&b)));
            live
        };
        let mut left = n;
        while left > keep {
            let dist = distances(&alive);
            let ranked = by_distance(&alive, &dist);
            if 8 * (left - keep) <= left {
                alive[ranked[0]] = false;
                left -= 1;
                continue;
            }
            let walk = (left - keep).min(left / 4).max(1);
            let mut touched = vec![false; n];
            for &i in &ranked[..walk] {
                if touched[i] {
                    continue;
                }
                for j in 0..k {
                    let o = order(&alive, j);
                    let at = o.iter().position(|&m| m == i).unwrap();
                    if at > 0 {
                        touched[o[at - 1]] = true;
                    }
                    if at + 1 < o.len() {
                        touched[o[at + 1]] = true;
                    }
                }
                alive[i] = false;
                left -= 1;
            }
        }
        alive
    }

    #[test]
    fn matches_recomputing_every_distance() {
        let mut rng = SwarmRng::new(9);
        let mut pruner = CrowdingPruner::default();
        for case in 0..200 {
            let k = 2 + case % 3;
            let n = 1 + rng.index(if case % 4 == 0 { 400 } else { 50 });
            // integer values: exact sums, many ties
            let f: Vec<f64> = (0..n * k).map(|_| rng.index(10) as f64).collect();
            let keep = rng.index(n + 1);
            assert_eq!(
                pruner.prune(&f, k, keep),
                brute(&f, k, keep).as_slice(),
                "case {case}"
            );
        }
    }
}
