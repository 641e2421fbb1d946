//! Trajectory evaluations per second of the GPU backend for the paper problem (6 joints, 6 via
//! points, default sample density), upload and readback included, at 200 and 20,000 particles:
//! criterion groups `evaluate/gpu/200`, `evaluate/gpu/20000`. Without an adapter it prints why
//! and measures nothing. On a software adapter (lavapipe) the figures check correctness only.
//!
//! `cargo bench --bench gpu -- --warm-up-time 1 --measurement-time 3`

use std::sync::Arc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use trajswarm::eval::gpu::{GpuContext, GpuEvaluator};
use trajswarm::eval::{Evaluations, Evaluator};
use trajswarm::problem::Problem;
use trajswarm::scenario::Scenario;

fn bench(c: &mut Criterion) {
    let ctx = match GpuContext::new() {
        Ok(ctx) => Arc::new(ctx),
        Err(e) => {
            eprintln!("SKIPPED evaluate/gpu: {e}");
            return;
        }
    };
    if ctx.is_software() {
        eprintln!(
            "NOTE: {} is a software adapter: correctness-only figures",
            ctx.describe()
        );
    }
    let problem = Scenario::paper().problem().expect("paper scenario");
    let mut eval = GpuEvaluator::for_problem(ctx, &problem).expect("GPU evaluator");
    let (lo, hi) = (problem.lower_bounds(), problem.upper_bounds());
    for n in [200usize, 20_000] {
        let mut rng = Pcg64::seed_from_u64(7);
        let x: Vec<f64> = (0..n * lo.len())
            .map(|i| rng.random_range(lo[i % lo.len()]..hi[i % lo.len()]))
            .collect();
        let mut out = Evaluations::default();
        eval.evaluate(&x, &mut out).expect("warm-up");
        let mut group = c.benchmark_group("evaluate/gpu");
        group.throughput(Throughput::Elements(n as u64));
        group.sample_size(10);
        group.bench_function(n.to_string(), |b| {
            b.iter(|| eval.evaluate(&x, &mut out).expect("evaluate"))
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    // No plots: criterion's SVG plotting fails on this machine's fonts, and the figures are
    // what matters.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
