//! Quality indicators of an approximation front (all objectives minimised).
//!
//! Fronts are flat, row-major slices of `n × k` objective values.
//! * [`hypervolume`]: exact for 1, 2 and 3 objectives (2-D sweep; 3-D slicing, "HSO", over the
//!   third objective with a 2-D staircase: `O(n²)`, fine for a few thousand points).
//! * [`igd`] and [`igd_plus`] against a reference front (Coello & Reyes Sierra 2004;
//!   Ishibuchi et al. 2015).
//! * [`spacing`] (Schott 1995) and [`spread`] (generalized spread of Zhou, Jin, Zhang, Sendhoff
//!   & Tsang 2006, which reduces to Deb's Δ idea for any number of objectives).
//!
//! ## References
//! E. Zitzler, L. Thiele, "Multiobjective evolutionary algorithms: a comparative case study and
//! the strength Pareto approach", *IEEE Trans. Evol. Comput.* 3 (1999) 257–271 (hypervolume).
//! L. While, P. Hingston, L. Barone, S. Huband, "A faster algorithm for calculating
//! hypervolume", *IEEE Trans. Evol. Comput.* 10 (2006) 29–38 (HSO slicing).
//! H. Ishibuchi, H. Masuda, Y. Tanigaki, Y. Nojima, "Modified distance calculation in
//! generational distance and inverted generational distance", EMO 2015 (IGD+).
//! J. R. Schott, "Fault tolerant design using single and multicriteria genetic algorithm
//! optimization", MSc thesis, MIT, 1995 (spacing).

use crate::error::{Error, Result};

fn check_front(name: &str, front: &[f64], k: usize) -> Result<usize> {
    if k == 0 {
        return Err(Error::invalid(name, "number of objectives is 0"));
    }
    if front.len() % k != 0 {
        return Err(Error::invalid(
            name,
            format!("{} values is not a multiple of {k} objectives", front.len()),
        ));
    }
    if let Some(i) = front.iter().position(|v| v.is_nan()) {
        return Err(Error::invalid(name, format!("value {i} is NaN")));
    }
    Ok(front.len() / k)
}

/// Hypervolume of `front` (`n × k`, `k = reference.len()` in 1..=3) dominated up to the
/// reference point: the Lebesgue measure of `{y : ∃ a ∈ front, a ≤ y ≤ reference}`. Points
/// not strictly better than the reference in every objective contribute nothing. Dominated
/// points and duplicates are allowed. The unit is the product of the objectives' units.
pub fn hypervolume(front: &[f64], reference: &[f64]) -> Result<f64> {
    let k = reference.len();
    check_front("front", front, k)?;
    if let Some(i) = reference.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(format!("reference[{i}]"), "not finite"));
    }
    let inside: Vec<&[f64]> = front
        .chunks_exact(k)
        .filter(|p| p.iter().zip(reference).all(|(a, r)| a < r))
        .collect();
    match k {
        1 => Ok(inside
            .iter()
            .map(|p| reference[0] - p[0])
            .fold(0.0, f64::max)),
        2 => {
            let mut pts: Vec<(f64, f64)> = inside.iter().map(|p| (p[0], p[1])).collect();
            Ok(area_2d(&mut pts, reference[0], reference[1]))
        }
        3 => {
            let mut pts: Vec<&[f64]> = inside;
            pts.sort_by(|a, b| a[2].total_cmp(&b[2]));
            // staircase of the slab's points: f1 increasing, f2 strictly decreasing
            let mut stair: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
            let mut volume = 0.0;
            for (i, p) in pts.iter().enumerate() {
                let (f1, f2) = (p[0], p[1]);
                let pos = stair.partition_point(|s| s.0 <= f1);
                if !(pos > 0 && stair[pos - 1].1 <= f2) {
                    let start = stair.partition_point(|s| s.0 < f1);
                    let end = start + stair[start..].partition_point(|s| s.1 >= f2);
                    stair.splice(start..end, [(f1, f2)]);
                }
                let next_z = pts.get(i + 1).map_or(reference[2], |q| q[2]);
                if next_z > p[2] {
                    volume += staircase_area(&stair, reference[0], reference[1]) * (next_z - p[2]);
                }
            }
            Ok(volume)
        }
        _ => Err(Error::invalid(
            "reference",
            format!("exact hypervolume is implemented for 1 to 3 objectives, not {k}"),
        )),
    }
}

/// Area dominated by 2-D points up to `(r1, r2)` (sorts `pts`).
fn area_2d(pts: &mut [(f64, f64)], r1: f64, r2: f64) -> f64 {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut area = 0.0;
    let mut prev = r2;
    for &(f1, f2) in pts.iter() {
        if f2 < prev {
            area += (r1 - f1) * (prev - f2);
            prev = f2;
        }
    }
    area
}

/// Area of a staircase (f1 increasing, f2 strictly decreasing) up to `(r1, r2)`.
fn staircase_area(stair: &[(f64, f64)], r1: f64, r2: f64) -> f64 {
    let mut area = 0.0;
    let mut prev = r2;
    for &(f1, f2) in stair {
        area += (r1 - f1) * (prev - f2);
        prev = f2;
    }
    area
}

fn check_pair(front: &[f64], reference_front: &[f64], k: usize) -> Result<(usize, usize)> {
    let n = check_front("front", front, k)?;
    let m = check_front("reference front", reference_front, k)?;
    if m == 0 {
        return Err(Error::invalid("reference front", "is empty"));
    }
    Ok((n, m))
}

/// Inverted generational distance: the mean over the reference-front points of the Euclidean
/// distance to the nearest point of `front` (`n × k`). `+∞` for an empty front.
pub fn igd(front: &[f64], reference_front: &[f64], k: usize) -> Result<f64> {
    mean_nearest(front, reference_front, k, |a, z| {
        a.iter().zip(z).map(|(x, y)| (x - y) * (x - y)).sum::<f64>()
    })
}

/// IGD+ (Ishibuchi et al. 2015): like [`igd`] with the distance
/// `d+(z, a) = sqrt(Σ_i max(a_i - z_i, 0)²)` from reference point `z` to front point `a`
/// (weakly Pareto compliant). `+∞` for an empty front.
pub fn igd_plus(front: &[f64], reference_front: &[f64], k: usize) -> Result<f64> {
    mean_nearest(front, reference_front, k, |a, z| {
        a.iter()
            .zip(z)
            .map(|(x, y)| (x - y).max(0.0).powi(2))
            .sum::<f64>()
    })
}

fn mean_nearest(
    front: &[f64],
    reference_front: &[f64],
    k: usize,
    squared: impl Fn(&[f64], &[f64]) -> f64,
) -> Result<f64> {
    let (n, m) = check_pair(front, reference_front, k)?;
    if n == 0 {
        return Ok(f64::INFINITY);
    }
    let total: f64 = reference_front
        .chunks_exact(k)
        .map(|z| {
            front
                .chunks_exact(k)
                .map(|a| squared(a, z))
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .sum();
    Ok(total / m as f64)
}

/// Schott's spacing: the standard deviation (divisor `n - 1`) of the nearest-neighbour
/// Manhattan distances `d_i = min_{j≠i} Σ_m |f_i,m - f_j,m|`. 0 means evenly spaced; 0 for
/// fewer than 2 points.
pub fn spacing(front: &[f64], k: usize) -> Result<f64> {
    let n = check_front("front", front, k)?;
    if n < 2 {
        return Ok(0.0);
    }
    let d = nearest_distances(front, k, |a, b| {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
    });
    let mean = d.iter().sum::<f64>() / n as f64;
    let var = d.iter().map(|di| (di - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Ok(var.sqrt())
}

/// Generalized spread Δ (Zhou et al. 2006):
/// `Δ = (Σ_m d(e_m, S) + Σ_i |d_i - d̄|) / (Σ_m d(e_m, S) + |S| d̄)`, where `d_i` is the
/// Euclidean distance from point `i` of `front` (`S`) to its nearest neighbour in `S`, `d̄`
/// their mean, and `e_m` the point of `reference_front` with the largest objective `m` (its
/// extreme along `m`). 0 means evenly spread and reaching the extremes. Pass the front itself as
/// `reference_front` when no true front is known (then only the evenness counts). 0 for fewer
/// than 2 points.
pub fn spread(front: &[f64], reference_front: &[f64], k: usize) -> Result<f64> {
    let (n, _) = check_pair(front, reference_front, k)?;
    if n < 2 {
        return Ok(0.0);
    }
    let euclid = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    };
    let d = nearest_distances(front, k, euclid);
    let mean = d.iter().sum::<f64>() / n as f64;
    let mut extremes = 0.0;
    for m in 0..k {
        let e = reference_front
            .chunks_exact(k)
            .max_by(|a, b| a[m].total_cmp(&b[m]))
            .expect("reference front is not empty");
        extremes += front
            .chunks_exact(k)
            .map(|a| euclid(a, e))
            .fold(f64::INFINITY, f64::min);
    }
    let deviation: f64 = d.iter().map(|di| (di - mean).abs()).sum();
    let denominator = extremes + n as f64 * mean;
    Ok(if denominator > 0.0 {
        (extremes + deviation) / denominator
    } else {
        0.0
    })
}

fn nearest_distances(front: &[f64], k: usize, dist: impl Fn(&[f64], &[f64]) -> f64) -> Vec<f64> {
    let pts: Vec<&[f64]> = front.chunks_exact(k).collect();
    (0..pts.len())
        .map(|i| {
            (0..pts.len())
                .filter(|&j| j != i)
                .map(|j| dist(pts[i], pts[j]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::SwarmRng;

    #[test]
    fn hypervolume_small_hand_cases() {
        // 1-D
        assert_eq!(hypervolume(&[0.2, 0.5], &[1.0]).unwrap(), 0.8);
        // 2-D: (1,3), (2,2), (3,1) to (4,4): 3 + 2 + 1 = 6
        let f = [1.0, 3.0, 2.0, 2.0, 3.0, 1.0];
        assert_eq!(hypervolume(&f, &[4.0, 4.0]).unwrap(), 6.0);
        // a dominated point, a duplicate and an outside point change nothing
        let g = [1.0, 3.0, 2.0, 2.0, 3.0, 1.0, 3.0, 3.0, 2.0, 2.0, 5.0, 0.0];
        assert_eq!(hypervolume(&g, &[4.0, 4.0]).unwrap(), 6.0);
        // 3-D: one point = a box
        assert_eq!(
            hypervolume(&[1.0, 2.0, 3.0], &[2.0, 4.0, 7.0]).unwrap(),
            8.0
        );
        // 3-D: (0,0,1) and (1,1,0) in the unit... to (2,2,2):
        // box A = 2*2*1 = 4, box B = 1*1*2 = 2, overlap = 1*1*1 = 1 -> 5
        let h = [0.0, 0.0, 1.0, 1.0, 1.0, 0.0];
        assert_eq!(hypervolume(&h, &[2.0, 2.0, 2.0]).unwrap(), 5.0);
        // 3-D: the three unit points (1,0,0),(0,1,0),(0,0,1) to (1,1,1)... all on the
        // boundary: 0; to (2,2,2): 3 boxes of 4 each, pairwise overlaps 2 each (x3),
        // triple overlap 1: 12 - 6 + 1 = 7
        let u = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(hypervolume(&u, &[1.0, 1.0, 1.0]).unwrap(), 0.0);
        assert_eq!(hypervolume(&u, &[2.0, 2.0, 2.0]).unwrap(), 7.0);
        assert_eq!(hypervolume(&[], &[1.0, 1.0, 1.0]).unwrap(), 0.0);
        assert!(hypervolume(&[0.0; 4], &[1.0; 4]).is_err());
        assert!(hypervolume(&[0.0; 5], &[1.0; 2]).is_err());
        assert!(hypervolume(&[f64::NAN, 0.0], &[1.0; 2]).is_err());
    }

    #[test]
    fn hypervolume_matches_monte_carlo() {
        let mut rng = SwarmRng::new(21);
        for k in [2usize, 3] {
            // 40 points near the simplex sum = 1, reference (1.2, ...)
            let n = 40;
            let mut f = Vec::new();
            for _ in 0..n {
                let mut p: Vec<f64> = (0..k).map(|_| rng.unit() + 0.05).collect();
                let s: f64 = p.iter().sum();
                p.iter_mut()
                    .for_each(|x| *x = *x / s * (0.9 + 0.2 * rng.unit()));
                f.extend(p);
            }
            let r = vec![1.2; k];
            let exact = hypervolume(&f, &r).unwrap();
            let samples = 400_000;
            let mut hits = 0usize;
            let mut y = vec![0.0; k];
            for _ in 0..samples {
                y.iter_mut().for_each(|v| *v = rng.unit() * 1.2);
                if f.chunks(k)
                    .any(|a| a.iter().zip(&y).all(|(ai, yi)| ai <= yi))
                {
                    hits += 1;
                }
            }
            let box_volume = 1.2f64.powi(k as i32);
            let p = hits as f64 / samples as f64;
            let estimate = p * box_volume;
            let sd = (p * (1.0 - p) / samples as f64).sqrt() * box_volume;
            assert!(
                (exact - estimate).abs() < 4.0 * sd,
                "k={k}: exact {exact}, MC {estimate} ± {sd}"
            );
        }
    }

    #[test]
    fn igd_and_igd_plus_hand_cases() {
        let reference = [0.0, 1.0, 1.0, 0.0];
        // front = reference: 0
        assert_eq!(igd(&reference, &reference, 2).unwrap(), 0.0);
        // front (1,1): distances 1 and 1 -> 1; IGD+: d+((0,1),(1,1)) = 1, d+((1,0),(1,1)) = 1
        assert_eq!(igd(&[1.0, 1.0], &reference, 2).unwrap(), 1.0);
        assert_eq!(igd_plus(&[1.0, 1.0], &reference, 2).unwrap(), 1.0);
        // front (0.5,0.5) dominates the middle: IGD = sqrt(0.5), IGD+ = 0.5
        assert!((igd(&[0.5, 0.5], &reference, 2).unwrap() - 0.5f64.sqrt()).abs() < 1e-15);
        assert_eq!(igd_plus(&[0.5, 0.5], &reference, 2).unwrap(), 0.5);
        // a point better than the reference counts 0 in IGD+
        assert_eq!(igd_plus(&[-1.0, -1.0], &reference, 2).unwrap(), 0.0);
        assert_eq!(igd(&[], &reference, 2).unwrap(), f64::INFINITY);
        assert!(igd(&[0.0, 0.0], &[], 2).is_err());
    }

    #[test]
    fn spacing_and_spread_hand_cases() {
        // evenly spaced line: spacing 0
        let even = [0.0, 1.0, 0.5, 0.5, 1.0, 0.0];
        assert!(spacing(&even, 2).unwrap().abs() < 1e-15);
        // uneven: d (manhattan) = 0.2, 0.2, 1.8 -> mean 0.7333, sd = sqrt((0.28444+0.28444+1.13778)/2)
        let uneven = [0.0, 1.0, 0.1, 0.9, 1.0, 0.0];
        let d = [0.2f64, 0.2, 1.8];
        let m = d.iter().sum::<f64>() / 3.0;
        let sd = (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 2.0).sqrt();
        assert!((spacing(&uneven, 2).unwrap() - sd).abs() < 1e-12);
        // spread: even front reaching the extremes -> 0
        assert!(spread(&even, &even, 2).unwrap().abs() < 1e-15);
        // uneven: extremes reached (0), d = (0.1414, 0.1414, 1.2728), mean 0.5185
        let e = [0.02f64.sqrt(), 0.02f64.sqrt(), (0.81f64 + 0.81).sqrt()];
        let me = e.iter().sum::<f64>() / 3.0;
        let want = e.iter().map(|x| (x - me).abs()).sum::<f64>() / (3.0 * me);
        assert!((spread(&uneven, &even, 2).unwrap() - want).abs() < 1e-12);
        // missing the extremes raises it
        let middle = [0.4, 0.6, 0.5, 0.5, 0.6, 0.4];
        assert!(spread(&middle, &even, 2).unwrap() > 0.5);
        assert_eq!(spacing(&[1.0, 2.0], 2).unwrap(), 0.0);
    }
}
