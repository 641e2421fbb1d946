//! Exact hypervolume contributions in 2 and 3 objectives, and the subset of a front chosen by
//! removing the least contributor repeatedly.
//!
//! The *contribution* of a point `p` of a set `S` is the volume that only `p` dominates up to the
//! reference point `r`: `C(p) = HV(S) − HV(S \ {p})` (all objectives minimised). Every point of
//! `S` counts, dominated ones included: a point `q` weakly dominated by `p` still covers part of
//! `p`'s box `[p, r]`, so it lowers `C(p)` (while `C(q) = 0`). Two equal points both contribute
//! 0. A point that is not strictly better than `r` in every objective dominates no volume: it
//! contributes 0 and lowers nobody's contribution.
//!
//! ## One contribution: the box of `p` cut by the corners `max(p, q)`
//! `C(p) = vol[p, r] − HV({max(p, q) : q ≠ p})` (Bringmann & Friedrich 2009, Lemma 1). Let
//! `J(q) = {j : q_j > p_j}`.
//! * `J(q) = ∅`: `q` weakly dominates `p`, so `C(p) = 0`.
//! * `J(q) = {j}`: the corner is `p` with `p_j` raised to `q_j`; it covers the whole slab
//!   `q_j ≤ y_j` of the box, so it only lowers the box's upper corner: `u_j = min q_j` over these
//!   `q` (and `r_j`).
//! * `|J(q)| ≥ 2`: the corner matters only if it lies strictly inside `[p, u)`. Then
//!   `p_j < q_j < u_j` for the first `j` of `J(q)`: `q` lies in a thin slab next to `p`.
//!
//! So `C(p) = vol[p, u] − HV(corners inside [p, u), reference u)`. Both the bound `u_j` and the
//! slab of objective `j` come from one scan of the points sorted by objective `j`, from `p_j`
//! upwards until the first point of the `J = {j}` kind. On a front of `n` mutually
//! non-dominated points such a point is near `p`: the scans visit `O(1)` points in 2
//! objectives (the staircase neighbour) and typically `O(√n)` in 3, and the corners are few
//! (their hypervolume: [`crate::indicators::hypervolume`]). Points weakly dominated by another
//! point are found once by [`NonDominated`] and a sort (duplicates); for them a dominating
//! *witness* is kept, searched again only when it is removed. This is the per-point
//! "delimiter" formulation; the asymptotically optimal all-contributions algorithms of
//! Emmerich & Fonseca (2011) and Guerreiro & Fonseca (2018, HVC3D, `O(n log n)`) give the same
//! values (the test fixture compares with moocore's implementation of the latter).
//!
//! ## Selection: greedy removal with lazy updates
//! [`select_by_contribution`] removes the least contributor (ties: the lowest index) until
//! `keep` points remain, never removing the extreme point of an objective while other points
//! are left. The hypervolume is submodular, so removing a point never lowers another's
//! contribution: a stale value is a lower bound. The points wait in a min-heap of possibly
//! stale values ("lazy greedy", Minoux 1978); the least is recomputed when popped and removed
//! only if its value is current, otherwise pushed back. This removes exactly the points that
//! recomputing every contribution after each removal would, and typically recomputes only a
//! few contributions per removal (the removed point's neighbours, whose values rose, and the
//! next candidate). Removed points leave the sorted orders lazily (they are compacted when
//! more than half of an order is dead).
//!
//! ## References
//! K. Bringmann, T. Friedrich, "Approximating the least hypervolume contributor: NP-hard in
//! general, but fast in practice", EMO 2009, LNCS 5467, 6–20, doi:10.1007/978-3-642-01020-0_6.
//! M. T. M. Emmerich, C. M. Fonseca, "Computing hypervolume contributions in low dimensions:
//! asymptotically optimal algorithm and complexity results", EMO 2011, LNCS 6576, 121–135,
//! doi:10.1007/978-3-642-19893-9_9.
//! A. P. Guerreiro, C. M. Fonseca, "Computing and updating hypervolume contributions in up to
//! four dimensions", *IEEE Trans. Evol. Comput.* 22 (2018) 449–463,
//! doi:10.1109/TEVC.2017.2729550.
//! M. Minoux, "Accelerated greedy algorithms for maximizing submodular set functions",
//! *Optimization Techniques*, LNCIS 7 (1978) 234–243, doi:10.1007/BFb0006528.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use super::NonDominated;
use super::ranked::Entry;
use crate::error::{Error, Result};
use crate::indicators::hypervolume;

/// Exact hypervolume contribution `HV(S) − HV(S \ {p})` of every point `p` of `front` (`n × k`,
/// row-major, `k = 2` or `3`) with respect to `reference` (length `k`), in `front`'s order (see
/// the module docs). The unit is the product of the objectives' units. Errors on a non-finite
/// value, a wrong length or `k` outside 2..=3.
pub fn contributions(front: &[f64], k: usize, reference: &[f64]) -> Result<Vec<f64>> {
    check(front, k, reference)?;
    match k {
        2 => all_contributions(&mut Live::<2>::new(front, reference)),
        _ => all_contributions(&mut Live::<3>::new(front, reference)),
    }
}

/// Indices (ascending) of the `keep` points of `front` (`n × k`, `k = 2` or `3`) left by
/// repeatedly removing the least hypervolume contributor with respect to `reference`, ties
/// broken by the lowest index; all indices when `keep >= n`. The extreme point of each
/// objective (least value, then lexicographically least, then lowest index) is removed only
/// when nothing else is left to remove. Errors as [`contributions`].
pub fn select_by_contribution(
    front: &[f64],
    k: usize,
    reference: &[f64],
    keep: usize,
) -> Result<Vec<usize>> {
    check(front, k, reference)?;
    let n = front.len() / k;
    if keep >= n {
        return Ok((0..n).collect());
    }
    let extremes: Vec<usize> = (0..k).map(|j| extreme_of(front, k, j)).collect();
    match k {
        2 => greedy(&mut Live::<2>::new(front, reference), &extremes, keep),
        _ => greedy(&mut Live::<3>::new(front, reference), &extremes, keep),
    }
}

/// The contribution of the point `p` (length `k`) to the set `others ∪ {p}` (`others`:
/// `m × k`, row-major) with respect to `reference`, in one scan of `others` by the module's
/// delimiter formulation: `vol[p, u] − HV(corners inside [p, u), reference u)`. For one point of
/// a set that changes ([`super::improve_by_swaps`]); [`contributions`] gives every point's.
/// Errors as [`contributions`] does.
pub fn contribution_to(p: &[f64], others: &[f64], reference: &[f64]) -> Result<f64> {
    let k = p.len();
    check(others, k, reference)?;
    check(p, k, reference)?;
    if p.iter().zip(reference).any(|(a, r)| a >= r) {
        return Ok(0.0);
    }
    // first scan: a weakly dominating point, and the bounds u_j from the points above p in
    // one objective only
    let mut upper = reference.to_vec();
    for q in others.chunks(k) {
        let mut above = (0..k).filter(|&j| q[j] > p[j]);
        match (above.next(), above.next()) {
            (None, _) => return Ok(0.0), // q weakly dominates p
            (Some(j), None) => upper[j] = upper[j].min(q[j]),
            _ => {}
        }
    }
    // second scan: the corners max(p, q) of the others strictly inside [p, u)
    let mut inside: Vec<f64> = Vec::new();
    for q in others.chunks(k) {
        let corner = q.iter().zip(p).map(|(a, b)| a.max(*b));
        // (the corner of a `J(q) = {j}` point has `c_j = q_j >= u_j`: never inside)
        if corner.clone().zip(&upper).all(|(c, u)| c < *u) {
            inside.extend(corner);
        }
    }
    let cube: f64 = (0..k).map(|i| (upper[i] - p[i]).max(0.0)).product();
    let covered = if inside.is_empty() || cube == 0.0 {
        0.0
    } else {
        hypervolume(&inside, &upper)?
    };
    Ok((cube - covered).max(0.0))
}

fn check(front: &[f64], k: usize, reference: &[f64]) -> Result<()> {
    if !(2..=3).contains(&k) {
        return Err(Error::invalid(
            "objectives",
            format!("hypervolume contributions need 2 or 3 objectives, not {k}"),
        ));
    }
    if reference.len() != k {
        return Err(Error::invalid(
            "reference",
            format!("{} values for {k} objectives", reference.len()),
        ));
    }
    if front.len() % k != 0 {
        return Err(Error::invalid(
            "front",
            format!("{} values is not a multiple of {k} objectives", front.len()),
        ));
    }
    if let Some(i) = front.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid("front", format!("value {i} is not finite")));
    }
    if let Some(i) = reference.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(format!("reference[{i}]"), "not finite"));
    }
    Ok(())
}

fn all_contributions<const K: usize>(live: &mut Live<K>) -> Result<Vec<f64>> {
    (0..live.points.len())
        .map(|i| live.contribution(i))
        .collect()
}

/// The lazy greedy removal (module docs); `extremes` are removed last.
fn greedy<const K: usize>(
    live: &mut Live<K>,
    extremes: &[usize],
    keep: usize,
) -> Result<Vec<usize>> {
    let n = live.points.len();
    let mut kept = vec![true; n];
    let mut heap = BinaryHeap::with_capacity(n);
    for i in (0..n).filter(|i| !extremes.contains(i)) {
        heap.push(Reverse(Entry::new(live.contribution(i)?, i, 0)));
    }
    let (mut left, mut removals) = (n, 0);
    while left > keep {
        let Some(Reverse(entry)) = heap.pop() else {
            // only extremes are left
            for i in (0..n).filter(|&i| kept[i]) {
                heap.push(Reverse(Entry::new(live.contribution(i)?, i, removals)));
            }
            continue;
        };
        if entry.stamp == removals {
            kept[entry.index] = false;
            live.remove(entry.index);
            left -= 1;
            removals += 1;
        } else {
            let value = live.contribution(entry.index)?;
            heap.push(Reverse(Entry::new(value, entry.index, removals)));
        }
    }
    Ok((0..n).filter(|&i| kept[i]).collect())
}

/// The point with the least objective `j`, then the lexicographically least, then the lowest
/// index (a non-dominated point).
pub(crate) fn extreme_of(front: &[f64], k: usize, j: usize) -> usize {
    let row = |i: usize| &front[i * k..(i + 1) * k];
    (0..front.len() / k)
        .min_by(|&a, &b| {
            row(a)[j]
                .total_cmp(&row(b)[j])
                .then_with(|| lexicographic(row(a), row(b)))
                .then(a.cmp(&b))
        })
        .expect("the front is not empty")
}

fn lexicographic(a: &[f64], b: &[f64]) -> Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.partial_cmp(y).unwrap_or(Ordering::Equal))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

/// A point in one of the sorted orders: its objectives (packed, so that a scan reads memory in
/// sequence) and its index.
#[derive(Clone, Copy, Debug)]
struct Slot<const K: usize> {
    f: [f64; K],
    index: usize,
}

/// The live points of a set of `K`-objective points, sorted once per objective, with the
/// buffers of one contribution.
struct Live<const K: usize> {
    points: Vec<[f64; K]>,
    reference: [f64; K],
    /// Inside the reference box and not removed.
    alive: Vec<bool>,
    /// Per objective: the points inside the reference box by (value, index); removed points
    /// stay until compaction.
    orders: [Vec<Slot<K>>; K],
    dead: usize,
    /// May be weakly dominated by another point (only these need a witness).
    shadowed: Vec<bool>,
    witness: Vec<Option<usize>>,
    corners: Vec<f64>,
}

impl<const K: usize> Live<K> {
    /// The set `f` (`n × K`, finite) with reference point `reference` (finite).
    fn new(f: &[f64], reference: &[f64]) -> Self {
        let points: Vec<[f64; K]> = f
            .chunks_exact(K)
            .map(|p| p.try_into().expect("K values"))
            .collect();
        let reference: [f64; K] = reference.try_into().expect("K values");
        let alive: Vec<bool> = points
            .iter()
            .map(|p| p.iter().zip(&reference).all(|(a, r)| a < r))
            .collect();
        let inside: Vec<Slot<K>> = (0..points.len())
            .filter(|&i| alive[i])
            .map(|i| Slot {
                f: points[i],
                index: i,
            })
            .collect();
        let orders = std::array::from_fn(|j| {
            let mut o = inside.clone();
            o.sort_unstable_by(|a, b| a.f[j].total_cmp(&b.f[j]).then(a.index.cmp(&b.index)));
            o
        });
        // weakly dominated by another point: not among the non-dominated first copies, or one
        // of several equal points
        let violations: Vec<f64> = alive
            .iter()
            .map(|&a| if a { 0.0 } else { f64::INFINITY })
            .collect();
        let mut front = Vec::new();
        NonDominated::default().filter(f, &violations, K, &mut front);
        let mut shadowed = alive.clone();
        for &i in &front {
            shadowed[i] = false;
        }
        let mut sorted = inside;
        sorted.sort_unstable_by(|a, b| lexicographic(&a.f, &b.f));
        for w in sorted.windows(2) {
            if w[0].f == w[1].f {
                shadowed[w[0].index] = true;
                shadowed[w[1].index] = true;
            }
        }
        Self {
            witness: vec![None; points.len()],
            points,
            reference,
            alive,
            orders,
            dead: 0,
            shadowed,
            corners: Vec::new(),
        }
    }

    /// Removes point `i` from the live set.
    fn remove(&mut self, i: usize) {
        if !self.alive[i] {
            return;
        }
        self.alive[i] = false;
        self.dead += 1;
        if 2 * self.dead > self.orders[0].len() {
            let alive = &self.alive;
            for order in &mut self.orders {
                order.retain(|s| alive[s.index]);
            }
            self.dead = 0;
        }
    }

    /// Whether a live point other than `p` weakly dominates it (a witness is kept).
    fn is_shadowed(&mut self, p: usize) -> bool {
        if !self.shadowed[p] {
            return false;
        }
        if let Some(w) = self.witness[p]
            && self.alive[w]
        {
            return true;
        }
        let pp = self.points[p];
        let order = &self.orders[0];
        let end = order.partition_point(|s| s.f[0] <= pp[0]);
        let found = order[..end]
            .iter()
            .find(|s| {
                s.index != p && self.alive[s.index] && s.f.iter().zip(&pp).all(|(a, b)| a <= b)
            })
            .map(|s| s.index);
        self.witness[p] = found;
        // removals never make a point dominated again
        self.shadowed[p] = found.is_some();
        found.is_some()
    }

    /// The contribution of point `p` among the live points (0 for a removed point).
    fn contribution(&mut self, p: usize) -> Result<f64> {
        if !self.alive[p] || self.is_shadowed(p) {
            return Ok(0.0);
        }
        let pp = self.points[p];
        // the bounds u_j and the slabs (p_j, u_j) of the sorted orders
        let mut upper = self.reference;
        let mut slabs = [(0, 0); K];
        for j in 0..K {
            let order = &self.orders[j];
            let start = order.partition_point(|s| s.f[j] <= pp[j]);
            let mut end = order.len();
            for (at, s) in order[start..].iter().enumerate() {
                // J(q) = {j}: the slab above q_j is covered (`&`, not `&&`: one branch per
                // point, rarely taken)
                let below = (0..K).fold(true, |all, i| all & (i == j || s.f[i] <= pp[i]));
                if below && self.alive[s.index] {
                    upper[j] = s.f[j];
                    end = start + at;
                    break;
                }
            }
            slabs[j] = (start, end);
        }
        // the corners with j first in J(q), |J(q)| >= 2, strictly inside [p, u)
        self.corners.clear();
        for (j, &(start, end)) in slabs.iter().enumerate().take(K - 1) {
            for s in &self.orders[j][start..end] {
                let corner: [f64; K] = std::array::from_fn(|i| s.f[i].max(pp[i]));
                let inside = (0..K).fold(true, |all, i| {
                    all & (i >= j || s.f[i] <= pp[i]) & (corner[i] < upper[i])
                });
                if inside && self.alive[s.index] {
                    self.corners.extend_from_slice(&corner);
                }
            }
        }
        let cube: f64 = (0..K).map(|i| upper[i] - pp[i]).product();
        let covered = if self.corners.is_empty() {
            0.0
        } else {
            hypervolume(&self.corners, &upper)?
        };
        Ok((cube - covered).max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::SwarmRng;

    /// `HV(S) − HV(S \ {p})` for every `p`, by the indicator itself.
    fn brute_contributions(f: &[f64], k: usize, r: &[f64]) -> Vec<f64> {
        let n = f.len() / k;
        let total = hypervolume(f, r).unwrap();
        (0..n)
            .map(|i| {
                let rest: Vec<f64> = (0..n)
                    .filter(|&j| j != i)
                    .flat_map(|j| f[j * k..(j + 1) * k].to_vec())
                    .collect();
                total - hypervolume(&rest, r).unwrap()
            })
            .collect()
    }

    /// The definition of the selection: recompute every contribution after each removal.
    fn brute_select(f: &[f64], k: usize, r: &[f64], keep: usize) -> Vec<usize> {
        let n = f.len() / k;
        let extremes: Vec<usize> = (0..k).map(|j| extreme_of(f, k, j)).collect();
        let mut kept: Vec<usize> = (0..n).collect();
        while kept.len() > keep {
            let sub: Vec<f64> = kept
                .iter()
                .flat_map(|&i| f[i * k..(i + 1) * k].to_vec())
                .collect();
            let c = brute_contributions(&sub, k, r);
            let only_extremes = kept.iter().all(|i| extremes.contains(i));
            let pos = (0..kept.len())
                .filter(|&s| only_extremes || !extremes.contains(&kept[s]))
                .min_by(|&a, &b| c[a].total_cmp(&c[b]).then(a.cmp(&b)))
                .unwrap();
            kept.remove(pos);
        }
        kept
    }

    /// `n` points with coordinates on the integer grid `0..=side`, reference `side - 1` in each
    /// objective (so some points lie outside it): ties, duplicates and dominated points are
    /// common, and every volume is an exact integer.
    fn grid_points(rng: &mut SwarmRng, n: usize, k: usize, side: usize) -> Vec<f64> {
        (0..n * k).map(|_| rng.index(side + 1) as f64).collect()
    }

    /// `n` mutually non-dominated points scattered about the simplex `Σ f = 1`.
    fn simplex_points(rng: &mut SwarmRng, n: usize, k: usize) -> Vec<f64> {
        let mut f = Vec::with_capacity(n * k);
        for _ in 0..n {
            let p: Vec<f64> = (0..k).map(|_| rng.unit()).collect();
            let s = p.iter().sum::<f64>() / (1.0 + 0.02 * rng.unit());
            f.extend(p.iter().map(|v| v / s));
        }
        f
    }

    #[test]
    fn contributions_match_brute_force_on_grid_sets() {
        let mut rng = SwarmRng::new(3);
        for case in 0..300 {
            let k = 2 + case % 2;
            let n = 1 + rng.index(40);
            let side = 3 + rng.index(8);
            let f = grid_points(&mut rng, n, k, side);
            let r = vec![side as f64 - 1.0; k];
            // exact integers on both sides
            assert_eq!(
                contributions(&f, k, &r).unwrap(),
                brute_contributions(&f, k, &r),
                "case {case}: {f:?}"
            );
        }
    }

    #[test]
    fn contributions_match_brute_force_near_a_simplex() {
        let mut rng = SwarmRng::new(4);
        for (k, n) in [(2, 300), (3, 300), (3, 40)] {
            for _ in 0..3 {
                let mut f = simplex_points(&mut rng, n, k);
                // a few dominated points and a duplicate
                f.extend_from_within(..k);
                let shifted: Vec<f64> = f[k..2 * k].iter().map(|v| v + 0.01).collect();
                f.extend(shifted);
                let r = vec![1.1; k];
                let got = contributions(&f, k, &r).unwrap();
                let want = brute_contributions(&f, k, &r);
                let scale = hypervolume(&f, &r).unwrap();
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert!((g - w).abs() <= 1e-12 * scale, "point {i}: {g} vs {w}");
                }
                assert_eq!(got[0], 0.0, "a duplicate contributes nothing");
            }
        }
    }

    /// Expected values from moocore 0.3.2 (Python, `pip install moocore`):
    /// `moocore.hv_contributions(points, ref=[1, …], ignore_dominated=False)`, which implements
    /// Guerreiro & Fonseca's HVC3D. Row 12 duplicates row 3; row 14 is dominated; row 15 is
    /// weakly dominated only by row 2 and lowers its contribution.
    #[test]
    fn contributions_match_moocore() {
        let f3 = [
            [0.05, 0.62, 0.71],
            [0.12, 0.45, 0.80],
            [0.20, 0.30, 0.77],
            [0.33, 0.18, 0.60],
            [0.41, 0.52, 0.21],
            [0.58, 0.09, 0.44],
            [0.66, 0.31, 0.12],
            [0.74, 0.05, 0.35],
            [0.90, 0.22, 0.03],
            [0.27, 0.70, 0.26],
            [0.15, 0.88, 0.30],
            [0.50, 0.40, 0.33],
            [0.33, 0.18, 0.60],
            [0.45, 0.45, 0.40],
            [0.70, 0.60, 0.50],
            [0.21, 0.31, 0.78],
        ];
        let want3 = [
            0.011290000000000022,
            0.00272,
            0.001044000000000045,
            0.0,
            0.011724000000000068,
            0.01254400000000011,
            0.02203200000000005,
            0.011098000000000052,
            0.009090000000000042,
            0.010428000000000104,
            0.00590400000000002,
            0.0023040000000000838,
            0.0,
            0.0007000000000000339,
            0.0,
            0.0,
        ];
        let f2 = [
            [0.1, 0.9],
            [0.2, 0.7],
            [0.35, 0.5],
            [0.5, 0.45],
            [0.7, 0.2],
            [0.9, 0.05],
            [0.35, 0.5],
            [0.4, 0.6],
            [0.25, 0.75],
        ];
        let want2 = [
            0.009999999999999998,
            0.015000000000000005,
            0.0,
            0.009999999999999995,
            0.05000000000000002,
            0.015,
            0.0,
            0.0,
            0.0,
        ];
        let got3 = contributions(f3.as_flattened(), 3, &[1.0; 3]).unwrap();
        let got2 = contributions(f2.as_flattened(), 2, &[1.0; 2]).unwrap();
        for (got, want) in [(&got3[..], &want3[..]), (&got2[..], &want2[..])] {
            for (i, (g, w)) in got.iter().zip(want).enumerate() {
                assert!((g - w).abs() < 1e-12, "point {i}: {g} vs moocore {w}");
            }
        }
    }

    #[test]
    fn selection_matches_brute_force_greedy() {
        let mut rng = SwarmRng::new(5);
        for case in 0..120 {
            let k = 2 + case % 2;
            let n = 1 + rng.index(30);
            let side = 4 + rng.index(12);
            let f = if case % 3 == 0 {
                // a front with its grid-rounded copies: near-ties
                simplex_points(&mut rng, n, k)
                    .iter()
                    .map(|v| (v * side as f64).round())
                    .collect()
            } else {
                grid_points(&mut rng, n, k, side)
            };
            let r = vec![side as f64; k];
            let keep = rng.index(n + 2);
            assert_eq!(
                select_by_contribution(&f, k, &r, keep).unwrap(),
                brute_select(&f, k, &r, keep),
                "case {case}, keep {keep}: {f:?}"
            );
        }
    }

    #[test]
    fn selection_keeps_the_extremes_and_spreads() {
        let mut rng = SwarmRng::new(6);
        let f = simplex_points(&mut rng, 500, 3);
        let kept = select_by_contribution(&f, 3, &[1.1; 3], 50).unwrap();
        assert_eq!(kept.len(), 50);
        for j in 0..3 {
            assert!(kept.contains(&extreme_of(&f, 3, j)));
        }
        // the greedy subset beats the first 50 points by hypervolume
        let subset: Vec<f64> = kept
            .iter()
            .flat_map(|&i| f[i * 3..(i + 1) * 3].to_vec())
            .collect();
        assert!(
            hypervolume(&subset, &[1.1; 3]).unwrap() > hypervolume(&f[..150], &[1.1; 3]).unwrap()
        );
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(contributions(&[0.0, f64::NAN], 2, &[1.0, 1.0]).is_err());
        assert!(contributions(&[0.0, 1.0], 2, &[1.0, f64::INFINITY]).is_err());
        assert!(contributions(&[0.0, 1.0, 2.0], 2, &[1.0, 1.0]).is_err());
        assert!(contributions(&[0.0; 4], 4, &[1.0; 4]).is_err());
        assert!(select_by_contribution(&[0.0; 3], 3, &[1.0; 2], 1).is_err());
        assert_eq!(contributions(&[], 3, &[1.0; 3]).unwrap(), Vec::<f64>::new());
        assert_eq!(
            select_by_contribution(&[], 3, &[1.0; 3], 5).unwrap(),
            Vec::<usize>::new()
        );
    }
}
