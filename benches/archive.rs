//! Cost of the archive's CPU work, 3 objectives:
//! * `archive_update`: one `Archive::update` when a swarm of N particles is offered at once, cap
//!   100, eq. 53 grid truncation. Two swarms: uniform in a cube (small own front) and scattered
//!   about the simplex `f1 + f2 + f3 = 1` (a large own front, thousands of mutually
//!   non-dominated particles: the hard case).
//! * `large_archive_update`: 10⁶ offers (a GPU-sized generation) to an archive of 4,000
//!   members on the simplex front, cap 4,000, crowding truncation. `behind`: offers behind the
//!   front by a factor `1 + λ`, `λ` uniform in [0, 0.1] (most dominated, a tenth within 1 %);
//!   `about`: offers scattered about the front (±1 %, hundreds of thousands mutually
//!   non-dominated).
//! * `select_by_contribution`: the reported front cut from a large archive by exact hypervolume
//!   contribution (2,000 → 100 and 4,000 → 200 mutually non-dominated points on the sphere
//!   `|f| = 1` and about the simplex, reference 1.1).

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use trajswarm::mopso::SwarmRng;
use trajswarm::mopso::archive::{Archive, Truncation};
use trajswarm::pareto::{NonDominated, select_by_contribution};

fn swarm(n: usize, simplex: bool, rng: &mut SwarmRng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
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

fn update(c: &mut Criterion) {
    let mut group = c.benchmark_group("archive_update");
    let truncation = Truncation::Grid {
        divisions: 5,
        alpha: 0.1,
        sigma: 2.0,
    };
    for &(n, simplex) in &[(200, true), (100_000, false), (100_000, true)] {
        let mut rng = SwarmRng::new(1);
        let (x, f, v) = swarm(n, simplex, &mut rng);
        let name = if simplex { "simplex" } else { "cube" };
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
            let mut archive = Archive::new(5, 3, 0, 100);
            b.iter(|| {
                archive.update(&x, &f, &[], &v, truncation, &mut rng);
                archive.len()
            })
        });
    }
    group.finish();
}

/// `n` offers (5 decision variables, feasible) about the simplex: behind it by a factor
/// `1 + λ`, `λ` uniform in `[lift_lo, lift_hi)`.
fn offers(n: usize, lift_lo: f64, lift_hi: f64, rng: &mut SwarmRng) -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..n * 5).map(|_| rng.unit()).collect();
    let mut f = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let p = [rng.unit(), rng.unit(), rng.unit()];
        let s = p.iter().sum::<f64>() / (1.0 + rng.uniform(lift_lo, lift_hi));
        f.extend(p.iter().map(|v| v / s));
    }
    (x, f)
}

fn large_update(c: &mut Criterion) {
    let mut group = c.benchmark_group("large_archive_update");
    group.sample_size(10);
    let n = 1_000_000;
    let mut rng = SwarmRng::new(3);
    // an archive of 4,000 front points
    let mut archive = Archive::new(5, 3, 0, 4000);
    let (x, f) = offers(20_000, 0.0, 0.0, &mut rng);
    archive.update(&x, &f, &[], &[0.0; 20_000], Truncation::Crowding, &mut rng);
    assert_eq!(archive.len(), 4000);
    let v = vec![0.0; n];
    for (name, lo, hi) in [("behind", 0.0, 0.1), ("about", -0.01, 0.01)] {
        let (x, f) = offers(n, lo, hi, &mut rng);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
            b.iter_batched(
                || archive.clone(),
                |mut a| {
                    a.update(&x, &f, &[], &v, Truncation::Crowding, &mut SwarmRng::new(1));
                    a.len()
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// `n` mutually non-dominated points on the sphere (`simplex = false`) or about the simplex.
fn front(n: usize, simplex: bool, rng: &mut SwarmRng) -> Vec<f64> {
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

fn select(c: &mut Criterion) {
    let mut group = c.benchmark_group("select_by_contribution");
    group.sample_size(10);
    for &(n, keep) in &[(2000, 100), (4000, 200)] {
        for simplex in [false, true] {
            let mut rng = SwarmRng::new(2);
            let f = front(n, simplex, &mut rng);
            let name = if simplex { "simplex" } else { "sphere" };
            group.bench_with_input(
                BenchmarkId::new(name, format!("{n}to{keep}")),
                &n,
                |b, _| b.iter(|| select_by_contribution(&f, 3, &[1.1; 3], keep).unwrap()),
            );
        }
    }
    group.finish();
}

criterion_group!(benches, update, large_update, select);
criterion_main!(benches);
