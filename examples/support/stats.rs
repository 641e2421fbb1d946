//! Median and range of a sample, shared by the study examples.

pub use trajswarm::stats::median;

/// `(min, max)` of `v`.
pub fn range(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}
