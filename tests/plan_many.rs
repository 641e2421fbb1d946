//! `planner::plan_many` against `planner::plan`: eleven problems of four robots (the shipped
//! UR5, Panda, Z1 and paper (Puma 560) scenarios, and variants with other seeds, fewer or
//! reversed via points, and the paper's method), planned together, each give the run planned
//! alone, bit for bit (front, archive, history, counts). The test has teeth: two problems of
//! the same sizes with their evaluators swapped give other fronts. A job whose configuration
//! is refused fails alone, and a stopped batch equals each run stopped at that generation.

mod planner_support;

use std::ops::ControlFlow;
use std::path::Path;

use planner_support::fingerprint;
use trajswarm::eval::{CpuEvaluator, Evaluations, Evaluator};
use trajswarm::mopso::MopsoConfig;
use trajswarm::planner::{Job, Method, PlanConfig, Start, plan, plan_many, plan_with};
use trajswarm::problem::Problem;
use trajswarm::problem::trajectory::TrajectoryProblem;
use trajswarm::scenario::Scenario;

fn scenario(file: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(file);
    Scenario::from_file(path).unwrap()
}

/// The scenario's own settings with a small budget and `seed`.
fn small(s: &Scenario, seed: u64) -> PlanConfig {
    let mut c = s.optimizer.clone();
    c.swarm.population = 20;
    c.swarm.archive = 10;
    c.swarm.seed = seed;
    c.budget = Some(700);
    c
}

/// A problem (its via points changed by `via`) and its run's configuration.
fn problem(
    file: &str,
    seed: u64,
    via: impl Fn(&mut Vec<Vec<f64>>),
) -> (TrajectoryProblem, PlanConfig) {
    let mut s = scenario(file);
    via(&mut s.via);
    let config = small(&s, seed);
    (s.problem().unwrap(), config)
}

/// Eleven problems: three robots from URDF or DH files and the paper's Puma 560; 4 to 9 via
/// points, 3 to 7 joints.
fn problems() -> Vec<(TrajectoryProblem, PlanConfig)> {
    let same = |_: &mut Vec<Vec<f64>>| {};
    let drop_second = |v: &mut Vec<Vec<f64>>| {
        v.remove(1);
    };
    let reverse = |v: &mut Vec<Vec<f64>>| v.reverse();
    let mut all = vec![
        problem("ur5.toml", 1, same),
        problem("ur5.toml", 5, same),
        problem("ur5.toml", 2, drop_second),
        problem("ur5.toml", 1, reverse),
        problem("panda.toml", 1, same),
        problem("panda.toml", 9, drop_second),
        problem("z1.toml", 1, same),
        problem("z1.toml", 3, same),
        problem("paper.toml", 1, same),
        problem("paper.toml", 4, drop_second),
    ];
    // the paper's method on the paper scenario
    let (p, mut c) = problem("paper.toml", 2, same);
    c = PlanConfig::paper(MopsoConfig {
        iterations: 20,
        ..c.swarm
    });
    assert_eq!(c.method, Method::Paper);
    all.push((p, c));
    all
}

fn jobs(
    problems: &[(TrajectoryProblem, PlanConfig)],
) -> Vec<Job<CpuEvaluator<&TrajectoryProblem>>> {
    problems
        .iter()
        .map(|(p, c)| Job {
            config: c.clone(),
            evaluator: CpuEvaluator::new(p),
        })
        .collect()
}

fn go_on(_: &trajswarm::planner::ManyProgress) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

#[test]
fn every_front_planned_together_equals_its_plan_alone_bit_for_bit() {
    let problems = problems();
    let robots: std::collections::BTreeSet<String> = problems
        .iter()
        .map(|(p, _)| p.robot().name.clone())
        .collect();
    assert!(robots.len() >= 3, "robots: {robots:?}");
    let vars: std::collections::BTreeSet<usize> =
        problems.iter().map(|(p, _)| p.n_vars()).collect();
    assert!(vars.len() >= 3, "via counts: {vars:?}");
    let mut jobs = jobs(&problems);
    let mut generations = Vec::new();
    let together = plan_many(&mut jobs, |g| {
        generations.push(*g);
        ControlFlow::Continue(())
    });
    assert_eq!(together.len(), problems.len());
    let last = generations.last().unwrap();
    let mut total = 0;
    for ((p, c), many) in problems.iter().zip(together) {
        let many = many.unwrap();
        let alone = plan(c, &mut CpuEvaluator::new(p), |_| {}).unwrap();
        assert!(!alone.result.front.is_empty());
        assert_eq!(
            fingerprint(&many),
            fingerprint(&alone),
            "{}",
            p.robot().name
        );
        assert_eq!(
            (&many.refine, &many.swarm, many.interrupted),
            (&alone.refine, &alone.swarm, alone.interrupted)
        );
        total += alone.result.evaluations;
    }
    // the progress: every generation counted, all evaluations summed
    assert_eq!(last.evaluations, total);
    assert_eq!(last.problems, problems.len());
    assert_eq!(generations[0].rows, 20 * problems.len());
}

#[test]
fn swapped_evaluations_change_the_fronts() {
    let problems = problems();
    // the UR5's via points forwards and backwards: the same sizes, other problems
    let (forwards, backwards) = (&problems[0], &problems[3]);
    assert_eq!(forwards.0.n_vars(), backwards.0.n_vars());
    let alone: Vec<_> = [forwards, backwards]
        .iter()
        .map(|(p, c)| fingerprint(&plan(c, &mut CpuEvaluator::new(p), |_| {}).unwrap()))
        .collect();
    let mut jobs = vec![
        Job {
            config: forwards.1.clone(),
            evaluator: CpuEvaluator::new(&backwards.0),
        },
        Job {
            config: backwards.1.clone(),
            evaluator: CpuEvaluator::new(&forwards.0),
        },
    ];
    let swapped = plan_many(&mut jobs, go_on);
    for (s, a) in swapped.into_iter().zip(&alone) {
        assert_ne!(
            &fingerprint(&s.unwrap()),
            a,
            "a swapped evaluation went unseen"
        );
    }
}

/// Refuses every batch: an evaluation that fails.
struct Failing<E>(E);

impl<E: Evaluator> Evaluator for Failing<E> {
    fn dims(&self) -> trajswarm::eval::Dims {
        self.0.dims()
    }
    fn lower_bounds(&self) -> &[f64] {
        self.0.lower_bounds()
    }
    fn upper_bounds(&self) -> &[f64] {
        self.0.upper_bounds()
    }
    fn backend(&self) -> String {
        "failing".into()
    }
    fn evaluate(&mut self, _x: &[f64], _out: &mut Evaluations) -> trajswarm::Result<()> {
        Err(trajswarm::Error::invalid("evaluation", "refused"))
    }
}

#[test]
fn a_refused_job_fails_alone_and_a_stop_ends_every_run_there() {
    let problems: Vec<_> = problems().into_iter().take(3).collect();
    let mut jobs: Vec<Job<Box<dyn Evaluator + Send + '_>>> = problems
        .iter()
        .map(|(p, c)| Job {
            config: c.clone(),
            evaluator: Box::new(CpuEvaluator::new(p)) as Box<dyn Evaluator + Send>,
        })
        .collect();
    jobs[1].config.swarm.population = 0; // refused before any evaluation
    jobs[2].evaluator = Box::new(Failing(CpuEvaluator::new(&problems[2].0)));
    let planned = plan_many(&mut jobs, go_on);
    let alone = plan(
        &problems[0].1,
        &mut CpuEvaluator::new(&problems[0].0),
        |_| {},
    )
    .unwrap();
    assert_eq!(
        fingerprint(planned[0].as_ref().unwrap()),
        fingerprint(&alone)
    );
    assert!(
        planned[1]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("population")
    );
    assert!(
        planned[2]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("refused")
    );

    // stopped after the fourth generation: each run as plan_with stopped there
    let mut jobs = self::jobs(&problems);
    let stopped = plan_many(&mut jobs, |g| {
        if g.generation == 4 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    for ((p, c), many) in problems.iter().zip(stopped) {
        let mut seen = 0;
        let alone = plan_with(
            c,
            &mut CpuEvaluator::new(p),
            Start::Fresh(Vec::new()),
            |_| {
                seen += 1;
                if seen == 4 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
        )
        .unwrap();
        let many = many.unwrap();
        assert!(many.interrupted && many.result.evaluations == 80);
        assert!(alone.interrupted);
        assert_eq!(fingerprint(&many), fingerprint(&alone));
    }
}
