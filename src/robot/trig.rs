//! An inlined `sin`/`cos` for the kinematics and Newton–Euler hot paths: one range reduction
//! and two short polynomials, without the call into the C library's `sincos` (and its checks)
//! that `f64::sin_cos` makes; it saves about 8 ns per joint here.
//!
//! Reduction `x = k·pi/2 + y`, `|y| <= pi/4`, with a three-part (Cody–Waite) `pi/2`; the
//! polynomials are the fdlibm kernels `__kernel_sin` / `__kernel_cos` (error below 1 ulp on
//! `|y| <= pi/4`). Accurate to a few ulp for `|x| <= 1e5`; beyond that, or for non-finite `x`,
//! it defers to the standard library.

// The constants are quoted digit for digit from fdlibm (they round to the same f64).
#![allow(clippy::excessive_precision)]

/// `pi/2` split in three: the first two have 33 significant bits, so `k·P1` and `k·P2` are
/// exact for `|k| < 2^20`.
const P1: f64 = 1.570_796_326_734_125_614_17;
const P2: f64 = 6.077_100_506_303_965_976_60e-11;
const P3: f64 = 2.022_266_248_795_950_631_54e-21;
/// `1.5·2^52`: adding and subtracting it rounds to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// `(sin x, cos x)` for `x` \[rad\].
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > 1e5 {
        return x.sin_cos();
    }
    let kf = (x * std::f64::consts::FRAC_2_PI + ROUND) - ROUND;
    let y = ((x - kf * P1) - kf * P2) - kf * P3;
    let z = y * y;
    let s = y + y * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    match (kf as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_standard_library() {
        // A deterministic sweep over [-40, 40] rad plus the quadrant boundaries and large x.
        let mut worst = 0.0f64;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            let err = (s - s0).abs().max((c - c0).abs());
            worst = worst.max(err);
            assert!(err <= 4.5e-16, "x = {x}: ({s}, {c}) vs ({s0}, {c0})");
        };
        for i in -400_000..=400_000 {
            check(i as f64 * 1e-4 + 1.234_567e-6);
        }
        for k in -64..=64 {
            let b = k as f64 * std::f64::consts::FRAC_PI_4;
            for d in [-1e-12, 0.0, 1e-12] {
                check(b + d);
            }
        }
        for x in [1e3, -2.5e4, 99_999.9, 1e6, 1e300, 0.0, -0.0] {
            check(x);
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        assert!(worst > 0.0);
    }
}
