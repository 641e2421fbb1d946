//! Roulette-wheel selection of grid cells (paper eq. 52-54).
//!
//! With `N_i` the number of archive members in occupied cell `i`:
//! [`Roulette`] serves leader selection, [`DeletionWheel`] the archive truncation.
//! * leader selection, eq. 52: `P_i,1 = exp(-β N_i) / Σ_j exp(-β N_j)` (sparse cells favoured);
//! * deletion, eq. 53: `P_i,2 = exp(σ N_i) / Σ_j exp(σ N_j)` (crowded cells favoured);
//! * eq. 54: cumulative `Q_i = Σ_{j<=i} P_j`; a uniform `r ∈ [0, 1)` selects the first cell with
//!   `Q_i > r`.
//!
//! The weights are computed as `exp(-β (N_i - N_min))` and `exp(σ (N_i - N_max))`: the common
//! factor cancels in the normalisation, so the probabilities are exactly eq. 52-53, but nothing
//! overflows (`exp(σ N)` alone overflows f64 for `σ N > 709`, e.g. 355 members in a cell at
//! `σ = 2`). Cells with `N_i = 0` are not occupied and get weight 0.

/// A roulette wheel over a few items: cumulative weights (eq. 54, not normalised).
#[derive(Clone, Debug, Default)]
pub struct Roulette {
    cumulative: Vec<f64>,
}

impl Roulette {
    /// Eq. 52 weights for leader selection from the cell counts (`beta >= 0`).
    pub fn set_leader_weights(&mut self, counts: &[usize], beta: f64) {
        let min = counts.iter().copied().filter(|&n| n > 0).min().unwrap_or(0);
        self.set_weights(counts.iter().map(|&n| {
            if n == 0 {
                0.0
            } else {
                (-beta * (n - min) as f64).exp()
            }
        }));
    }

    /// Sets arbitrary non-negative weights (eq. 54's cumulative sums are formed here).
    pub fn set_weights(&mut self, weights: impl Iterator<Item = f64>) {
        self.cumulative.clear();
        let mut sum = 0.0;
        for w in weights {
            sum += w;
            self.cumulative.push(sum);
        }
    }

    /// Eq. 54: the first item whose cumulative probability exceeds `r ∈ [0, 1)` (binary
    /// search); never an item of weight 0. `None` when there are no items or all weights are 0.
    pub fn pick(&self, r: f64) -> Option<usize> {
        let total = *self.cumulative.last()?;
        if total <= 0.0 {
            return None;
        }
        let target = r * total;
        let i = self.cumulative.partition_point(|&q| q <= target);
        // r * total can round up to total: take the last item of positive weight.
        Some(if i < self.cumulative.len() {
            i
        } else {
            self.cumulative.partition_point(|&q| q < total)
        })
    }
}

/// The eq. 53 wheel of the archive truncation, which deletes many members in a row: one cell's
/// weight changes per deletion, so the weights are updated in `O(1)` and a pick is a linear
/// eq. 54 scan over the (at most `n_d^e`) occupied cells, with no `exp` per cell and deletion.
/// Weights are `exp(σ (N_i - S))` with a shift `S`, the largest count when the weights were last
/// computed; they are recomputed with a new shift if they all fall below `1e-250`.
#[derive(Clone, Debug, Default)]
pub struct DeletionWheel {
    counts: Vec<usize>,
    weights: Vec<f64>,
    sigma: f64,
    /// `exp(-σ)`: the factor of one deletion.
    step: f64,
}

impl DeletionWheel {
    /// Eq. 53 weights for the cell counts (`sigma >= 0`).
    pub fn reset(&mut self, counts: &[usize], sigma: f64) {
        self.counts.clear();
        self.counts.extend_from_slice(counts);
        self.sigma = sigma;
        self.step = (-sigma).exp();
        self.reweigh();
    }

    fn reweigh(&mut self) {
        let shift = self.counts.iter().copied().max().unwrap_or(0) as f64;
        let sigma = self.sigma;
        self.weights.clear();
        self.weights
            .extend(self.counts.iter().map(|&n| weight(n, sigma, shift)));
    }

    /// Lowers cell `cell`'s count by one (after a deletion from it).
    pub fn remove_one(&mut self, cell: usize) {
        let n = self.counts[cell];
        debug_assert!(n > 0);
        self.counts[cell] = n - 1;
        // exp(σ(n-1-S)) = exp(σ(n-S)) · exp(-σ), exact up to rounding
        self.weights[cell] = if n == 1 {
            0.0
        } else {
            self.weights[cell] * self.step
        };
    }

    /// Eq. 54: the first cell whose cumulative probability exceeds `r ∈ [0, 1)`; never an empty
    /// cell. `None` when all cells are empty.
    pub fn pick(&mut self, r: f64) -> Option<usize> {
        let mut total: f64 = self.weights.iter().sum();
        if total < 1e-250 {
            self.reweigh();
            total = self.weights.iter().sum();
        }
        if total <= 0.0 {
            return None;
        }
        let target = r * total;
        let mut acc = 0.0;
        let mut last = None;
        for (i, &w) in self.weights.iter().enumerate() {
            if w > 0.0 {
                acc += w;
                if acc > target {
                    return Some(i);
                }
                last = Some(i);
            }
        }
        last
    }
}

fn weight(n: usize, sigma: f64, shift: f64) -> f64 {
    if n == 0 {
        0.0
    } else {
        (sigma * (n as f64 - shift)).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::rng::SwarmRng;

    /// Draws `n` times and checks the frequencies against `p` with a chi-square statistic
    /// (the 99.9 % quantile for up to 7 degrees of freedom is below 24.4).
    fn check_frequencies(mut pick: impl FnMut(f64) -> Option<usize>, p: &[f64], n: usize) {
        let mut rng = SwarmRng::new(42);
        let mut counts = vec![0usize; p.len()];
        for _ in 0..n {
            counts[pick(rng.unit()).unwrap()] += 1;
        }
        let mut chi2 = 0.0;
        for (&c, &pi) in counts.iter().zip(p) {
            if pi == 0.0 {
                assert_eq!(c, 0, "an empty cell was picked");
                continue;
            }
            let e = pi * n as f64;
            chi2 += (c as f64 - e).powi(2) / e;
        }
        assert!(chi2 < 24.4, "chi2 = {chi2}, counts {counts:?}, p {p:?}");
    }

    /// Independent evaluation of eq. 52/53 as printed (no shift).
    fn eq_probabilities(counts: &[usize], exponent: f64) -> Vec<f64> {
        let w: Vec<f64> = counts
            .iter()
            .map(|&n| {
                if n == 0 {
                    0.0
                } else {
                    (exponent * n as f64).exp()
                }
            })
            .collect();
        let s: f64 = w.iter().sum();
        w.iter().map(|x| x / s).collect()
    }

    #[test]
    fn leader_frequencies_follow_eq52() {
        let counts = [1, 2, 0, 3, 1, 5];
        for beta in [0.0, 0.5, 2.0] {
            let mut wheel = Roulette::default();
            wheel.set_leader_weights(&counts, beta);
            check_frequencies(
                |r| wheel.pick(r),
                &eq_probabilities(&counts, -beta),
                200_000,
            );
        }
    }

    #[test]
    fn deletion_frequencies_follow_eq53() {
        let counts = [1, 2, 0, 3, 1, 4];
        for sigma in [0.0, 0.5, 2.0] {
            let mut wheel = DeletionWheel::default();
            wheel.reset(&counts, sigma);
            check_frequencies(
                |r| wheel.pick(r),
                &eq_probabilities(&counts, sigma),
                200_000,
            );
        }
        // after deletions the weights follow the new counts
        let mut wheel = DeletionWheel::default();
        wheel.reset(&[3, 5, 1, 2], 2.0);
        wheel.remove_one(1);
        wheel.remove_one(1);
        wheel.remove_one(2);
        let now = [3, 3, 0, 2];
        check_frequencies(|r| wheel.pick(r), &eq_probabilities(&now, 2.0), 200_000);
    }

    #[test]
    fn huge_counts_do_not_overflow() {
        let mut wheel = DeletionWheel::default();
        wheel.reset(&[1000, 999, 1], 2.0);
        // P = 1 / (1 + e^-2 + e^-1998) for the first cell
        let p0 = 1.0 / (1.0 + (-2.0f64).exp());
        check_frequencies(|r| wheel.pick(r), &[p0, 1.0 - p0, 0.0], 100_000);
        // weights fall below 1e-250 after ~290 deletions per big cell: re-shifted, still right
        for _ in 0..600 {
            wheel.remove_one(0);
            wheel.remove_one(1);
        }
        check_frequencies(|r| wheel.pick(r), &[p0, 1.0 - p0, 0.0], 100_000);
        let mut leader = Roulette::default();
        leader.set_leader_weights(&[1000, 999, 1], 2.0);
        assert_eq!(leader.pick(0.999), Some(2));
    }

    #[test]
    fn edge_cases() {
        let mut wheel = Roulette::default();
        assert_eq!(wheel.pick(0.5), None);
        wheel.set_weights([0.0, 0.0].into_iter());
        assert_eq!(wheel.pick(0.5), None);
        wheel.set_weights([1.0, 0.0].into_iter());
        assert_eq!(wheel.pick(0.0), Some(0));
        assert_eq!(wheel.pick(1.0 - 1e-17), Some(0));
        assert_eq!(wheel.pick(1.0), Some(0));
    }
}
