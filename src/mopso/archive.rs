//! The external archive: the non-dominated solutions found so far (paper Section 3.3), capped.
//!
//! Every iteration *every* particle's new position is offered ([`Archive::update`]), not only
//! the particles that were non-dominated at some earlier point. The update:
//! 1. screens a large batch (4,096 or more offers, 2 or 3 objectives): a
//!    [`DominanceScreen`] over the feasible members and the front of a strided sample of
//!    16,384 offers discards every offer that it proves strictly dominated, and every
//!    infeasible offer once a feasible solution is known, in `O(1)` each. A discarded offer
//!    could not have survived step 2 and dominates nothing that a survivor does not, so the
//!    result is exactly that of filtering every offer;
//! 2. filters the constraint-non-dominated set of the current members and the remaining
//!    offers, in one pass ([`NonDominated`], `O((A + N) log(A + N))` for 2 or 3 objectives
//!    with `A` members and `N` offers); an offer equal in every objective to a member, or to
//!    an earlier offer, is a duplicate and dropped (the member is kept). Only the objectives
//!    take part; decision vectors and constraint values are copied once, for the survivors;
//! 3. if more than `cap` remain, deletes the excess ([`Truncation`]): by eq. 53-54 roulette
//!    over the adaptive grid of the merged set (a crowded cell first, then a uniform member of
//!    it; `O(excess · cells)`, the paper's improved variant), uniformly at random (traditional),
//!    or one at a time by least crowding distance ([`CrowdingPruner`], deterministic,
//!    `O(k n log n)`), which keeps the extremes and thins a large archive evenly.
//!
//! The members are therefore always mutually constraint-non-dominated, distinct in objective
//! space and at most `cap`, in lexicographic order of their objectives. Once a feasible
//! solution has been offered the archive holds only feasible ones (a feasible solution
//! constraint-dominates every infeasible one). All buffers are reused between updates.

use super::grid::Grid;
use super::rng::SwarmRng;
use super::roulette::DeletionWheel;
use crate::pareto::{CrowdingPruner, DominanceScreen, NonDominated};

/// Batches of at least this many offers are screened (step 1 of the update).
const SCREEN_MIN: usize = 4096;

/// Offers in the screen's strided sample (at most; 4 times fewer measured 25 % slower at 10⁶
/// offers behind a front).
const SCREEN_SAMPLE: usize = 16_384;

/// How the archive deletes members above its cap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Truncation {
    /// Eq. 53-54 roulette over the adaptive grid (eq. 51).
    Grid {
        /// Divisions per objective `n_d`.
        divisions: usize,
        /// Grid expansion ratio `α`.
        alpha: f64,
        /// Deletion pressure `σ`.
        sigma: f64,
    },
    /// Uniformly random members (traditional MOPSO).
    Random,
    /// The least crowding distance, one member at a time ([`CrowdingPruner`]); draws nothing.
    /// For a large archive that keeps every non-dominated solution up to a large cap.
    Crowding,
}

/// Members stored row-major: decision vectors, objectives, constraint values, violations.
#[derive(Clone, Debug, Default)]
struct Rows {
    x: Vec<f64>,
    f: Vec<f64>,
    g: Vec<f64>,
    v: Vec<f64>,
}

impl Rows {
    fn clear(&mut self) {
        self.x.clear();
        self.f.clear();
        self.g.clear();
        self.v.clear();
    }

    fn push_from(
        &mut self,
        (nv, k, c): (usize, usize, usize),
        x: &[f64],
        f: &[f64],
        g: &[f64],
        v: &[f64],
        i: usize,
    ) {
        self.x.extend_from_slice(&x[i * nv..(i + 1) * nv]);
        self.f.extend_from_slice(&f[i * k..(i + 1) * k]);
        self.g.extend_from_slice(&g[i * c..(i + 1) * c]);
        self.v.push(v[i]);
    }
}

/// The capped archive of non-dominated solutions.
#[derive(Clone, Debug)]
pub struct Archive {
    n_vars: usize,
    k: usize,
    n_cons: usize,
    cap: usize,
    members: Rows,
    /// The next members, built from `members` and the offers.
    next: Rows,
    nd: NonDominated,
    screen: DominanceScreen,
    /// Objectives and violations of the screen's sample of the offers.
    sample_f: Vec<f64>,
    sample_v: Vec<f64>,
    /// The sample's front (indices into it).
    front: Vec<usize>,
    /// Objectives and violations of the members, then of the offers the screen left.
    pool_f: Vec<f64>,
    pool_v: Vec<f64>,
    /// Batch index of every pool entry after the members.
    pool_source: Vec<usize>,
    survivors: Vec<usize>,
    alive: Vec<bool>,
    deletable: Vec<usize>,
    selected_f: Vec<f64>,
    grid: Grid,
    wheel: DeletionWheel,
    pruner: CrowdingPruner,
}

impl Archive {
    /// An empty archive for `n_vars` decision variables, `k` objectives and `n_cons`
    /// constraints, holding at most `cap >= 1` members.
    pub fn new(n_vars: usize, k: usize, n_cons: usize, cap: usize) -> Self {
        Self {
            n_vars,
            k,
            n_cons,
            cap: cap.max(1),
            members: Rows::default(),
            next: Rows::default(),
            nd: NonDominated::default(),
            screen: DominanceScreen::default(),
            sample_f: Vec::new(),
            sample_v: Vec::new(),
            front: Vec::new(),
            pool_f: Vec::new(),
            pool_v: Vec::new(),
            pool_source: Vec::new(),
            survivors: Vec::new(),
            alive: Vec::new(),
            deletable: Vec::new(),
            selected_f: Vec::new(),
            grid: Grid::default(),
            wheel: DeletionWheel::default(),
            pruner: CrowdingPruner::default(),
        }
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.members.v.len()
    }

    /// Whether the archive is empty.
    pub fn is_empty(&self) -> bool {
        self.members.v.is_empty()
    }

    /// Constraint values per member.
    pub fn n_constraints(&self) -> usize {
        self.n_cons
    }

    /// The cap.
    pub fn cap(&self) -> usize {
        self.cap
    }

    /// Decision vector of member `i`.
    pub fn position(&self, i: usize) -> &[f64] {
        &self.members.x[i * self.n_vars..(i + 1) * self.n_vars]
    }

    /// Objective vector of member `i`.
    pub fn objectives(&self, i: usize) -> &[f64] {
        &self.members.f[i * self.k..(i + 1) * self.k]
    }

    /// Constraint values of member `i`.
    pub fn constraints(&self, i: usize) -> &[f64] {
        &self.members.g[i * self.n_cons..(i + 1) * self.n_cons]
    }

    /// Total violation of member `i` (0 = feasible).
    pub fn violation(&self, i: usize) -> f64 {
        self.members.v[i]
    }

    /// All members' objectives, `len × k`, row-major.
    pub fn all_objectives(&self) -> &[f64] {
        &self.members.f
    }

    /// The members as rows: decision vectors (`len × n_vars`), objectives (`len × k`),
    /// constraint values (`len × n_cons`) and violations (`len`), row-major (for a checkpoint).
    pub(crate) fn rows(&self) -> [&[f64]; 4] {
        let m = &self.members;
        [&m.x, &m.f, &m.g, &m.v]
    }

    /// Replaces the members by saved [`Archive::rows`] (a checkpoint's). The error says what
    /// does not fit: row lengths, or more members than the cap.
    pub(crate) fn set_rows(&mut self, [x, f, g, v]: [Vec<f64>; 4]) -> Result<(), String> {
        let n = v.len();
        if x.len() != n * self.n_vars || f.len() != n * self.k || g.len() != n * self.n_cons {
            return Err(format!(
                "{n} archive members with {} position, {} objective and {} constraint values",
                x.len(),
                f.len(),
                g.len()
            ));
        }
        if n > self.cap {
            return Err(format!("{n} archive members above the cap {}", self.cap));
        }
        self.members = Rows { x, f, g, v };
        Ok(())
    }

    /// Offers `n` solutions (`x`: `n × n_vars`, `f`: `n × k`, `g`: `n × n_cons`, total
    /// violations `v`: `n`) and keeps the non-dominated ones, at most `cap` (see the module
    /// docs for the steps and their cost). Truncation draws from `rng` (not `Crowding`).
    pub fn update(
        &mut self,
        x: &[f64],
        f: &[f64],
        g: &[f64],
        v: &[f64],
        truncation: Truncation,
        rng: &mut SwarmRng,
    ) {
        let k = self.k;
        // the pool: the members, then the offers left by the screen (all, when unscreened),
        // filtered once; the offers' batch indices in `pool_source`
        if !self.screen(f, v) {
            self.pool_source.clear();
            self.pool_source.extend(0..v.len());
        }
        self.pool_f.clear();
        self.pool_f.extend_from_slice(&self.members.f);
        self.pool_v.clear();
        self.pool_v.extend_from_slice(&self.members.v);
        for &i in &self.pool_source {
            self.pool_f.extend_from_slice(&f[i * k..(i + 1) * k]);
            self.pool_v.push(v[i]);
        }
        self.nd
            .filter(&self.pool_f, &self.pool_v, k, &mut self.survivors);
        if self.survivors.len() > self.cap {
            self.truncate(truncation, rng);
        }
        let dims = (self.n_vars, k, self.n_cons);
        let held = self.len();
        self.next.clear();
        for &s in &self.survivors {
            if s < held {
                let m = &self.members;
                self.next.push_from(dims, &m.x, &m.f, &m.g, &m.v, s);
            } else {
                self.next
                    .push_from(dims, x, f, g, v, self.pool_source[s - held]);
            }
        }
        std::mem::swap(&mut self.members, &mut self.next);
    }

    /// Step 1 of the update: fills `pool_source` with the offers that pass the screen; `false`
    /// when the batch is not screened (small, or more than 3 objectives, or nothing feasible
    /// known).
    fn screen(&mut self, f: &[f64], v: &[f64]) -> bool {
        let (k, n) = (self.k, v.len());
        if n < SCREEN_MIN || !(2..=3).contains(&k) {
            return false;
        }
        // reference set: the feasible members and the feasible front of a strided sample
        self.sample_f.clear();
        self.sample_v.clear();
        let stride = n.div_ceil(SCREEN_SAMPLE);
        for i in (0..n).step_by(stride) {
            if v[i] == 0.0 {
                self.sample_f.extend_from_slice(&f[i * k..(i + 1) * k]);
                self.sample_v.push(0.0);
            }
        }
        self.nd
            .filter(&self.sample_f, &self.sample_v, k, &mut self.front);
        self.selected_f.clear();
        for &j in &self.front {
            self.selected_f
                .extend_from_slice(&self.sample_f[j * k..(j + 1) * k]);
        }
        let m = &self.members;
        for i in (0..m.v.len()).filter(|&i| m.v[i] == 0.0) {
            self.selected_f.extend_from_slice(&m.f[i * k..(i + 1) * k]);
        }
        if self.selected_f.is_empty() {
            return false;
        }
        self.screen.build(&self.selected_f, k);
        self.pool_source.clear();
        self.pool_source.extend(
            (0..n).filter(|&i| v[i] == 0.0 && !self.screen.dominated(&f[i * k..(i + 1) * k])),
        );
        true
    }

    /// Deletes `survivors.len() - cap` of the survivors.
    fn truncate(&mut self, truncation: Truncation, rng: &mut SwarmRng) {
        let n = self.survivors.len();
        let excess = n - self.cap;
        let k = self.k;
        self.alive.clear();
        self.alive.resize(n, true);
        if matches!(truncation, Truncation::Grid { .. } | Truncation::Crowding) {
            self.selected_f.clear();
            for &i in &self.survivors {
                self.selected_f
                    .extend_from_slice(&self.pool_f[i * k..(i + 1) * k]);
            }
        }
        match truncation {
            Truncation::Grid {
                divisions,
                alpha,
                sigma,
            } => {
                self.grid.build(&self.selected_f, k, divisions, alpha);
                self.wheel.reset(self.grid.counts(), sigma);
                for _ in 0..excess {
                    // eq. 53-54: a cell by roulette, then a uniform member of it
                    let cell = self
                        .wheel
                        .pick(rng.unit())
                        .expect("more members than the cap remain");
                    let j = rng.index(self.grid.counts()[cell]);
                    let s = self.grid.take_member(cell, j);
                    self.wheel.remove_one(cell);
                    self.alive[s] = false;
                }
            }
            Truncation::Random => {
                self.deletable.clear();
                self.deletable.extend(0..n);
                for _ in 0..excess {
                    let j = rng.index(self.deletable.len());
                    let s = self.deletable.swap_remove(j);
                    self.alive[s] = false;
                }
            }
            Truncation::Crowding => {
                let kept = self.pruner.prune(&self.selected_f, k, self.cap);
                self.alive.copy_from_slice(kept);
            }
        }
        let alive = &self.alive;
        let mut s = 0;
        self.survivors.retain(|_| {
            s += 1;
            alive[s - 1]
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pareto::{constrained_dominates, violation};

    fn sweep_count(default: usize) -> usize {
        std::env::var("TRAJSWARM_SWEEP")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    }

    fn check_invariants(a: &Archive) {
        assert!(a.len() <= a.cap());
        for i in 0..a.len() {
            assert_eq!(a.violation(i), violation(a.constraints(i)));
            for j in 0..a.len() {
                if i != j {
                    assert_ne!(a.objectives(i), a.objectives(j), "duplicate members");
                    assert!(
                        !constrained_dominates(
                            a.objectives(j),
                            a.violation(j),
                            a.objectives(i),
                            a.violation(i)
                        ),
                        "member {j} dominates member {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn invariants_under_random_insertions() {
        let rounds = sweep_count(2000) / 10;
        let mut rng = SwarmRng::new(5);
        for (k, truncation) in [
            (
                2,
                Truncation::Grid {
                    divisions: 5,
                    alpha: 0.1,
                    sigma: 2.0,
                },
            ),
            (
                3,
                Truncation::Grid {
                    divisions: 4,
                    alpha: 0.0,
                    sigma: 0.5,
                },
            ),
            (3, Truncation::Random),
            (2, Truncation::Crowding),
            (3, Truncation::Crowding),
            (
                4,
                Truncation::Grid {
                    divisions: 3,
                    alpha: 0.2,
                    sigma: 2.0,
                },
            ),
        ] {
            let (nv, nc, cap) = (2, 1, 20);
            let mut a = Archive::new(nv, k, nc, cap);
            let mut seen_feasible = false;
            for round in 0..rounds {
                let n = 1 + rng.index(40);
                let x: Vec<f64> = (0..n * nv).map(|_| rng.unit()).collect();
                // points near the simplex sum(f) = 1 plus noise, coarse so duplicates occur
                let f: Vec<f64> = (0..n * k)
                    .map(|_| {
                        (rng.unit() * 8.0).round() / 8.0 + if round % 7 == 0 { 0.5 } else { 0.0 }
                    })
                    .collect();
                // feasibility only after a while: exercises the infeasible phase too
                let g: Vec<f64> = (0..n * nc)
                    .map(|_| {
                        if round > rounds / 4 {
                            rng.unit() - 0.7
                        } else {
                            rng.unit() + 0.1
                        }
                    })
                    .collect();
                let v: Vec<f64> = g.chunks(nc).map(violation).collect();
                seen_feasible |= v.contains(&0.0);
                type Row = (Vec<f64>, Vec<f64>, Vec<f64>, f64);
                let before: Vec<Row> = (0..a.len())
                    .map(|i| {
                        (
                            a.position(i).to_vec(),
                            a.objectives(i).to_vec(),
                            a.constraints(i).to_vec(),
                            a.violation(i),
                        )
                    })
                    .collect();
                let offered: Vec<Row> = (0..n)
                    .map(|j| {
                        (
                            x[j * nv..(j + 1) * nv].to_vec(),
                            f[j * k..(j + 1) * k].to_vec(),
                            g[j * nc..(j + 1) * nc].to_vec(),
                            v[j],
                        )
                    })
                    .collect();
                a.update(&x, &f, &g, &v, truncation, &mut rng);
                check_invariants(&a);
                assert!(!a.is_empty());
                if seen_feasible {
                    assert!((0..a.len()).all(|i| a.violation(i) == 0.0));
                }
                // every member is a row that was offered or already stored
                for i in 0..a.len() {
                    let row = (
                        a.position(i).to_vec(),
                        a.objectives(i).to_vec(),
                        a.constraints(i).to_vec(),
                        a.violation(i),
                    );
                    assert!(
                        before.contains(&row) || offered.contains(&row),
                        "a member was corrupted"
                    );
                }
                // without a deletion forced by the cap, nothing is lost: every old member and
                // every offered point is covered by a member
                if a.len() < cap {
                    for (_, pf, _, pv) in before.iter().chain(&offered) {
                        let covered = (0..a.len()).any(|i| {
                            constrained_dominates(a.objectives(i), a.violation(i), pf, *pv)
                                || (a.objectives(i) == pf.as_slice() && a.violation(i) <= *pv)
                        });
                        assert!(covered, "round {round}: a solution was lost without need");
                    }
                }
            }
        }
    }

    /// The constraint-non-dominated distinct rows of `rows` by the O(n²) definition: a row is
    /// kept iff nothing constraint-dominates it and no earlier row has its objectives and
    /// violation.
    fn brute_front(rows: &[(Vec<f64>, f64)]) -> Vec<usize> {
        (0..rows.len())
            .filter(|&i| {
                let (fi, vi) = (&rows[i].0, rows[i].1);
                fi.iter().all(|x| x.is_finite())
                    && rows.iter().enumerate().all(|(j, (fj, vj))| {
                        let duplicate_before = j < i && fj == fi && *vj == vi;
                        !(constrained_dominates(fj, *vj, fi, vi) || duplicate_before)
                    })
            })
            .collect()
    }

    #[test]
    fn large_batches_are_screened_exactly() {
        // batches above SCREEN_MIN: near-simplex points, some far behind the front, some
        // infeasible, coarse so that duplicates occur; no cap is reached
        let mut rng = SwarmRng::new(12);
        for k in [2, 3] {
            let mut a = Archive::new(1, k, 1, 1_000_000);
            // every row offered so far (objectives, violation), indexed by its x
            let mut offered: Vec<(Vec<f64>, f64)> = Vec::new();
            for batch in 0..3 {
                // the members so far, then this batch: the brute force's input
                let mut ids: Vec<usize> = (0..a.len()).map(|i| a.position(i)[0] as usize).collect();
                let n = SCREEN_MIN + rng.index(2000);
                let mut f = Vec::with_capacity(n * k);
                for _ in 0..n {
                    let p: Vec<f64> = (0..k).map(|_| rng.unit()).collect();
                    let lift = if rng.index(4) == 0 { 0.0 } else { rng.unit() };
                    let s = p.iter().sum::<f64>() / (1.0 + lift);
                    f.extend(p.iter().map(|x| (x / s * 64.0).round() / 64.0));
                }
                let g: Vec<f64> = (0..n)
                    .map(|_| if rng.index(10) == 0 { 0.5 } else { -1.0 })
                    .collect();
                let v: Vec<f64> = g.iter().map(|&gi| violation(&[gi])).collect();
                let x: Vec<f64> = (0..n).map(|i| (offered.len() + i) as f64).collect();
                ids.extend(offered.len()..offered.len() + n);
                offered.extend((0..n).map(|i| (f[i * k..(i + 1) * k].to_vec(), v[i])));
                a.update(&x, &f, &g, &v, Truncation::Crowding, &mut rng);
                let rows: Vec<(Vec<f64>, f64)> = ids.iter().map(|&i| offered[i].clone()).collect();
                let mut want: Vec<usize> = brute_front(&rows).iter().map(|&j| ids[j]).collect();
                want.sort_unstable();
                let mut got: Vec<usize> = (0..a.len()).map(|i| a.position(i)[0] as usize).collect();
                got.sort_unstable();
                assert_eq!(got, want, "k {k}, batch {batch}");
                for i in 0..a.len() {
                    let row = &offered[a.position(i)[0] as usize];
                    assert_eq!((a.objectives(i), a.violation(i)), (row.0.as_slice(), row.1));
                    assert_eq!(a.constraints(i), &[-1.0]);
                }
            }
        }
    }

    /// A 2-objective front of 100 points: 90 crowded near f1 = 0, 10 spread out.
    fn crowded_front() -> Vec<f64> {
        let mut f = Vec::new();
        for i in 0..100 {
            let t = if i < 90 {
                0.1 * i as f64 / 90.0
            } else {
                0.1 + 0.9 * (i - 89) as f64 / 11.0
            };
            f.extend_from_slice(&[t, 1.0 - t]);
        }
        f
    }

    #[test]
    fn crowding_truncation_keeps_the_extremes_and_spreads() {
        // as grid_truncation_thins_crowded_cells, by crowding distance: the 10 spread points
        // and both extremes survive, and the run draws nothing
        let n = 100;
        let f = crowded_front();
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut rng = SwarmRng::new(2);
        let mut a = Archive::new(1, 2, 0, 20);
        a.update(&x, &f, &[], &vec![0.0; n], Truncation::Crowding, &mut rng);
        assert_eq!(a.len(), 20);
        let kept: Vec<usize> = (0..20).map(|i| a.position(i)[0] as usize).collect();
        assert!(kept.contains(&0) && kept.contains(&99));
        assert_eq!(kept.iter().filter(|&&i| i >= 90).count(), 10);
        assert_eq!(rng.unit(), SwarmRng::new(2).unit());
    }

    #[test]
    fn every_offered_particle_counts() {
        // the first batch has one point; later batches improve on it: all must enter
        let mut a = Archive::new(1, 2, 0, 10);
        let mut rng = SwarmRng::new(1);
        a.update(
            &[0.0],
            &[1.0, 1.0],
            &[],
            &[0.0],
            Truncation::Random,
            &mut rng,
        );
        assert_eq!(a.len(), 1);
        a.update(
            &[1.0, 2.0],
            &[0.5, 2.0, 2.0, 0.5],
            &[],
            &[0.0, 0.0],
            Truncation::Random,
            &mut rng,
        );
        assert_eq!(a.len(), 3);
        a.update(
            &[3.0],
            &[0.4, 0.4],
            &[],
            &[0.0],
            Truncation::Random,
            &mut rng,
        );
        assert_eq!(a.len(), 1);
        assert_eq!(a.position(0), &[3.0]);
        // a duplicate of a member is not added twice
        a.update(
            &[4.0],
            &[0.4, 0.4],
            &[],
            &[0.0],
            Truncation::Random,
            &mut rng,
        );
        assert_eq!(a.len(), 1);
        assert_eq!(a.position(0), &[3.0]);
    }

    #[test]
    fn grid_truncation_thins_crowded_cells() {
        // 2-objective front: 90 points crowded near f1 = 0, 10 spread out; cap 20
        let n = 100;
        let f = crowded_front();
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let v = vec![0.0; n];
        let mut spread_kept = [0usize; 2];
        for (slot, truncation) in [
            Truncation::Grid {
                divisions: 5,
                alpha: 0.1,
                sigma: 2.0,
            },
            Truncation::Random,
        ]
        .into_iter()
        .enumerate()
        {
            let mut rng = SwarmRng::new(2);
            let mut a = Archive::new(1, 2, 0, 20);
            a.update(&x, &f, &[], &v, truncation, &mut rng);
            assert_eq!(a.len(), 20);
            spread_kept[slot] = (0..20).filter(|&i| a.position(i)[0] >= 90.0).count();
        }
        // eq. 53 deletes from the crowded cell: all 10 spread points survive; random deletion
        // keeps about 2 of them
        assert_eq!(spread_kept[0], 10, "{spread_kept:?}");
        assert!(spread_kept[1] < 6, "{spread_kept:?}");
    }
}
