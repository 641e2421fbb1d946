//! Trajectory evaluations per second for the paper problem (6 joints, 6 via points, ~200 torque
//! samples) on the CPU backend, one thread and all threads, at 200 and 20,000 particles.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use trajswarm::eval::{CpuEvaluator, Evaluations, Evaluator};
use trajswarm::problem::Problem;
use trajswarm::scenario::Scenario;

fn swarm(n: usize, lo: &[f64], hi: &[f64]) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(7);
    (0..n)
        .flat_map(|_| {
            lo.iter()
                .zip(hi)
                .map(|(l, h)| rng.random_range(*l..*h))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let problem = Scenario::paper().problem().expect("paper scenario");
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    for n in [200usize, 20_000] {
        let x = swarm(n, problem.lower_bounds(), problem.upper_bounds());
        let mut group = c.benchmark_group(format!("evaluate/cpu/{n}"));
        group.throughput(Throughput::Elements(n as u64));
        group.sample_size(10);
        for threads in [1, all] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            let mut eval = CpuEvaluator::new(&problem);
            let mut out = Evaluations::default();
            group.bench_function(format!("{threads}_threads"), |b| {
                b.iter(|| pool.install(|| eval.evaluate(&x, &mut out).expect("evaluate")))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
