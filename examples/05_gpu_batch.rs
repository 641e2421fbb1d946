//! Evaluates a random swarm of the paper's trajectory problem on the GPU backend and prints the
//! adapter, the set-up times, the time per generation and the first rows next to the float64
//! CPU evaluation of the same particles. Checked (the example fails otherwise): every particle's
//! objectives are the CPU's within 1e-4 relative and its constraint ratios within 1e-3, the
//! tolerances of `tests/gpu_parity.rs`.
//!
//! `cargo run --release --example 05_gpu_batch -- [particles]` (default 1000)

use std::sync::Arc;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use trajswarm::eval::gpu::{GpuContext, GpuEvaluator};
use trajswarm::eval::{CpuEvaluator, Evaluations, Evaluator};
use trajswarm::problem::Problem;
use trajswarm::scenario::Scenario;

fn main() -> trajswarm::Result<()> {
    let n: usize = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| trajswarm::Error::invalid("particles", format!("{s:?}")))?,
        None => 1000,
    };
    let t = Instant::now();
    let ctx = Arc::new(GpuContext::new()?);
    println!(
        "adapter: {} ({:.2} s)",
        ctx.describe(),
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let problem = Scenario::paper().problem()?;
    let mut gpu = GpuEvaluator::for_problem(ctx, &problem)?;
    println!(
        "pipelines compiled for the problem's shape in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    let (lo, hi) = (problem.lower_bounds(), problem.upper_bounds());
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let x: Vec<f64> = (0..n * lo.len())
        .map(|i| rng.random_range(lo[i % lo.len()]..hi[i % lo.len()]))
        .collect();
    let mut out = Evaluations::default();
    for generation in 0..3 {
        let t = Instant::now();
        gpu.evaluate(&x, &mut out)?;
        let s = t.elapsed().as_secs_f64();
        println!(
            "generation {generation}: {n} particles in {s:.3} s ({:.0} evals/s)",
            n as f64 / s
        );
    }
    let mut cpu = Evaluations::default();
    CpuEvaluator::new(&problem).evaluate(&x, &mut cpu)?;
    // A short answer from either backend would pass the comparisons below unnoticed.
    for (what, g, c, per) in [
        ("objectives", &out.objectives, &cpu.objectives, 3),
        (
            "constraints",
            &out.constraints,
            &cpu.constraints,
            problem.n_constraints(),
        ),
    ] {
        assert!(
            g.len() == n * per && c.len() == n * per,
            "{what}: {} values from the GPU and {} from the CPU, {} expected",
            g.len(),
            c.len(),
            n * per
        );
    }
    for (i, (g, c)) in out.objectives.iter().zip(&cpu.objectives).enumerate() {
        assert!(
            (g - c).abs() <= 1e-4 * c.abs(),
            "particle {}: objective gpu {g} cpu {c}",
            i / 3
        );
    }
    for (i, (g, c)) in out.constraints.iter().zip(&cpu.constraints).enumerate() {
        let ratio_error = (g - c).abs() / (c + 1.0).max(1.0);
        assert!(
            ratio_error <= 1e-3,
            "constraint {i}: ratio gpu {} cpu {}",
            g + 1.0,
            c + 1.0
        );
    }
    println!("all {n} particles: GPU within 1e-4 (objectives) and 1e-3 (ratios) of the CPU");
    for i in 0..n.min(3) {
        println!(
            "particle {i}: S gpu {:.6?}  cpu {:.6?}",
            &out.objectives[3 * i..3 * i + 3],
            &cpu.objectives[3 * i..3 * i + 3]
        );
    }
    Ok(())
}
