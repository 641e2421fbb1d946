//! The adaptive grid over the archive's objective space (paper eq. 51, Figure 4).
//!
//! Each rebuild takes the archive members' minimum `f_i,min` and maximum `f_i,max` of every
//! objective `i` and expands the range by the ratio `α` (eq. 51):
//! `LB_i = f_i,min - α (f_i,max - f_i,min)`, `UB_i = f_i,max + α (f_i,max - f_i,min)`.
//! Every objective range is cut into `n_d` equal divisions, giving `n_d^e` cells for `e`
//! objectives; a member's cell coordinate along objective `i` is
//! `floor(n_d (f_i - LB_i) / (UB_i - LB_i))`, clamped to `0..n_d` (a zero range puts every
//! member in division 0). Only occupied cells are stored, in increasing order of their
//! mixed-radix cell number, each with its member list.
//!
//! Cost: a rebuild is one pass over the `n` members and one sort of their `(cell, member)`
//! pairs, `O(n log n)`; a leader draw (eq. 52, [`super::leader`]) is a binary search over the
//! occupied cells. So the leader roulette scales to a large archive (`benches/archive.rs`,
//! `leaders_prepare_and_200_picks/4000`: the grid over 4,000 members and one swarm's draws).

/// The adaptive grid and its occupied cells. Rebuilt in place (its buffers are reused).
#[derive(Clone, Debug, Default)]
pub struct Grid {
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// `(cell number, member)` pairs sorted by cell number, then member.
    order: Vec<(u64, usize)>,
    /// Per occupied cell: first position in `members`, current count.
    starts: Vec<usize>,
    counts: Vec<usize>,
    members: Vec<usize>,
}

impl Grid {
    /// Rebuilds the grid for `objectives` (`n × k`, row-major) with `divisions = n_d >= 1` per
    /// objective and expansion ratio `alpha = α >= 0` (eq. 51). `n_d^k` must fit in a `u64`
    /// (checked by the optimiser before a run).
    pub fn build(&mut self, objectives: &[f64], k: usize, divisions: usize, alpha: f64) {
        let n = objectives.len().checked_div(k).unwrap_or(0);
        self.lower.clear();
        self.upper.clear();
        for i in 0..k {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for f in objectives.chunks_exact(k) {
                lo = lo.min(f[i]);
                hi = hi.max(f[i]);
            }
            if n == 0 {
                (lo, hi) = (0.0, 0.0);
            }
            let range = hi - lo;
            self.lower.push(lo - alpha * range);
            self.upper.push(hi + alpha * range);
        }
        self.order.clear();
        for (m, f) in objectives.chunks_exact(k.max(1)).enumerate().take(n) {
            let id = self.cell_number(f, divisions);
            self.order.push((id, m));
        }
        self.order.sort_unstable();
        self.starts.clear();
        self.counts.clear();
        self.members.clear();
        let mut prev = None;
        for &(id, m) in &self.order {
            if prev != Some(id) {
                self.starts.push(self.members.len());
                self.counts.push(0);
                prev = Some(id);
            }
            *self.counts.last_mut().expect("a cell was pushed") += 1;
            self.members.push(m);
        }
    }

    /// Lower grid bounds `LB_i` of eq. 51, one per objective.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper grid bounds `UB_i` of eq. 51, one per objective.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Coordinate of objective value `f` along objective `i` (`0..divisions`).
    pub fn division(&self, i: usize, f: f64, divisions: usize) -> usize {
        let width = self.upper[i] - self.lower[i];
        if width > 0.0 {
            let c = ((f - self.lower[i]) / width * divisions as f64).floor();
            (c.max(0.0) as usize).min(divisions - 1)
        } else {
            0
        }
    }

    /// Mixed-radix cell number `Σ_i c_i n_d^i` of objective vector `f`.
    pub fn cell_number(&self, f: &[f64], divisions: usize) -> u64 {
        let mut id = 0u64;
        let mut radix = 1u64;
        for (i, &fi) in f.iter().enumerate() {
            id += self.division(i, fi, divisions) as u64 * radix;
            radix = radix.wrapping_mul(divisions as u64);
        }
        id
    }

    /// Current member count `N_i` of every occupied cell (eq. 52-53).
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// Current members of occupied cell `cell`.
    pub fn members(&self, cell: usize) -> &[usize] {
        let s = self.starts[cell];
        &self.members[s..s + self.counts[cell]]
    }

    /// Removes and returns the `j`-th current member of `cell` (`j < counts()[cell]`); its
    /// count drops by one. Used by the archive truncation.
    pub fn take_member(&mut self, cell: usize, j: usize) -> usize {
        let s = self.starts[cell];
        let last = s + self.counts[cell] - 1;
        self.members.swap(s + j, last);
        self.counts[cell] -= 1;
        self.members[last]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_expanded_by_alpha() {
        // f1 in [0, 2], f2 in [1, 5]
        let f = [0.0, 5.0, 1.0, 3.0, 2.0, 1.0];
        let mut g = Grid::default();
        g.build(&f, 2, 5, 0.1);
        assert_eq!(g.lower(), &[0.0 - 0.1 * 2.0, 1.0 - 0.1 * 4.0]);
        assert_eq!(g.upper(), &[2.0 + 0.1 * 2.0, 5.0 + 0.1 * 4.0]);
        g.build(&f, 2, 5, 0.0);
        assert_eq!(g.lower(), &[0.0, 1.0]);
        assert_eq!(g.upper(), &[2.0, 5.0]);
    }

    #[test]
    fn cells_and_counts() {
        // alpha = 0.25 on [0, 4]: grid [-1, 5], 3 divisions of width 2: [-1,1) [1,3) [3,5]
        let f = [0.0, 0.0, 0.5, 4.0, 2.0, 2.0, 4.0, 0.0, 4.0, 0.2];
        let mut g = Grid::default();
        g.build(&f, 2, 3, 0.25);
        assert_eq!(g.lower(), &[-1.0, -1.0]);
        assert_eq!(g.division(0, 0.99, 3), 0);
        assert_eq!(g.division(0, 1.0, 3), 1);
        assert_eq!(g.division(0, 5.0, 3), 2);
        assert_eq!(g.division(0, 7.0, 3), 2);
        assert_eq!(g.division(0, -3.0, 3), 0);
        // cells: (0,0) -> 0 [m0]; (0,2) -> 6 [m1]; (1,1) -> 4 [m2]; (2,0) -> 2 [m3, m4]
        assert_eq!(g.counts(), &[1, 2, 1, 1]);
        assert_eq!(g.members(0), &[0]);
        assert_eq!(g.members(1), &[3, 4]);
        assert_eq!(g.members(2), &[2]);
        assert_eq!(g.members(3), &[1]);
        let taken = g.take_member(1, 0);
        assert_eq!(taken, 3);
        assert_eq!(g.counts(), &[1, 1, 1, 1]);
        assert_eq!(g.members(1), &[4]);
    }

    #[test]
    fn zero_range_and_empty() {
        let mut g = Grid::default();
        g.build(&[1.0, 2.0, 1.0, 2.0], 2, 5, 0.1);
        assert_eq!(g.counts(), &[2]);
        g.build(&[], 2, 5, 0.1);
        assert!(g.counts().is_empty());
    }
}
