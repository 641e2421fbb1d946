//! What a person waits for after a plan: the pictures of one solution (joint curves, torques,
//! the arm figure and its real-time GIF, 92 frames for C), one figure alone, and a 1 kHz export
//! of the paper's C.
//! Target: all pictures of a plan in well under a few seconds.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use trajswarm::report::export::sample_at_rate;
use trajswarm::report::figures::{extensions, write_solution_figures};
use trajswarm::report::paper::TIMES_C;
use trajswarm::report::plot::{Figure, JointCurves};
use trajswarm::scenario::Scenario;

fn bench(c: &mut Criterion) {
    let problem = Scenario::paper().problem().expect("paper scenario");
    let dir = std::env::temp_dir().join(format!("trajswarm-bench-report-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut group = c.benchmark_group("report");
    group.sample_size(10);
    group.bench_function("solution_figures/png+gif", |b| {
        b.iter(|| {
            write_solution_figures(
                &dir,
                &problem,
                "C",
                &TIMES_C,
                Some("Table 2"),
                extensions(false),
            )
            .expect("figures")
        })
    });
    let traj = trajswarm::report::export::sample_uniform(&problem, &TIMES_C, 601).expect("samples");
    let via: Vec<Vec<f64>> = problem.via().chunks(6).map(<[f64]>::to_vec).collect();
    let fig = JointCurves {
        title: "C".into(),
        trajectory: &traj,
        via_times: &TIMES_C,
        via_points: &via,
        limits: problem.limits(),
    };
    group.bench_function("joint_curves/png", |b| {
        b.iter(|| fig.save(&dir.join("j.png")).expect("png"))
    });
    group.bench_function("joint_curves/svg", |b| {
        b.iter(|| fig.save(&dir.join("j.svg")).expect("svg"))
    });
    group.throughput(Throughput::Elements(9090));
    group.bench_function("export/1kHz/paper_C", |b| {
        b.iter(|| sample_at_rate(&problem, &TIMES_C, 1000.0).expect("export"))
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
