//! The planner driven by ask and tell ([`Planner`]) against [`plan`]: with the answers of the
//! same evaluator it gives the same run, bit for bit (front, archive, history, counts), for the
//! refined method on the paper scenario (swarm, exploring refinement and polish, with a target
//! to improve on), the paper's method, and a 30-variable ZDT1 (no polish). The test has teeth:
//! a batch whose evaluations come back in another row order gives another front, and a stale,
//! repeated or wrongly sized tell is an error, not a silent change of the run.

mod planner_support;

use planner_support::fingerprint;
use trajswarm::eval::{CpuEvaluator, Dims, Evaluations, Evaluator};
use trajswarm::mopso::MopsoConfig;
use trajswarm::planner::{Method, PlanConfig, Planned, Planner, Start, plan};
use trajswarm::problem::zdt::{Zdt, ZdtKind};
use trajswarm::scenario::Scenario;

/// The paper scenario's problem (its embedded default).
fn paper_problem() -> trajswarm::problem::trajectory::TrajectoryProblem {
    Scenario::load(None).unwrap().problem().unwrap()
}

/// The refined method with a small budget: 600 swarm evaluations, then the refinement, whose
/// last share polishes the front.
fn refined() -> PlanConfig {
    PlanConfig {
        swarm: MopsoConfig {
            population: 40,
            archive: 20,
            seed: 11,
            ..MopsoConfig::default()
        },
        budget: Some(3_000),
        swarm_share: 0.2,
        ..PlanConfig::default()
    }
}

/// Runs `config` by ask and tell with `evaluator`; the evaluations of batch `reorder` (when
/// given, and asked) are told with their rows reversed.
fn ask_tell<E: Evaluator>(config: &PlanConfig, evaluator: &mut E, reorder: Option<u64>) -> Planned {
    let mut planner = Planner::for_evaluator(config, evaluator, Start::Fresh(Vec::new())).unwrap();
    let mut evals = Evaluations::default();
    let mut batches = 0;
    while let Some(batch) = planner.ask().unwrap() {
        let id = batch.id;
        assert_eq!(batch.n_vars, evaluator.dims().n_vars);
        assert_eq!(batch.x.len(), batch.len() * batch.n_vars);
        evaluator.evaluate(batch.x, &mut evals).unwrap();
        if reorder == Some(id) {
            evals = reversed(&evals, evaluator.dims());
        }
        planner.tell(id, &evals).unwrap();
        batches += 1;
    }
    assert!(planner.is_done());
    assert!(batches > 1, "a run of one batch tests nothing");
    planner.finish(evaluator.backend()).unwrap()
}

/// `evals` with its rows in reverse order.
fn reversed(evals: &Evaluations, dims: Dims) -> Evaluations {
    let rows = |v: &[f64], w: usize| -> Vec<f64> { v.chunks(w).rev().flatten().copied().collect() };
    Evaluations {
        n: evals.n,
        objectives: rows(&evals.objectives, dims.n_objectives),
        constraints: rows(&evals.constraints, dims.n_constraints),
    }
}

fn assert_same_run(config: &PlanConfig, evaluator: &mut impl Evaluator) {
    let planned = plan(config, evaluator, |_| {}).unwrap();
    let asked = ask_tell(config, evaluator, None);
    assert!(!planned.result.front.is_empty());
    assert_eq!(fingerprint(&asked), fingerprint(&planned));
    assert_eq!(asked.refine, planned.refine);
    assert_eq!(asked.swarm, planned.swarm);
    assert_eq!(asked.interrupted, planned.interrupted);
}

#[test]
fn ask_tell_reproduces_plan_bit_for_bit_on_the_paper_scenario() {
    let problem = paper_problem();
    let mut e = CpuEvaluator::new(&problem);
    let mut config = refined();
    // a target the refinement improves on: the paper's Table 5 improved-MOPSO point
    config.improve_on = vec![vec![20.0, 1.0, 2.5]];
    assert_same_run(&config, &mut e);
    let planned = plan(&config, &mut e, |_| {}).unwrap();
    assert!(
        planned.refine.rounds > 0 && planned.refine.evaluations > 0,
        "the refinement must run: {:?}",
        planned.refine
    );
}

#[test]
fn ask_tell_reproduces_the_papers_method_and_zdt1() {
    let problem = paper_problem();
    let paper = PlanConfig::paper(MopsoConfig {
        population: 30,
        iterations: 15,
        archive: 30,
        seed: 3,
        ..MopsoConfig::default()
    });
    assert_eq!(paper.method, Method::Paper);
    assert_same_run(&paper, &mut CpuEvaluator::new(&problem));
    let zdt = Zdt::new(ZdtKind::Zdt1);
    assert_same_run(&refined(), &mut CpuEvaluator::new(&zdt));
}

#[test]
fn a_batch_told_in_another_row_order_changes_the_run() {
    let problem = paper_problem();
    let mut e = CpuEvaluator::new(&problem);
    let config = refined();
    let planned = fingerprint(&plan(&config, &mut e, |_| {}).unwrap());
    // the initial swarm, a swarm iteration, a refinement round (the swarm's 600 evaluations
    // are batches 0..=14, the refinement's rounds follow)
    for id in [0, 3, 16] {
        let permuted = fingerprint(&ask_tell(&config, &mut e, Some(id)));
        assert!(
            permuted.2 >= 600 && permuted != planned,
            "batch {id} told in reverse row order gave the same run"
        );
    }
}

#[test]
fn stale_repeated_or_misfit_tells_are_errors() {
    let problem = paper_problem();
    let mut e = CpuEvaluator::new(&problem);
    let mut planner = Planner::for_evaluator(&refined(), &e, Start::Fresh(Vec::new())).unwrap();
    let mut evals = Evaluations::default();
    // nothing asked yet
    let err = planner.tell(0, &evals).unwrap_err().to_string();
    assert!(err.contains("no batch"), "{err}");
    let batch = planner.ask().unwrap().unwrap();
    let (id, x) = (batch.id, batch.x.to_vec());
    assert_eq!(id, 0);
    // asked again before the tell
    let err = planner.ask().unwrap_err().to_string();
    assert!(err.contains("batch 0 is out"), "{err}");
    assert!(planner.state().is_none(), "no state while a batch is out");
    e.evaluate(&x, &mut evals).unwrap();
    let err = planner.tell(id + 1, &evals).unwrap_err().to_string();
    assert!(err.contains(&format!("batch {}", id + 1)), "{err}");
    let mut short = evals.clone();
    short.objectives.pop();
    let err = planner.tell(id, &short).unwrap_err().to_string();
    assert!(err.contains("rows"), "{err}");
    // consistent, but a row short of the batch
    short.n -= 1;
    short.objectives.truncate(short.n * 3);
    short.constraints.truncate(short.n * e.dims().n_constraints);
    assert!(planner.tell(id, &short).is_err());
    // the right answer is still taken after the refused ones
    planner.tell(id, &evals).unwrap();
    assert_eq!(planner.evaluations(), x.len() / e.dims().n_vars);
    let err = planner.tell(id, &evals).unwrap_err().to_string();
    assert!(err.contains("no batch"), "{err}");
    let next = planner.ask().unwrap().unwrap();
    assert_eq!(next.id, 1);
}
