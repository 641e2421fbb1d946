//! GPU (float32) against the float64 CPU evaluator of the same `TrajectoryProblem`: objectives
//! within 1e-4 relative, constraint ratios within 1e-3 (absolute up to a ratio of 1, relative
//! above: a ratio of 20 is held to 0.02), feasibility equal except where a ratio lies within
//! 1e-3 of 1. Random swarms (seeded) of sizes that are not multiples of the
//! workgroup size, every reference case, a 3-joint robot, other via counts, nonzero boundary
//! conditions, and dispatches split into several batches and submissions.

#[macro_use]
mod gpu_support;

use std::sync::Arc;

use gpu_support::{floats, oracle, rel};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use trajswarm::eval::gpu::{GpuContext, GpuEvaluator};
use trajswarm::eval::{CpuEvaluator, Evaluations, Evaluator};
use trajswarm::problem::Problem;
use trajswarm::problem::trajectory::TrajectoryProblem;
use trajswarm::robot::RobotModel;
use trajswarm::scenario::Scenario;
use trajswarm::trajectory::BoundaryConditions;

fn main() -> std::process::ExitCode {
    gpu_support::main(
        &[
            gpu!(paper_problem_random_swarms),
            gpu!(twenty_thousand_and_one_particles),
            gpu!(every_reference_case),
            gpu!(three_joint_arm_with_four_via_points),
            gpu!(other_via_counts_and_boundary_conditions),
            gpu!(split_dispatches_agree_with_one),
            gpu!(bad_decision_vectors_are_errors),
        ],
        &[],
    )
}

const OBJ_TOL: f64 = 1e-4;
const RATIO_TOL: f64 = 1e-3;

/// Largest errors seen in one comparison.
#[derive(Default, Debug)]
struct Errors {
    objective: f64,
    ratio: f64,
}

/// Evaluates `x` on both backends and checks them against each other.
fn compare(label: &str, gpu: &mut GpuEvaluator, problem: &TrajectoryProblem, x: &[f64]) -> Errors {
    compare_with(label, gpu, problem, problem, x)
}

/// As [`compare`], with the CPU evaluating `cpu_problem` (the same problem at another sample
/// density).
fn compare_with(
    label: &str,
    gpu: &mut GpuEvaluator,
    problem: &TrajectoryProblem,
    cpu_problem: &TrajectoryProblem,
    x: &[f64],
) -> Errors {
    let mut cpu_out = Evaluations::default();
    CpuEvaluator::new(cpu_problem)
        .evaluate(x, &mut cpu_out)
        .expect("cpu evaluate");
    let mut gpu_out = Evaluations::default();
    gpu.evaluate(x, &mut gpu_out).expect("gpu evaluate");
    assert_eq!(gpu_out.n, cpu_out.n, "{label}: particle count");
    let (k, c) = (problem.n_objectives(), problem.n_constraints());
    let mut e = Errors::default();
    for i in 0..cpu_out.n {
        for o in 0..k {
            let (g, want) = (gpu_out.objectives[i * k + o], cpu_out.objectives[i * k + o]);
            let err = rel(g, want, 1e-12);
            assert!(
                err < OBJ_TOL,
                "{label} particle {i} objective {o}: gpu {g} cpu {want}"
            );
            e.objective = e.objective.max(err);
        }
        let (gg, cg) = (
            &gpu_out.constraints[i * c..(i + 1) * c],
            &cpu_out.constraints[i * c..(i + 1) * c],
        );
        let mut near_boundary = false;
        for q in 0..c {
            // |ratio_gpu - ratio_cpu|, relative above a ratio of 1.
            let err = (gg[q] - cg[q]).abs() / (cg[q] + 1.0).max(1.0);
            assert!(
                err < RATIO_TOL,
                "{label} particle {i} constraint {q}: ratio gpu {} cpu {}",
                gg[q] + 1.0,
                cg[q] + 1.0
            );
            e.ratio = e.ratio.max(err);
            near_boundary |= cg[q].abs() < RATIO_TOL;
        }
        if !near_boundary {
            assert_eq!(
                gg.iter().all(|&g| g <= 0.0),
                cg.iter().all(|&g| g <= 0.0),
                "{label} particle {i}: feasibility"
            );
        }
    }
    e
}

/// `n` decision vectors drawn uniformly in the problem's bounds.
fn swarm(problem: &TrajectoryProblem, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let (lo, hi) = (problem.lower_bounds(), problem.upper_bounds());
    (0..n * lo.len())
        .map(|i| rng.random_range(lo[i % lo.len()]..hi[i % lo.len()]))
        .collect()
}

fn gpu_for(ctx: &Arc<GpuContext>, problem: &TrajectoryProblem) -> GpuEvaluator {
    GpuEvaluator::for_problem(ctx.clone(), problem).expect("gpu evaluator")
}

fn paper_problem_random_swarms(ctx: &Arc<GpuContext>) {
    let problem = Scenario::paper().problem().expect("paper problem");
    let mut gpu = gpu_for(ctx, &problem);
    // One evaluator for all sizes: the swarm buffers grow, then are reused for a smaller swarm.
    for (n, seed) in [(1, 1), (7, 2), (1000, 3), (7, 4)] {
        let e = compare(
            &format!("paper n={n}"),
            &mut gpu,
            &problem,
            &swarm(&problem, n, seed),
        );
        eprintln!("paper problem, {n} particles: {e:?}");
    }
}

/// 20,001 particles at the default density (on lavapipe this is the slowest GPU test, ~10 s
/// on an idle 2-core machine).
fn twenty_thousand_and_one_particles(ctx: &Arc<GpuContext>) {
    let problem = Scenario::paper().problem().expect("paper problem");
    let mut gpu = gpu_for(ctx, &problem);
    let e = compare(
        "paper n=20001",
        &mut gpu,
        &problem,
        &swarm(&problem, 20_001, 5),
    );
    eprintln!("paper problem, 20,001 particles: {e:?}");
}

fn every_reference_case(ctx: &Arc<GpuContext>) {
    let paper = Scenario::paper().problem().expect("paper problem");
    let mut worst = Errors::default();
    for case in oracle()["splines"].as_array().expect("splines") {
        let name = case["name"].as_str().unwrap();
        let times = floats(&case["times"]);
        let via: Vec<Vec<f64>> = case["via"].as_array().unwrap().iter().map(floats).collect();
        let problem = paper.with_via(via).expect("problem");
        let dt: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        let mut gpu = gpu_for(ctx, &problem);
        let e = compare(name, &mut gpu, &problem, &dt);
        worst.objective = worst.objective.max(e.objective);
        worst.ratio = worst.ratio.max(e.ratio);
    }
    eprintln!("reference cases: {worst:?}");
}

/// Random via points inside half the angle limits.
fn random_via(robot: &RobotModel, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            robot
                .limits
                .angle
                .iter()
                .map(|&l| rng.random_range(-0.5 * l..0.5 * l))
                .collect()
        })
        .collect()
}

fn three_joint_arm_with_four_via_points(ctx: &Arc<GpuContext>) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/robots/arm3.toml");
    let robot = RobotModel::from_toml_file(path).expect("arm3.toml");
    assert_eq!(robot.dof(), 3);
    let via = random_via(&robot, 4, 11);
    let problem = TrajectoryProblem::builder(robot, via)
        .dt_bounds(0.5, 4.0)
        .build()
        .expect("problem");
    let mut gpu = gpu_for(ctx, &problem);
    let e = compare("arm3", &mut gpu, &problem, &swarm(&problem, 333, 12));
    eprintln!("3-joint arm, 4 via points, 333 particles: {e:?}");
}

fn other_via_counts_and_boundary_conditions(ctx: &Arc<GpuContext>) {
    let robot = RobotModel::puma560();
    let n = robot.dof();
    // Random via points with random intervals make violent motions whose torque peaks the
    // default density (40 samples per span) does not resolve on either backend (up to 30 %
    // short on 32 via points); at 200 per span both have converged.
    for (count, seed) in [(2, 21), (3, 22), (9, 23), (32, 24)] {
        let problem = TrajectoryProblem::builder(robot.clone(), random_via(&robot, count, seed))
            .torque_samples(200 * (count - 1))
            .build()
            .expect("problem");
        let mut gpu = gpu_for(ctx, &problem);
        let e = compare(
            &format!("{count} via"),
            &mut gpu,
            &problem,
            &swarm(&problem, 33, seed),
        );
        eprintln!("Puma560, {count} via points: {e:?}");
    }
    let mut rng = Pcg64::seed_from_u64(31);
    let mut small = |s: f64| {
        (0..n)
            .map(|_| rng.random_range(-s..s))
            .collect::<Vec<f64>>()
    };
    let bc = BoundaryConditions {
        start_velocity: small(0.2),
        start_acceleration: small(0.1),
        end_velocity: small(0.2),
        end_acceleration: small(0.1),
    };
    let problem = TrajectoryProblem::builder(robot.clone(), random_via(&robot, 5, 32))
        .boundary_conditions(bc)
        .build()
        .expect("problem");
    let mut gpu = gpu_for(ctx, &problem);
    let e = compare(
        "boundary conditions",
        &mut gpu,
        &problem,
        &swarm(&problem, 65, 33),
    );
    eprintln!("Puma560, nonzero boundary conditions: {e:?}");
}

/// Batches of 256 and submissions of 512 particles give the same numbers as one dispatch.
fn split_dispatches_agree_with_one(ctx: &Arc<GpuContext>) {
    let problem = Scenario::paper().problem().expect("paper problem");
    let x = swarm(&problem, 1300, 41);
    let mut whole = gpu_for(ctx, &problem);
    let mut split = gpu_for(ctx, &problem);
    split.limit_split(256, 512).expect("limit");
    assert_eq!(split.split_caps(), (256, 512));
    let (mut a, mut b) = (Evaluations::default(), Evaluations::default());
    whole.evaluate(&x, &mut a).expect("whole");
    split.evaluate(&x, &mut b).expect("split");
    assert_eq!(a, b);
}

/// Bad decision vectors are errors, not panics or NaNs.
fn bad_decision_vectors_are_errors(ctx: &Arc<GpuContext>) {
    let problem = Scenario::paper().problem().expect("paper problem");
    let mut gpu = gpu_for(ctx, &problem);
    let mut out = Evaluations::default();
    for bad in [
        vec![1.0; 4],
        vec![1.0, 1.0, f64::NAN, 1.0, 1.0],
        vec![1.0, 0.0, 1.0, 1.0, 1.0],
    ] {
        let err = gpu.evaluate(&bad, &mut out).expect_err("bad input");
        assert!(err.to_string().starts_with("invalid"), "{err}");
    }
    gpu.evaluate(&[], &mut out).expect("empty swarm");
    assert_eq!(out.n, 0);
}
