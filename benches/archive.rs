//! Cost of one archive update (`Archive::update`) when a swarm of N particles is offered at once,
//! for 3 objectives, cap 100, eq. 53 grid truncation. Two swarms: uniform in a cube (small own
//! front) and scattered about the simplex `f1 + f2 + f3 = 1` (a large own front, thousands of
//! mutually non-dominated particles: the hard case).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use trajswarm::mopso::SwarmRng;
use trajswarm::mopso::archive::{Archive, Truncation};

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

fn bench(c: &mut Criterion) {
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

criterion_group!(benches, bench);
criterion_main!(benches);
