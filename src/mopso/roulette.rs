//! Roulette-wheel selection of grid cells (paper eq. 52-54).
//!
//! With `N_i` the number of archive members in occupied cell `i`:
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

    /// Eq. 53 weights for deletion from the cell counts (`sigma >= 0`).
    pub fn set_deletion_weights(&mut self, counts: &[usize], sigma: f64) {
        let max = counts.iter().copied().max().unwrap_or(0);
        self.set_weights(counts.iter().map(|&n| {
            if n == 0 {
                0.0
            } else {
                (sigma * (n as f64 - max as f64)).exp()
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

    /// Eq. 54: the first item whose cumulative probability exceeds `r ∈ [0, 1)`; never an item
    /// of weight 0. `None` when there are no items or all weights are 0.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::rng::SwarmRng;

    /// Draws `n` times and checks the frequencies against `p` with a chi-square statistic
    /// (the 99.9 % quantile for up to 7 degrees of freedom is below 24.4).
    fn check_frequencies(wheel: &Roulette, p: &[f64], n: usize) {
        let mut rng = SwarmRng::new(42);
        let mut counts = vec![0usize; p.len()];
        for _ in 0..n {
            counts[wheel.pick(rng.unit()).unwrap()] += 1;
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
            check_frequencies(&wheel, &eq_probabilities(&counts, -beta), 200_000);
        }
    }

    #[test]
    fn deletion_frequencies_follow_eq53() {
        let counts = [1, 2, 0, 3, 1, 4];
        for sigma in [0.0, 0.5, 2.0] {
            let mut wheel = Roulette::default();
            wheel.set_deletion_weights(&counts, sigma);
            check_frequencies(&wheel, &eq_probabilities(&counts, sigma), 200_000);
        }
    }

    #[test]
    fn huge_counts_do_not_overflow() {
        let mut wheel = Roulette::default();
        wheel.set_deletion_weights(&[1000, 999, 1], 2.0);
        // P = 1 / (1 + e^-2 + e^-1998) for the first cell
        let p0 = 1.0 / (1.0 + (-2.0f64).exp());
        check_frequencies(&wheel, &[p0, 1.0 - p0, 0.0], 100_000);
        wheel.set_leader_weights(&[1000, 999, 1], 2.0);
        assert_eq!(wheel.pick(0.999), Some(2));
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
