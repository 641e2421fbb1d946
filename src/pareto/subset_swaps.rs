//! Improving a hypervolume subset by single swaps (a 1-exchange local search).
//!
//! Greedy removal of the least contributor ([`super::select_by_contribution`]) is not optimal:
//! a point removed early cannot come back when later removals change its neighbourhood. After it,
//! [`improve_by_swaps`] tries, for each selected point `i` in turn, to replace it by one of the
//! `neighbours` unselected points nearest to it (Euclidean, in the objective space as given),
//! and takes the replacement that raises `HV(S)` most, if any does. A pass visits every point;
//! the search stops after a pass without a swap or after `passes` passes. Every swap raises the
//! hypervolume, so the result is never worse than the greedy one. Swapping with near points
//! only is the usual restriction of such local searches: the µ-optimal distributions on a
//! front differ from a greedy one by local shifts (Auger, Bader, Brockhoff, Zitzler 2009).
//!
//! A swap's gain is `HV(S − i + j) − HV(S) = C_j(S − i + j) − C_i(S)`, two single-point
//! contributions ([`super::contribution::contribution_to`]): per point and pass, `neighbours + 1`
//! scans of the selection.
//!
//! ## References
//! A. Auger, J. Bader, D. Brockhoff, E. Zitzler, "Theory of the hypervolume indicator: optimal
//! µ-distributions and the choice of the reference point", FOGA 2009, 87–102,
//! doi:10.1145/1527125.1527138.

use super::contribution::contribution_to;
use crate::error::Result;
use crate::indicators::hypervolume;

/// The selection `selected` (indices into `front`, `n × k` row-major) improved by single swaps
/// with respect to `reference` (see the module docs); points with `fixed[i]` stay. The result
/// is sorted ascending. Errors as [`hypervolume`] does.
pub fn improve_by_swaps(
    front: &[f64],
    k: usize,
    reference: &[f64],
    selected: &[usize],
    fixed: &[bool],
    neighbours: usize,
    passes: usize,
) -> Result<Vec<usize>> {
    let n = front.len() / k;
    let row = |i: usize| &front[i * k..(i + 1) * k];
    let mut chosen = vec![false; n];
    for &i in selected {
        chosen[i] = true;
    }
    let mut set: Vec<usize> = selected.to_vec();
    let flat =
        |set: &[usize]| -> Vec<f64> { set.iter().flat_map(|&i| row(i).iter().copied()).collect() };
    let mut current = hypervolume(&flat(&set), reference)?;
    for _ in 0..passes {
        let mut swapped = false;
        for slot in 0..set.len() {
            let i = set[slot];
            if fixed[i] {
                continue;
            }
            // the unselected points nearest to i
            let mut near: Vec<(f64, usize)> = (0..n)
                .filter(|&j| !chosen[j])
                .map(|j| {
                    let d: f64 = row(i)
                        .iter()
                        .zip(row(j))
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum();
                    (d, j)
                })
                .collect();
            let m = neighbours.min(near.len());
            if m == 0 {
                continue;
            }
            near.select_nth_unstable_by(m - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            near.truncate(m);
            near.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            // HV(S − i + j) − HV(S) = C_j(S − i + j) − C_i(S)
            let others: Vec<usize> = set.iter().copied().filter(|&s| s != i).collect();
            let others = flat(&others);
            let own = contribution_to(row(i), &others, reference)?;
            let mut best: Option<(f64, usize)> = None;
            for &(_, j) in &near {
                let gain = contribution_to(row(j), &others, reference)? - own;
                if gain > best.map_or(1e-12 * current, |b| b.0) {
                    best = Some((gain, j));
                }
            }
            if let Some((gain, j)) = best {
                chosen[i] = false;
                chosen[j] = true;
                set[slot] = j;
                current += gain;
                swapped = true;
            }
        }
        if !swapped {
            break;
        }
    }
    set.sort_unstable();
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pareto::select_by_contribution;

    /// `n` points on the concave front `f1² + f2² = 1` (2-D), at angles drawn from `seed`.
    fn arc(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .flat_map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let t = (s >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::FRAC_PI_2;
                [1.0 - t.sin(), 1.0 - t.cos()]
            })
            .collect()
    }

    #[test]
    fn swaps_never_lower_the_greedy_hypervolume_and_end_at_a_local_optimum() {
        let reference = [1.1, 1.1];
        for seed in 1..20 {
            let front = arc(12, seed);
            let greedy = select_by_contribution(&front, 2, &reference, 4).unwrap();
            let fixed = vec![false; 12];
            let swapped = improve_by_swaps(&front, 2, &reference, &greedy, &fixed, 11, 50).unwrap();
            let hv = |s: &[usize]| {
                let f: Vec<f64> = s
                    .iter()
                    .flat_map(|&i| front[2 * i..2 * i + 2].to_vec())
                    .collect();
                hypervolume(&f, &reference).unwrap()
            };
            assert!(hv(&swapped) >= hv(&greedy));
            // with every other point a neighbour, no single swap improves the result
            for slot in 0..swapped.len() {
                for j in (0..12).filter(|j| !swapped.contains(j)) {
                    let mut t = swapped.clone();
                    t[slot] = j;
                    assert!(hv(&t) <= hv(&swapped) * (1.0 + 1e-12), "seed {seed}");
                }
            }
        }
    }

    #[test]
    fn one_contribution_matches_the_difference_of_hypervolumes() {
        // random 3-D sets with ties (values on a grid of 8), dominated points included
        let mut s = 7u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) % 8) as f64 / 8.0
        };
        let reference = [1.05, 1.1, 1.2];
        for _ in 0..200 {
            let m = 1 + (next() * 16.0) as usize;
            let others: Vec<f64> = (0..3 * m).map(|_| next()).collect();
            let p = [next(), next(), next()];
            let all: Vec<f64> = others.iter().chain(&p).copied().collect();
            let brute =
                hypervolume(&all, &reference).unwrap() - hypervolume(&others, &reference).unwrap();
            let c = contribution_to(&p, &others, &reference).unwrap();
            assert!((c - brute).abs() < 1e-12, "{c} vs {brute}");
        }
    }

    #[test]
    fn fixed_points_stay() {
        let reference = [1.1, 1.1];
        let front = arc(10, 3);
        let start: Vec<usize> = (0..3).collect();
        let mut fixed = vec![false; 10];
        fixed[0] = true;
        let out = improve_by_swaps(&front, 2, &reference, &start, &fixed, 9, 10).unwrap();
        assert!(out.contains(&0));
        assert_eq!(out.len(), 3);
    }
}
