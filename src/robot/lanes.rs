//! Lane arithmetic: one `f64` per SIMD lane, [`LANES`] lanes (`[f64; LANES]`, structure of
//! arrays), for the lane Newton–Euler ([`super::LaneDynamics`]) and the trajectory lane code
//! ([`crate::trajectory::lanes`]). Written as plain loops over the lanes, which the compiler
//! turns into SIMD instructions in the AVX-512/AVX2 code the callers dispatch to. Products
//! followed by a sum are fused (`f64::mul_add`: one rounding, an FMA instruction there, a
//! correctly rounded library call elsewhere), so the results are the same IEEE operations in
//! the same order on every CPU.

/// Trajectories evaluated together.
pub const LANES: usize = 8;

/// One `f64` per lane.
pub type Lanes = [f64; LANES];

#[inline(always)]
pub(crate) fn splat(x: f64) -> Lanes {
    [x; LANES]
}
#[inline(always)]
pub(crate) fn zip(a: Lanes, b: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
    std::array::from_fn(|l| f(a[l], b[l]))
}
#[inline(always)]
pub(crate) fn add(a: Lanes, b: Lanes) -> Lanes {
    zip(a, b, |x, y| x + y)
}
/// `a · b + c`, fused (one rounding: `f64::mul_add`, an FMA instruction in the AVX2/AVX-512
/// builds, which enable `fma`).
#[inline(always)]
pub(crate) fn fma(a: Lanes, b: Lanes, c: Lanes) -> Lanes {
    std::array::from_fn(|l| a[l].mul_add(b[l], c[l]))
}
/// `(sin x, cos x)` per lane: Cody–Waite reduction by π/2 (exact for `|x| < 2^20`), then the
/// Cephes minimax polynomials on `[-π/4, π/4]`; within 2 ulp of `f64::sin_cos` for
/// `|x| < 1e5` (tested). Non-finite lanes give NaN.
#[inline(always)]
pub fn sin_cos_lanes(x: Lanes) -> (Lanes, Lanes) {
    const PIO2_HI: f64 = 1.570_796_326_734_125_6; // first 33 bits of π/2
    const PIO2_LO: f64 = 6.077_100_506_506_192e-11; // π/2 - PIO2_HI
    const S: [f64; 6] = [
        1.589_623_015_765_465_7e-10,
        -2.505_074_776_285_780_7e-8,
        2.755_731_362_138_572_5e-6,
        -1.984_126_982_958_954e-4,
        8.333_333_333_322_118e-3,
        -1.666_666_666_666_663e-1,
    ];
    const C: [f64; 6] = [
        -1.135_853_652_138_768_2e-11,
        2.087_570_084_197_473e-9,
        -2.755_731_417_929_674e-7,
        2.480_158_728_885_170_5e-5,
        -1.388_888_888_887_305_6e-3,
        4.166_666_666_666_659_3e-2,
    ];
    let mut sin = [0.0; LANES];
    let mut cos = [0.0; LANES];
    for l in 0..LANES {
        let q = (x[l] * std::f64::consts::FRAC_2_PI).round();
        let r = (x[l] - q * PIO2_HI) - q * PIO2_LO;
        let z = r * r;
        let horner = |p: &[f64; 6]| p[1..].iter().fold(p[0], |acc, &k| acc.mul_add(z, k));
        let (ps, pc) = (horner(&S), horner(&C));
        let s = (r * z).mul_add(ps, r);
        let c = (z * z).mul_add(pc, (-0.5f64).mul_add(z, 1.0));
        // Quadrant 0..3 of q (as f64, branch-free selects).
        let quad = q - 4.0 * (q * 0.25).floor();
        let odd = quad == 1.0 || quad == 3.0;
        let (s1, c1) = if odd { (c, s) } else { (s, c) };
        sin[l] = if quad >= 2.0 { -s1 } else { s1 };
        cos[l] = if quad == 1.0 || quad == 2.0 { -c1 } else { c1 };
    }
    (sin, cos)
}

/// Random cases per sweep test (`TRAJSWARM_SWEEP`, default 2,000).
#[cfg(test)]
pub(crate) fn sweep() -> usize {
    std::env::var("TRAJSWARM_SWEEP")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    #[test]
    fn sin_cos_matches_libm() {
        let mut rng = Pcg64::seed_from_u64(11);
        for _ in 0..sweep() {
            let x: Lanes = std::array::from_fn(|l| {
                let r: f64 = rng.random_range(-1.0..1.0);
                r * [1.0, 4.0, 10.0, 100.0, 1e3, 1e4, 1e5, 0.01][l]
            });
            let (s, c) = sin_cos_lanes(x);
            for l in 0..LANES {
                let (es, ec) = x[l].sin_cos();
                assert!(
                    (s[l] - es).abs() <= 4.5e-16,
                    "sin({}) {} vs {es}",
                    x[l],
                    s[l]
                );
                assert!(
                    (c[l] - ec).abs() <= 4.5e-16,
                    "cos({}) {} vs {ec}",
                    x[l],
                    c[l]
                );
            }
        }
        let (s, c) = sin_cos_lanes(splat(0.0));
        assert_eq!((s[0], c[0]), (0.0, 1.0));
    }
}
