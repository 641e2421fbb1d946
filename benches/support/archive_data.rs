//! Test data of the archive benchmarks, shared by `benches/archive.rs` and
//! `examples/archive_cpu_time.rs`: swarms and fronts with 3 objectives.

#![allow(dead_code)] // each user takes what it needs

use trajswarm::mopso::SwarmRng;
use trajswarm::mopso::archive::{Archive, Truncation};
use trajswarm::pareto::NonDominated;

/// A swarm of `n` (5 decision variables, feasible): uniform in the unit cube, or behind the
/// simplex `f1 + f2 + f3 = 1` by up to 1 %.
pub fn swarm(n: usize, simplex: bool, rng: &mut SwarmRng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let nv = 5;
    let x: Vec<f64> = (0..n * nv).map(|_| rng.unit()).collect();
    let mut f = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let p = [rng.unit(), rng.unit(), rng.unit()];
        if simplex {
            let s: f64 = p.iter().sum::<f64>() / (1.0 + 0.01 * rng.unit());
            f.extend(p.iter().map(|v| v / s));
        } else {
            f.extend(p);
        }
    }
    let v = vec![0.0; n];
    (x, f, v)
}

/// `n` offers (5 decision variables, feasible) about the simplex: behind it by a factor
/// `1 + λ`, `λ` uniform in `[lift_lo, lift_hi)`.
pub fn offers(n: usize, lift_lo: f64, lift_hi: f64, rng: &mut SwarmRng) -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..n * 5).map(|_| rng.unit()).collect();
    let mut f = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let p = [rng.unit(), rng.unit(), rng.unit()];
        let s = p.iter().sum::<f64>() / (1.0 + rng.uniform(lift_lo, lift_hi));
        f.extend(p.iter().map(|v| v / s));
    }
    (x, f)
}

/// An archive of 4,000 members on the simplex front (cap 4,000, crowding truncation).
pub fn simplex_archive(rng: &mut SwarmRng) -> Archive {
    let mut archive = Archive::new(5, 3, 0, 4000);
    let (x, f) = offers(20_000, 0.0, 0.0, rng);
    archive.update(&x, &f, &[], &[0.0; 20_000], Truncation::Crowding, rng);
    assert_eq!(archive.len(), 4000);
    archive
}

/// `n` mutually non-dominated points on the sphere (`simplex = false`) or about the simplex.
pub fn front(n: usize, simplex: bool, rng: &mut SwarmRng) -> Vec<f64> {
    let mut f = Vec::new();
    let mut nd = NonDominated::default();
    let mut keep = Vec::new();
    while f.len() < 3 * n {
        let p = [rng.unit(), rng.unit(), rng.unit()];
        let s = if simplex {
            p.iter().sum::<f64>() / (1.0 + 0.01 * rng.unit())
        } else {
            p.iter().map(|v| v * v).sum::<f64>().sqrt()
        };
        f.extend(p.iter().map(|v| v / s));
        if f.len() == 3 * n {
            nd.filter(&f.clone(), &vec![0.0; n], 3, &mut keep);
            keep.sort_unstable();
            f = keep
                .iter()
                .flat_map(|&i| f[3 * i..3 * i + 3].to_vec())
                .collect();
        }
    }
    f
}
