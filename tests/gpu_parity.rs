//! GPU (float32) against the float64 CPU evaluator of the same `TrajectoryProblem`: objectives
//! within 1e-4 relative, constraint ratios within 1e-3 (absolute up to a ratio of 1, relative
//! above: a ratio of 20 is held to 0.02), feasibility equal except where a ratio lies within
//! 1e-3 of 1. Random swarms (seeded) of sizes that are not multiples of the
//! workgroup size, every reference case, a 3-joint robot, URDF robots, other via counts,
//! nonzero boundary conditions, asymmetric angle ranges with jerk limits (binding for part of
//! the swarm, and a trajectory infeasible by its jerk alone), dispatches split into several
//! batches and submissions, and particles that are not trajectories.

#[macro_use]
mod gpu_support;

use std::sync::Arc;

use gpu_support::{floats, oracle, random_via, rel, with_asymmetric_and_jerk_limits};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use trajswarm::eval::gpu::{Chunking, GpuContext, GpuEvaluator};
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
            gpu!(urdf_robots_of_the_example_scenarios),
            gpu!(other_via_counts_and_boundary_conditions),
            gpu!(asymmetric_angle_ranges_and_jerk_limits),
            gpu!(split_dispatches_agree_with_one),
            gpu!(bad_decision_vectors_as_on_the_cpu),
            gpu!(one_and_eight_joint_robots),
            gpu!(one_wait_per_generation),
            gpu!(concurrent_evaluators_on_one_context),
            gpu!(chunked_generations_agree_with_one_submission),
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

/// Robots from URDFs (general joint frames, axes turned onto z, base and tool transforms):
/// the example scenarios' problems, and random swarms of them.
fn urdf_robots_of_the_example_scenarios(ctx: &Arc<GpuContext>) {
    for name in ["ur5", "panda", "z1"] {
        let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let problem = Scenario::from_file(&path)
            .and_then(|s| s.problem())
            .expect("scenario");
        let mut gpu = gpu_for(ctx, &problem);
        let e = compare(name, &mut gpu, &problem, &swarm(&problem, 257, 41));
        eprintln!("{name} scenario, 257 particles: {e:?}");
    }
}

fn other_via_counts_and_boundary_conditions(ctx: &Arc<GpuContext>) {
    let robot = RobotModel::puma560();
    let n = robot.dof();
    // Random via points with random intervals make violent motions; at the default density
    // both backends hold their torque maxima to the error bound's tolerance (1e-3).
    for (count, seed) in [(2, 21), (3, 22), (9, 23), (32, 24)] {
        let problem = TrajectoryProblem::builder(robot.clone(), random_via(&robot, count, seed))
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

/// Asymmetric angle ranges and jerk limits at today's tolerances: the paper's problem, a
/// random one and an 8-joint one, the jerk constraints binding for part of each swarm (and
/// the backends agreeing on which particles); and solution C with a jerk limit 5 % below its
/// largest joint-2 jerk, infeasible by that constraint alone on both backends.
fn asymmetric_angle_ranges_and_jerk_limits(ctx: &Arc<GpuContext>) {
    use trajswarm::report::paper::TIMES_C;
    let paper = Scenario::paper().problem().expect("paper problem");
    let robot = RobotModel::puma560();
    let eight = gpu_support::puma_with_joints(8);
    let cases = [
        ("paper", paper.clone(), 101),
        (
            "random 9 via",
            TrajectoryProblem::builder(robot.clone(), random_via(&robot, 9, 25))
                .build()
                .expect("problem"),
            102,
        ),
        (
            "8 joints",
            TrajectoryProblem::builder(eight.clone(), random_via(&eight, 7, 26))
                .build()
                .expect("problem"),
            103,
        ),
    ];
    for (label, base, seed) in cases {
        let problem = with_asymmetric_and_jerk_limits(&base, seed);
        let n = problem.n_joints();
        let x = swarm(&problem, 257, seed);
        let mut gpu = gpu_for(ctx, &problem);
        let e = compare(label, &mut gpu, &problem, &x);
        // Particles over a jerk limit, on each backend.
        let over = |out: &Evaluations| -> Vec<bool> {
            out.constraints
                .chunks(problem.n_constraints())
                .map(|g| g[3 * n..4 * n].iter().any(|g| *g > 0.0))
                .collect()
        };
        let (mut cpu_out, mut gpu_out) = (Evaluations::default(), Evaluations::default());
        CpuEvaluator::new(&problem)
            .evaluate(&x, &mut cpu_out)
            .expect("cpu");
        gpu.evaluate(&x, &mut gpu_out).expect("gpu");
        let (cpu_over, gpu_over) = (over(&cpu_out), over(&gpu_out));
        assert!(
            cpu_over.len() == 257 && gpu_over.len() == 257,
            "{label}: {} particles from the GPU, {} from the CPU, 257 sent",
            gpu_over.len(),
            cpu_over.len()
        );
        let count = cpu_over.iter().filter(|o| **o).count();
        assert!(
            count > 10 && count < 247,
            "{label}: {count} of 257 particles over a jerk limit"
        );
        let differ = cpu_over
            .iter()
            .zip(&gpu_over)
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            differ <= 2,
            "{label}: {differ} particles over a jerk limit on one backend only"
        );
        assert!(
            problem.limits().angle_centre().iter().all(|c| *c != 0.0),
            "{label}: asymmetric ranges"
        );
        eprintln!(
            "{label}, asymmetric and jerk limits: {e:?}, {count} particles over a jerk limit"
        );
    }
    // Solution C: feasible under Table 2; a joint-2 jerk limit 5 % below its largest jerk.
    let dt: Vec<f64> = TIMES_C.windows(2).map(|w| w[1] - w[0]).collect();
    let d = paper.evaluate_details(&dt).expect("C");
    assert!(d.feasible);
    let mut limits = paper.limits().clone();
    limits.jerk[1] = 0.95 * d.kinematic.jerk.max_abs[1];
    let problem = TrajectoryProblem::builder(paper.robot().clone(), Scenario::paper().via)
        .limits(limits)
        .build()
        .expect("problem");
    let n = problem.n_joints();
    let mut gpu = gpu_for(ctx, &problem);
    compare("C, jerk limit", &mut gpu, &problem, &dt);
    for (backend, out) in [
        ("cpu", {
            let mut o = Evaluations::default();
            CpuEvaluator::new(&problem)
                .evaluate(&dt, &mut o)
                .expect("cpu");
            o
        }),
        ("gpu", {
            let mut o = Evaluations::default();
            gpu.evaluate(&dt, &mut o).expect("gpu");
            o
        }),
    ] {
        let violated: Vec<usize> = (0..5 * n).filter(|&i| out.constraints[i] > 0.0).collect();
        assert_eq!(violated, [3 * n + 1], "{backend}: only joint 2's jerk");
        let ratio = out.constraints[3 * n + 1] + 1.0;
        assert!(
            (ratio - 1.0 / 0.95).abs() < 1e-4,
            "{backend}: jerk ratio {ratio}"
        );
    }
}

/// The Puma 560 cut to one joint, and extended to eight with copies of its last link (and its
/// limits), on 2 and 32 via points, at the default density.
fn one_and_eight_joint_robots(ctx: &Arc<GpuContext>) {
    for (n, count, seed) in [(1, 2, 71), (8, 32, 72)] {
        let robot = gpu_support::puma_with_joints(n);
        let problem = TrajectoryProblem::builder(robot.clone(), random_via(&robot, count, seed))
            .build()
            .expect("problem");
        let mut gpu = gpu_for(ctx, &problem);
        let e = compare(
            &format!("{n} joints"),
            &mut gpu,
            &problem,
            &swarm(&problem, 21, seed),
        );
        eprintln!("{n} joints, {count} via points: {e:?}");
    }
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

/// As on the CPU: a swarm whose length is not a multiple of the variables is an error; a
/// particle with a non-positive or non-finite interval (or one that is zero in f32) is not a
/// trajectory, `+inf` everywhere, and the rest of the swarm is evaluated as usual.
fn bad_decision_vectors_as_on_the_cpu(ctx: &Arc<GpuContext>) {
    let problem = Scenario::paper().problem().expect("paper problem");
    let mut gpu = gpu_for(ctx, &problem);
    let mut cpu = CpuEvaluator::new(&problem);
    let (mut out, mut want) = (Evaluations::default(), Evaluations::default());
    let err = gpu.evaluate(&[1.0; 4], &mut out).expect_err("short vector");
    assert!(err.to_string().starts_with("invalid"), "{err}");
    cpu.evaluate(&[1.0; 4], &mut want)
        .expect_err("short vector");
    let good = swarm(&problem, 1, 51);
    let mut x = good.clone();
    for bad in [f64::NAN, 0.0, -1.0, f64::INFINITY, 1e-60] {
        x.extend_from_slice(&[1.0, 1.0, bad, 1.0, 1.0]);
    }
    x.extend_from_slice(&good);
    gpu.evaluate(&x, &mut out).expect("gpu");
    cpu.evaluate(&x, &mut want).expect("cpu");
    let (k, c) = (problem.n_objectives(), problem.n_constraints());
    for i in 0..out.n {
        let rows = |e: &Evaluations| {
            let mut r = e.objectives[i * k..(i + 1) * k].to_vec();
            r.extend_from_slice(&e.constraints[i * c..(i + 1) * c]);
            r
        };
        let (g, w) = (rows(&out), rows(&want));
        if (1..=5).contains(&i) {
            assert!(g.iter().all(|v| *v == f64::INFINITY), "particle {i}: {g:?}");
            if i < 5 {
                assert_eq!(g, w, "particle {i}");
            }
        } else {
            for (a, b) in g.iter().zip(&w) {
                assert!(
                    rel(*a, *b, 1.0) < RATIO_TOL,
                    "particle {i}: gpu {a} cpu {b}"
                );
            }
        }
    }
    gpu.evaluate(&[], &mut out).expect("empty swarm");
    assert_eq!(out.n, 0);
}

/// One generation is one submission and one wait (the readback is mapped right after the
/// submit), with pipelines and swarm buffers reused from the first call; a swarm split into
/// submissions waits once per submission.
fn one_wait_per_generation(shared: &Arc<GpuContext>) {
    // A context of its own: the shared one counts the other tests' submissions too.
    let ctx = Arc::new(GpuContext::from_adapter(shared.adapter.clone()).expect("context"));
    let problem = Scenario::paper().problem().expect("paper problem");
    let mut gpu = gpu_for(&ctx, &problem);
    let mut out = Evaluations::default();
    let x = swarm(&problem, 300, 61);
    gpu.evaluate(&x, &mut out).expect("first generation");
    for _ in 0..3 {
        let before = ctx.counts();
        gpu.evaluate(&x, &mut out).expect("generation");
        let after = ctx.counts();
        assert_eq!(after.submits - before.submits, 1, "submits per generation");
        assert_eq!(after.waits - before.waits, 1, "waits per generation");
    }
    gpu.limit_split(256, 256).expect("limit");
    let before = ctx.counts();
    gpu.evaluate(&x, &mut out).expect("split generation");
    let after = ctx.counts();
    assert_eq!(after.submits - before.submits, 2, "two submissions");
    assert_eq!(after.waits - before.waits, 2, "one wait per submission");
}

/// Several evaluators on one context, each on its own thread, many generations each, while
/// one more thread polls the device without pause (as another evaluator's waits do): every
/// generation within the tolerances of the f64 CPU and bit-identical to the same evaluator's
/// first. wgpu runs a mapping's callback on whichever thread's poll or submit found the buffer
/// ready, so a wait can return before this thread's callback has run ("readback: the buffer was
/// not mapped" before the fix).
fn concurrent_evaluators_on_one_context(ctx: &Arc<GpuContext>) {
    use std::sync::atomic::{AtomicBool, Ordering};
    const THREADS: u64 = 4;
    const GENERATIONS: usize = 60;
    let problem = Scenario::paper().problem().expect("paper problem");
    let done = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let poller = scope.spawn(|| {
            let mut polls = 0u64;
            while !done.load(Ordering::Relaxed) {
                ctx.device.poll(wgpu::PollType::Poll).expect("poll");
                polls += 1;
            }
            polls
        });
        let workers: Vec<_> = (0..THREADS)
            .map(|t| {
                let problem = &problem;
                scope.spawn(move || {
                    let x = swarm(problem, 1 + 3 * t as usize, 80 + t);
                    let mut gpu = gpu_for(ctx, problem);
                    let e = compare(&format!("thread {t}"), &mut gpu, problem, &x);
                    let mut first = Evaluations::default();
                    gpu.evaluate(&x, &mut first).expect("first generation");
                    let mut out = Evaluations::default();
                    for g in 0..GENERATIONS {
                        gpu.evaluate(&x, &mut out)
                            .unwrap_or_else(|err| panic!("thread {t} generation {g}: {err}"));
                        assert_eq!(out, first, "thread {t} generation {g}");
                    }
                    eprintln!("thread {t}: {e:?}");
                })
            })
            .collect();
        let results: Vec<_> = workers.into_iter().map(|w| w.join()).collect();
        done.store(true, Ordering::Relaxed);
        eprintln!(
            "polls by the extra thread: {}",
            poller.join().expect("poller")
        );
        for r in results {
            if let Err(panic) = r {
                std::panic::resume_unwind(panic);
            }
        }
    });
}

/// A generation split into pipelined chunks (4 in flight at once; then 4 chunks through a ring
/// of 2 slots) gives bit-identical rows to one submission, non-trajectories in the last chunk
/// included, at one submission and one wait per chunk; and the default chunking leaves swarms
/// below 2 x 16,384 particles in one submission.
fn chunked_generations_agree_with_one_submission(shared: &Arc<GpuContext>) {
    // A context of its own: the shared one counts the other tests' submissions too.
    let ctx = Arc::new(GpuContext::from_adapter(shared.adapter.clone()).expect("context"));
    let problem = Scenario::paper().problem().expect("paper problem");
    let mut x = swarm(&problem, 1003, 91);
    x[5 * 1001 + 2] = -1.0;
    x[5 * 1002] = f64::NAN;
    let mut whole = gpu_for(&ctx, &problem);
    assert_eq!(whole.chunking(), Chunking::default());
    let run = |gpu: &mut GpuEvaluator| {
        let mut out = Evaluations::default();
        gpu.evaluate(&x, &mut out).expect("warm-up");
        let before = ctx.counts();
        let t = std::time::Instant::now();
        gpu.evaluate(&x, &mut out).expect("generation");
        let wall = t.elapsed().as_secs_f64();
        let after = ctx.counts();
        let (submits, waits) = (after.submits - before.submits, after.waits - before.waits);
        eprintln!(
            "{:?}: {submits} submissions, {waits} waits, {wall:.3} s, gpu-only {:?} s",
            gpu.chunking(),
            gpu.gpu_seconds()
        );
        (out, submits, waits)
    };
    let (want, submits, waits) = run(&mut whole);
    assert_eq!(
        (submits, waits),
        (1, 1),
        "default chunking of 1003 particles"
    );
    assert!(
        want.objectives[3 * 1001..]
            .iter()
            .all(|v| *v == f64::INFINITY)
    );
    let mut chunked = gpu_for(&ctx, &problem);
    chunked
        .set_chunking(Chunking {
            most: 4,
            min_particles: 250,
        })
        .expect("chunking");
    let (got, submits, waits) = run(&mut chunked);
    assert_eq!((submits, waits), (4, 4), "4 chunks of 251 particles");
    assert_eq!(got, want, "4 chunks in flight");
    let mut ring = gpu_for(&ctx, &problem);
    ring.set_chunking(Chunking {
        most: 2,
        min_particles: 1,
    })
    .expect("chunking");
    ring.limit_split(256, 256).expect("limit");
    let (got, submits, waits) = run(&mut ring);
    assert_eq!((submits, waits), (4, 4), "4 chunks of 256 through 2 slots");
    assert_eq!(got, want, "a ring of 2 slots");
    let zero = Chunking {
        most: 0,
        min_particles: 1,
    };
    let err = ring.set_chunking(zero).expect_err("no chunks");
    assert!(err.to_string().contains("at least 1"), "{err}");
}
