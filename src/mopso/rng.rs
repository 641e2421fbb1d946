//! The optimiser's one random-number stream.
//!
//! `rand_pcg::Pcg64` (PCG XSL RR 128/64) seeded with `Pcg64::seed_from_u64(seed)`. Every draw of
//! a run is made from this one stream, sequentially on the calling thread, in a fixed order (see
//! [`crate::mopso`]); only the evaluator runs in parallel, and it draws nothing. So a seed gives
//! a bit-identical run for any thread count.
//!
//! Two derived draws are used, both fixed here so that they do not depend on `rand`'s
//! distribution code: [`SwarmRng::unit`] (53 random bits) and [`SwarmRng::index`].

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The seeded stream of a run. It serialises as the generator's 128-bit state and increment
/// (a checkpoint's stream continues exactly where it stopped).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SwarmRng(Pcg64);

impl SwarmRng {
    /// The stream for `seed`.
    pub fn new(seed: u64) -> Self {
        Self(Pcg64::seed_from_u64(seed))
    }

    /// Uniform in `[0, 1)`: the top 53 bits of one `u64`, times `2^-53`.
    pub fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform index in `0..n` (`n >= 1`): `floor(unit · n)`, clamped to `n - 1`. The bias of
    /// this mapping is below `n / 2^53`, negligible for swarm and archive sizes.
    pub fn index(&mut self, n: usize) -> usize {
        debug_assert!(n > 0);
        ((self.unit() * n as f64) as usize).min(n.saturating_sub(1))
    }

    /// Uniform in `[lo, hi)` (or exactly `lo` when `hi == lo`).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + self.unit() * (hi - lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_and_range() {
        let (mut a, mut b) = (SwarmRng::new(7), SwarmRng::new(7));
        let mut c = SwarmRng::new(8);
        let mut differs = false;
        for _ in 0..1000 {
            let (x, y, z) = (a.unit(), b.unit(), c.unit());
            assert_eq!(x.to_bits(), y.to_bits());
            assert!((0.0..1.0).contains(&x));
            differs |= x != z;
            let i = a.index(5);
            assert_eq!(i, b.index(5));
            assert!(i < 5);
            c.index(5);
        }
        assert!(differs);
    }

    #[test]
    fn index_is_uniform() {
        let mut r = SwarmRng::new(1);
        let mut counts = [0usize; 4];
        let n = 40_000;
        for _ in 0..n {
            counts[r.index(4)] += 1;
        }
        for c in counts {
            // expected 10,000, sd ≈ 87
            assert!((c as f64 - 10_000.0).abs() < 500.0, "{counts:?}");
        }
    }
}
