//! `trajswarm bench [SCENARIO] [--sizes 200,2000,…] [--backend cpu|gpu|auto] [--repeats N]`:
//! evaluations per second of the CPU and GPU backends on random swarms of the scenario's
//! problem (upload and readback included for the GPU), and the share of a generation that the
//! CPU archive update takes (eq. 50-54: non-dominated filter, adaptive grid, deletion roulette).
//!
//! Each size is timed `repeats` times after one untimed warm-up call (pipelines, buffers); the
//! median is shown. The archive update offers a second random swarm to an archive already
//! filled from a first one, as in every generation after the first.
//!
//! `--backend auto` (the default) times the CPU and, when an adapter exists, the GPU — any
//! adapter: on a software one (Mesa lavapipe) the table says that its figures are
//! correctness-only.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use rand::{RngExt, SeedableRng};

use super::fail;
use crate::error::{Error, Result};
use crate::eval::{BackendKind, CpuEvaluator, Evaluations, Evaluator};
use crate::mopso::archive::Archive;
use crate::mopso::{MopsoConfig, SwarmRng};
use crate::pareto::violation;
use crate::problem::Problem;
use crate::problem::trajectory::TrajectoryProblem;
use crate::scenario::Scenario;
use crate::stats::median;

/// Arguments of `trajswarm bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// Scenario TOML file; default: the built-in paper scenario.
    scenario: Option<PathBuf>,
    /// Swarm sizes (particles).
    #[arg(long, value_delimiter = ',', default_value = "200,2000,20000,200000")]
    sizes: Vec<usize>,
    /// Backends to time: cpu, gpu, or auto (the CPU, and the GPU when an adapter exists).
    #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
    backend: BackendKind,
    /// Timed calls per size and backend (the median is shown).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Seed of the random swarms.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// Runs `trajswarm bench`.
pub fn run(args: &BenchArgs) -> ExitCode {
    match bench(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

/// One row of the table.
struct Row {
    n: usize,
    cpu: Option<f64>,
    gpu: Option<f64>,
    /// GPU-only seconds (timestamp queries) of the timed GPU calls, median.
    gpu_only: Option<f64>,
    archive: f64,
}

fn bench(args: &BenchArgs) -> Result<()> {
    if args.repeats == 0 {
        return Err(Error::invalid("--repeats", "must be at least 1"));
    }
    if let Some(&bad) = args.sizes.iter().find(|&&n| n == 0) {
        return Err(Error::invalid(
            "--sizes",
            format!("a swarm of {bad} particles"),
        ));
    }
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let problem = scenario.problem()?;
    let config = scenario.optimizer.swarm.clone();
    let (use_cpu, mut gpu) = backends(args.backend, &problem)?;
    let gpu_name = gpu.as_ref().map(|g| g.backend());
    let software = gpu.as_ref().is_some_and(|g| g.context().is_software());

    println!(
        "trajswarm bench: scenario {} ({}, {} joints, {} intervals), {} timed calls per size, median",
        scenario.name,
        problem.robot().name,
        problem.n_joints(),
        problem.n_intervals(),
        args.repeats
    );
    println!("cpu: {}", CpuEvaluator::new(&problem).backend());
    match &gpu_name {
        Some(name) => println!("{name}"),
        None => println!("gpu: not timed"),
    }
    if software {
        println!(
            "NOTE: the GPU adapter is a software rasteriser on the CPU: its figures check \
             correctness only and say nothing about GPU throughput."
        );
    }
    let mut rows = Vec::new();
    for &n in &args.sizes {
        let a = swarm(&problem, n, args.seed);
        let b = swarm(&problem, n, args.seed.wrapping_add(1));
        let cpu = if use_cpu {
            Some(time_eval(
                &mut CpuEvaluator::new(&problem),
                &a,
                args.repeats,
            )?)
        } else {
            None
        };
        let (gpu_t, gpu_only) = match gpu.as_mut() {
            Some(g) => {
                let (t, only) = time_gpu(g, &a, args.repeats)?;
                (Some(t), only)
            }
            None => (None, None),
        };
        let archive = time_archive(&problem, &config, &a, &b, args.repeats)?;
        rows.push(Row {
            n,
            cpu,
            gpu: gpu_t,
            gpu_only,
            archive,
        });
    }
    print!("{}", table(&rows));
    Ok(())
}

#[cfg(feature = "gpu")]
type Gpu = crate::eval::gpu::GpuEvaluator;
#[cfg(not(feature = "gpu"))]
type Gpu = NoGpu;

/// Stands in for the GPU evaluator in a build without it (never constructed).
#[cfg(not(feature = "gpu"))]
enum NoGpu {}

#[cfg(not(feature = "gpu"))]
impl NoGpu {
    fn backend(&self) -> String {
        match *self {}
    }
    fn context(&self) -> &Self {
        self
    }
    fn is_software(&self) -> bool {
        match *self {}
    }
    fn gpu_seconds(&self) -> Option<f64> {
        match *self {}
    }
}

#[cfg(not(feature = "gpu"))]
impl Evaluator for NoGpu {
    fn dims(&self) -> crate::eval::Dims {
        match *self {}
    }
    fn lower_bounds(&self) -> &[f64] {
        match *self {}
    }
    fn upper_bounds(&self) -> &[f64] {
        match *self {}
    }
    fn backend(&self) -> String {
        match *self {}
    }
    fn evaluate(&mut self, _: &[f64], _: &mut Evaluations) -> Result<()> {
        match *self {}
    }
}

/// Whether to time the CPU, and the GPU evaluator to time.
fn backends(kind: BackendKind, problem: &TrajectoryProblem) -> Result<(bool, Option<Gpu>)> {
    #[cfg(feature = "gpu")]
    let make = || -> Result<Gpu> {
        let ctx = std::sync::Arc::new(crate::eval::gpu::GpuContext::new()?);
        crate::eval::gpu::GpuEvaluator::for_problem(ctx, problem)
    };
    #[cfg(not(feature = "gpu"))]
    let make = || -> Result<Gpu> {
        let _ = problem;
        Err(Error::Gpu {
            reason: "this build has no GPU backend (cargo feature `gpu` is off)".into(),
        })
    };
    Ok(match kind {
        BackendKind::Cpu => (true, None),
        BackendKind::Gpu => (false, Some(make()?)),
        BackendKind::Auto => match make() {
            Ok(g) => (true, Some(g)),
            Err(e) => {
                println!("gpu: not timed ({e})");
                (true, None)
            }
        },
    })
}

/// `n` decision vectors uniform in the problem's bounds.
fn swarm(problem: &TrajectoryProblem, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let (lo, hi) = (problem.lower_bounds(), problem.upper_bounds());
    (0..n * lo.len())
        .map(|i| rng.random_range(lo[i % lo.len()]..=hi[i % lo.len()]))
        .collect()
}

/// Median seconds of `repeats` evaluations of `x` after one warm-up call.
fn time_eval<E: Evaluator + ?Sized>(eval: &mut E, x: &[f64], repeats: usize) -> Result<f64> {
    let mut out = Evaluations::default();
    eval.evaluate(x, &mut out)?;
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let t = Instant::now();
        eval.evaluate(x, &mut out)?;
        times.push(t.elapsed().as_secs_f64());
    }
    Ok(median(&times))
}

/// As [`time_eval`] for the GPU, with the median GPU-only seconds of the same calls where the
/// device has timestamp queries.
fn time_gpu(eval: &mut Gpu, x: &[f64], repeats: usize) -> Result<(f64, Option<f64>)> {
    let mut out = Evaluations::default();
    eval.evaluate(x, &mut out)?;
    let (mut times, mut gpu) = (Vec::with_capacity(repeats), Vec::with_capacity(repeats));
    for _ in 0..repeats {
        let t = Instant::now();
        eval.evaluate(x, &mut out)?;
        times.push(t.elapsed().as_secs_f64());
        gpu.extend(eval.gpu_seconds());
    }
    let only = (gpu.len() == repeats).then(|| median(&gpu));
    Ok((median(&times), only))
}

/// Median seconds of one archive update with swarm `b` on an archive filled from swarm `a`
/// (both evaluated on the CPU first, untimed).
fn time_archive(
    problem: &TrajectoryProblem,
    config: &MopsoConfig,
    a: &[f64],
    b: &[f64],
    repeats: usize,
) -> Result<f64> {
    let (nv, k, nc) = (
        problem.n_vars(),
        problem.n_objectives(),
        problem.n_constraints(),
    );
    let mut cpu = CpuEvaluator::new(problem);
    let (mut ea, mut eb) = (Evaluations::default(), Evaluations::default());
    cpu.evaluate(a, &mut ea)?;
    cpu.evaluate(b, &mut eb)?;
    let viol = |e: &Evaluations| -> Vec<f64> { e.constraints.chunks(nc).map(violation).collect() };
    let (va, vb) = (viol(&ea), viol(&eb));
    let truncation = config.truncation();
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let mut rng = SwarmRng::new(config.seed);
        let mut archive = Archive::new(nv, k, nc, config.archive);
        archive.update(
            a,
            &ea.objectives,
            &ea.constraints,
            &va,
            truncation,
            &mut rng,
        );
        let t = Instant::now();
        archive.update(
            b,
            &eb.objectives,
            &eb.constraints,
            &vb,
            truncation,
            &mut rng,
        );
        times.push(t.elapsed().as_secs_f64());
    }
    Ok(median(&times))
}

/// The readable table.
fn table(rows: &[Row]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n{:>9} | {:>12} {:>10} | {:>12} {:>10} {:>13} | {:>11} {:>9} {:>9}",
        "particles",
        "cpu evals/s",
        "cpu [ms]",
        "gpu evals/s",
        "gpu [ms]",
        "gpu-only[ms]",
        "archive[ms]",
        "share cpu",
        "share gpu"
    );
    let _ = writeln!(s, "{}", "-".repeat(111));
    let rate = |t: Option<f64>, n: usize| t.map_or("-".into(), |t| format!("{:.0}", n as f64 / t));
    let ms = |t: Option<f64>| t.map_or("-".into(), |t| format!("{:.2}", 1e3 * t));
    let share =
        |t: Option<f64>, a: f64| t.map_or("-".into(), |t| format!("{:.2} %", 100.0 * a / (a + t)));
    for r in rows {
        let _ = writeln!(
            s,
            "{:>9} | {:>12} {:>10} | {:>12} {:>10} {:>13} | {:>11.2} {:>9} {:>9}",
            r.n,
            rate(r.cpu, r.n),
            ms(r.cpu),
            rate(r.gpu, r.n),
            ms(r.gpu),
            ms(r.gpu_only),
            1e3 * r.archive,
            share(r.cpu, r.archive),
            share(r.gpu, r.archive)
        );
    }
    let _ = writeln!(
        s,
        "\n[ms] = one generation's evaluation (GPU: upload + dispatch + readback, end to end); \
         gpu-only = the GPU's own time for the compute passes (timestamp queries; - where the \
         adapter has none); archive = one archive update of that many offers; share = archive / \
         (evaluation + archive)."
    );
    s
}
