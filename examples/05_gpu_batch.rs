//! Evaluates a random swarm of the paper's trajectory problem on the GPU backend and prints
//! the adapter, the time per stage of the set-up and per generation, and a few rows.
//!
//! `cargo run --release --example 05_gpu_batch -- [particles]`

use std::sync::Arc;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use trajswarm::eval::gpu::{GpuContext, GpuEvaluator, GpuProblemData};
use trajswarm::eval::{Evaluations, Evaluator};
use trajswarm::robot::RobotModel;

fn main() -> trajswarm::Result<()> {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("particle count"))
        .unwrap_or(1000);
    let t = Instant::now();
    let ctx = Arc::new(GpuContext::new()?);
    println!(
        "adapter: {} ({:.2} s)",
        ctx.describe(),
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    ctx.pipelines()?;
    println!("pipelines compiled in {:.2} s", t.elapsed().as_secs_f64());
    // The paper's Table 3 via points.
    let via = vec![
        vec![0.5821, -0.3805, -0.8168, 0.6283, -0.939, 0.2531],
        vec![0.4829, -0.3735, -0.7981, 0.6299, -0.9245, 0.2621],
        vec![0.0383, -0.1212, 0.0608, 0.4289, -0.4005, 0.6502],
        vec![-0.5872, 0.177, 1.0702, 0.1995, 0.2189, 1.1091],
        vec![-1.0317, 0.389, 1.7877, 0.0364, 0.6592, 1.4352],
        vec![-1.131, 0.4363, 1.9478, 0.0, 0.7547, 1.508],
    ];
    let samples: u32 = std::env::args()
        .nth(2)
        .map(|s| s.parse().expect("samples per span"))
        .unwrap_or(40);
    let data = GpuProblemData::new(&RobotModel::puma560(), &via, samples)?;
    let mut eval = GpuEvaluator::new(ctx, data)?;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let x: Vec<f64> = (0..n * 5).map(|_| rng.random_range(0.75..7.0)).collect();
    let mut out = Evaluations::default();
    for round in 0..3 {
        let t = Instant::now();
        eval.evaluate(&x, &mut out)?;
        let s = t.elapsed().as_secs_f64();
        println!(
            "generation {round}: {n} particles in {s:.3} s ({:.0} evals/s)",
            n as f64 / s
        );
    }
    for i in 0..n.min(3) {
        println!(
            "particle {i}: dt {:?} -> S {:?}",
            &x[5 * i..5 * i + 5],
            &out.objectives[3 * i..3 * i + 3]
        );
    }
    Ok(())
}
