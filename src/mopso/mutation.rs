//! Adaptive mutation of a particle's position (paper eq. 55-57).
//!
//! After the velocity and position update, a particle is mutated with probability `pm_k`
//! (eq. 55, [`crate::mopso::schedules::mutation_rate`]). One dimension `d`, chosen uniformly,
//! is redrawn uniformly from `[x_d - Δx_d, x_d + Δx_d]` with the step
//! `Δx_d = pm_k · (x_max,d - x_min,d)` (eq. 56-57).
//!
//! The paper does not say what happens where that interval leaves the box; here it is
//! intersected with `[x_min,d, x_max,d]`, so a mutated position is always inside the bounds.
//! (Eq. 57 is printed with "b" for "lb".)

use super::rng::SwarmRng;

/// Mutates `x` in place with probability `pm` (eq. 55-57); returns whether it did.
/// Draws: one `unit` (mutate or not), then if mutating one `index` (the dimension) and one
/// `unit` (the new value).
pub fn mutate(x: &mut [f64], lower: &[f64], upper: &[f64], pm: f64, rng: &mut SwarmRng) -> bool {
    if x.is_empty() || rng.unit() >= pm {
        return false;
    }
    let d = rng.index(x.len());
    let step = pm * (upper[d] - lower[d]);
    let lo = (x[d] - step).max(lower[d]);
    let hi = (x[d] + step).min(upper[d]);
    x[d] = rng.uniform(lo, hi).clamp(lower[d], upper[d]);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::schedules::mutation_rate;

    #[test]
    fn rate_and_range_follow_eq55_to_57() {
        let lower = [0.0, -5.0];
        let upper = [1.0, 5.0];
        let m = 101;
        let h = 0.5;
        let mut rng = SwarmRng::new(3);
        for k in [1, 26, 51, 76, 100] {
            let pm = mutation_rate(k, m, h);
            let (mut mutated, mut max_dev, n) = (0usize, [0.0f64; 2], 20_000);
            for _ in 0..n {
                let x0 = [0.5, 0.0];
                let mut x = x0;
                if mutate(&mut x, &lower, &upper, pm, &mut rng) {
                    mutated += 1;
                    let changed: Vec<usize> = (0..2).filter(|&d| x[d] != x0[d]).collect();
                    assert!(changed.len() <= 1);
                    for d in 0..2 {
                        assert!(x[d] >= lower[d] && x[d] <= upper[d]);
                        max_dev[d] = max_dev[d].max((x[d] - x0[d]).abs());
                    }
                }
            }
            // frequency of mutation = pm (binomial sd <= 0.0036)
            let freq = mutated as f64 / n as f64;
            assert!((freq - pm).abs() < 0.02, "k={k}: freq {freq} vs pm {pm}");
            // deviation bounded by Δx = pm (x_max - x_min), and reaching close to it
            for d in 0..2 {
                let step = (pm * (upper[d] - lower[d])).min(upper[d] - 0.5 * (upper[d] + lower[d]));
                assert!(
                    max_dev[d] <= step + 1e-12,
                    "k={k} d={d}: {} > {step}",
                    max_dev[d]
                );
                if mutated > 200 {
                    assert!(
                        max_dev[d] > 0.9 * step,
                        "k={k} d={d}: {} << {step}",
                        max_dev[d]
                    );
                }
            }
        }
        // last iteration: pm = 0, never mutates
        let mut x = [0.5, 0.0];
        assert!(!mutate(
            &mut x,
            &lower,
            &upper,
            mutation_rate(m, m, h),
            &mut rng
        ));
    }

    #[test]
    fn interval_is_clipped_to_the_box() {
        let mut rng = SwarmRng::new(9);
        for _ in 0..1000 {
            let mut x = [0.99];
            assert!(mutate(&mut x, &[0.0], &[1.0], 1.0, &mut rng));
            assert!((0.0..=1.0).contains(&x[0]));
        }
    }
}
