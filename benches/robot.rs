//! Criterion benchmarks of the robot kernels (groups `robot/fk`, `robot/ik`, `robot/rne`).
//! Run: `cargo bench --bench robot -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use trajswarm::robot::{
    FkWorkspace, RneWorkspace, RobotModel, fk_end, fk_frames, gravity_torque, ik_all, mass_matrix,
    rne,
};

const Q: [f64; 6] = [0.5821, -0.3805, -0.8168, 0.6283, -0.939, 0.2531];

fn bench_fk(c: &mut Criterion) {
    let model = RobotModel::puma560();
    let mut ws = FkWorkspace::new(&model);
    let mut g = c.benchmark_group("robot/fk");
    g.throughput(Throughput::Elements(1));
    g.bench_function("end/6", |b| b.iter(|| fk_end(&model, black_box(&Q))));
    g.bench_function("frames/6", |b| {
        b.iter(|| fk_frames(&model, black_box(&Q), &mut ws)[5][(0, 3)])
    });
    g.finish();
}

fn bench_ik(c: &mut Criterion) {
    let model = RobotModel::puma560();
    let t = fk_end(&model, &Q);
    let mut g = c.benchmark_group("robot/ik");
    g.throughput(Throughput::Elements(1));
    g.bench_function("all/6", |b| b.iter(|| ik_all(&model, black_box(&t))));
    g.finish();
}

fn bench_rne(c: &mut Criterion) {
    let model = RobotModel::puma560();
    let mut ws = RneWorkspace::new(&model);
    let qd = [0.3, -0.5, 0.8, -0.2, 0.6, 0.4];
    let qdd = [0.2, 0.1, -0.7, 0.5, -0.3, 0.9];
    let mut tau = [0.0; 6];
    let mut g = c.benchmark_group("robot/rne");
    g.throughput(Throughput::Elements(1));
    g.bench_function("tau/6", |b| {
        b.iter(|| {
            rne(
                &model,
                &mut ws,
                black_box(&Q),
                black_box(&qd),
                black_box(&qdd),
                &mut tau,
            );
            tau[1]
        })
    });
    g.bench_function("gravity/6", |b| {
        b.iter(|| {
            gravity_torque(&model, &mut ws, black_box(&Q), &mut tau);
            tau[1]
        })
    });
    g.bench_function("mass_matrix/6", |b| {
        b.iter(|| mass_matrix(&model, &mut ws, black_box(&Q)))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: with the crate's own `plotters` (ab_glyph fonts) in the build, criterion's
    // plot backend finds no font and panics.
    config = Criterion::default()
        .without_plots()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    targets = bench_fk, bench_ik, bench_rne
}
criterion_main!(benches);
