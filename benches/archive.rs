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
//! * `leaders_prepare_and_200_picks`: the eq. 51-52 grid and leader wheel over 4,000 members
//!   and one swarm's 200 draws (the improved MOPSO's per-iteration leader work).
//! * `select_by_contribution`: the reported front cut from a large archive by exact hypervolume
//!   contribution (2,000 → 100 and 4,000 → 200 mutually non-dominated points on the sphere
//!   `|f| = 1` and about the simplex, reference 1.1).

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use trajswarm::mopso::SwarmRng;
use trajswarm::mopso::archive::{Archive, Truncation};
use trajswarm::mopso::leader::Leaders;
use trajswarm::pareto::select_by_contribution;

#[path = "support/archive_data.rs"]
mod archive_data;
use archive_data::{front, offers, simplex_archive, swarm};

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

fn large_update(c: &mut Criterion) {
    let mut group = c.benchmark_group("large_archive_update");
    group.sample_size(10);
    let n = 1_000_000;
    let mut rng = SwarmRng::new(3);
    let archive = simplex_archive(&mut rng);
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

/// The improved MOPSO's per-iteration leader work on a large archive: the eq. 51 grid and eq. 52
/// wheel over 4,000 members, then 200 leader draws (one swarm).
fn leaders(c: &mut Criterion) {
    let mut rng = SwarmRng::new(4);
    let archive = simplex_archive(&mut rng);
    let mut leaders = Leaders::default();
    c.bench_function("leaders_prepare_and_200_picks/4000", |b| {
        b.iter(|| {
            leaders.prepare(archive.all_objectives(), 3, 5, 0.1, 2.0);
            (0..200).map(|_| leaders.pick(&mut rng)).sum::<usize>()
        })
    });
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

criterion_group!(benches, update, large_update, leaders, select);
criterion_main!(benches);
