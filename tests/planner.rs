//! The default search of `plan` (`planner::plan`, method "refined"): the budget, reproducibility
//! across thread counts, refinement that only improves, and the front quality it is for.

use trajswarm::eval::CpuEvaluator;
use trajswarm::indicators::{hypervolume, igd};
use trajswarm::pareto::dominates;
use trajswarm::planner::{Method, PlanConfig, Planned, plan};
use trajswarm::problem::Problem;
use trajswarm::problem::zdt::{Zdt, ZdtKind};
use trajswarm::scenario::Scenario;

fn paper_config() -> (
    PlanConfig,
    trajswarm::problem::trajectory::TrajectoryProblem,
) {
    let scenario = Scenario::load(None).unwrap();
    let problem = scenario.problem().unwrap();
    let config = scenario.optimizer;
    (config, problem)
}

fn run<P: Problem>(config: &PlanConfig, problem: &P) -> Planned {
    let mut e = CpuEvaluator::new(problem);
    plan(config, &mut e, |_| {}).unwrap()
}

/// Hypervolume of the feasible front, normalised with ideal [3.75, 0, 0], nadir [35, 3.5, 9] and
/// reference 1.1 (the project's measure; at most 1.331).
fn normalised_hv(p: &Planned) -> f64 {
    let (ideal, nadir) = ([3.75, 0.0, 0.0], [35.0, 3.5, 9.0]);
    let f: Vec<f64> = p
        .result
        .front
        .iter()
        .filter(|s| s.feasible())
        .flat_map(|s| (0..3).map(move |j| (s.objectives[j] - ideal[j]) / (nadir[j] - ideal[j])))
        .collect();
    hypervolume(&f, &[1.1; 3]).unwrap()
}

#[test]
fn evaluations_never_exceed_the_budget() {
    let p = Zdt::new(ZdtKind::Zdt1);
    for budget in [2_000, 3_333, 7_001] {
        let config = PlanConfig {
            budget: Some(budget),
            swarm: trajswarm::mopso::MopsoConfig {
                population: 40,
                archive: 30,
                ..Default::default()
            },
            ..PlanConfig::default()
        };
        let r = run(&config, &p);
        assert!(r.result.evaluations <= budget, "{budget}");
        // the refinement takes what the swarm leaves, up to less than one member's pattern
        assert!(
            r.result.evaluations + 33 > budget,
            "{} of {budget}",
            r.result.evaluations
        );
        assert_eq!(
            r.result.history.last().unwrap().evaluations,
            r.result.evaluations
        );
        assert_eq!(
            r.result.evaluations,
            40 * (r.swarm.iterations + 1) + r.refine.evaluations
        );
        assert!(r.refine.rounds > 0 && r.refine.moves > 0);
        assert_eq!(r.result.front.len(), r.result.archive.len().min(30));
        // the front is part of the archive and nothing in the archive dominates it
        for s in &r.result.front {
            assert!(r.result.archive.contains(s));
            assert!(
                r.result
                    .archive
                    .iter()
                    .all(|a| !dominates(&a.objectives, &s.objectives))
            );
        }
    }
    // a budget below the swarm's own evaluations is an error naming it
    let config = PlanConfig {
        budget: Some(100),
        iterations: Some(10),
        ..PlanConfig::default()
    };
    let e = config.resolved_swarm().unwrap_err().to_string();
    assert!(e.contains("budget"), "{e}");
}

#[test]
fn same_seed_same_front_for_any_thread_count() {
    let (mut config, problem) = paper_config();
    config.budget = Some(6_000);
    config.swarm.population = 60;
    config.swarm.archive = 20;
    let runs: Vec<Planned> = [1, 2, 3]
        .iter()
        .map(|&threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run(&config, &problem))
        })
        .collect();
    for r in &runs[1..] {
        assert_eq!(r.result.front, runs[0].result.front);
        assert_eq!(r.result.archive, runs[0].result.archive);
        assert_eq!(r.result.history, runs[0].result.history);
        assert_eq!(r.refine, runs[0].refine);
    }
    config.swarm.seed += 1;
    assert_ne!(run(&config, &problem).result.front, runs[0].result.front);
}

#[test]
fn refinement_improves_the_paper_front_and_beats_the_papers_points() {
    // the default plan (the paper scenario at 40,000 evaluations) against the paper's own
    // algorithm at the same budget, seed 1
    let (config, problem) = paper_config();
    assert_eq!(config.method, Method::Refined);
    let refined = run(&config, &problem);
    assert!(refined.result.evaluations <= 40_000);
    let mut paper = PlanConfig::paper(config.swarm.clone());
    paper.swarm.archive_cap = None;
    let paper = run(&paper, &problem);
    assert_eq!(paper.result.evaluations, 200 * 201);
    let (hv_refined, hv_paper) = (normalised_hv(&refined), normalised_hv(&paper));
    // measured: 1.206103 against 1.193091; pymoo's NSGA-II reaches 1.2010, CMOPSO 1.2036 (200
    // points); the best 100-point subset of a dense reference front 1.2060
    assert!(hv_refined > 1.2060, "{hv_refined}");
    assert!(hv_paper < 1.1950, "{hv_paper}");
    assert_eq!(refined.result.front.len(), 100);
    assert!(refined.result.front.iter().all(|s| s.feasible()));
    // the archive holds the whole front (the polish's members included, 10 of which its
    // crowding had thinned)
    let archive = &refined.result.archive;
    assert!(refined.result.front.iter().all(|s| archive.contains(s)));
    // the scenario asks to improve on Table 4's B and C: some member dominates each
    for t in [[4.876, 1.6688, 3.0157], [9.0883, 0.4932, 0.4656]] {
        assert!(
            refined
                .result
                .front
                .iter()
                .any(|s| dominates(&s.objectives, &t)),
            "{t:?}"
        );
        assert!(
            !paper
                .result
                .front
                .iter()
                .any(|s| dominates(&s.objectives, &t))
        );
    }
}

/// Ten times the budget gives a better front: the polish keeps moving the reported members
/// towards the hypervolume-optimal spacing (measured, seed 1: 1.206103 at 40,000 evaluations,
/// 1.206210 at 400,000, using all of them).
#[test]
fn a_tenfold_budget_raises_the_hypervolume() {
    let (mut config, problem) = paper_config();
    let base = normalised_hv(&run(&config, &problem));
    config.budget = Some(400_000);
    let large = run(&config, &problem);
    assert!(
        large.result.evaluations > 390_000,
        "{}",
        large.result.evaluations
    );
    let hv = normalised_hv(&large);
    assert!(hv > base + 5e-5, "{hv} against {base}");
}

/// The refined front's objectives (row-major) on a ZDT problem: population 100 at 25,100
/// evaluations (pymoo 0.6.2 NSGA-II's budget in the comparison).
fn zdt_front(p: &Zdt, seed: u64) -> Vec<f64> {
    let config = PlanConfig {
        budget: Some(25_100),
        swarm: trajswarm::mopso::MopsoConfig {
            population: 100,
            seed,
            ..Default::default()
        },
        ..PlanConfig::default()
    };
    run(&config, p)
        .result
        .front
        .iter()
        .flat_map(|s| s.objectives.clone())
        .collect()
}

#[test]
fn refined_zdt1_front_is_close_to_the_true_one() {
    // measured IGD 3.8e-3 to 3.9e-3 (seeds 1-3) against NSGA-II's 4.8e-3
    let p = Zdt::new(ZdtKind::Zdt1);
    let d = igd(&zdt_front(&p, 3), &p.true_front(1000), 2).unwrap();
    assert!(d < 4.8e-3, "IGD {d}");
}

#[test]
fn refined_zdt3_front_covers_every_segment() {
    // ZDT3's front is five disconnected segments; at seed 1 the swarm's archive reached only
    // four (IGD 3.4e-2 before the difference moves and the members chosen every round).
    // Measured IGD below NSGA-II's 4.9e-3 on seeds 1-5 but seed 4 (5.0e-3; BENCHMARKS.md)
    let p = Zdt::new(ZdtKind::Zdt3);
    let f = zdt_front(&p, 1);
    let truth = p.true_front(1000);
    // each segment of the true front (a run of f1 with no gap wider than 0.05) holds members
    let mut segments: Vec<(f64, f64)> = Vec::new();
    for t in truth.chunks(2) {
        match segments.last_mut() {
            Some(s) if t[0] - s.1 < 0.05 => s.1 = t[0],
            _ => segments.push((t[0], t[0])),
        }
    }
    assert_eq!(segments.len(), 5, "{segments:?}");
    for (lo, hi) in &segments {
        let n = f.chunks(2).filter(|m| *lo <= m[0] && m[0] <= *hi).count();
        assert!(n >= 5, "{n} members in [{lo}, {hi}]");
    }
    let d = igd(&f, &truth, 2).unwrap();
    assert!(d < 4.9e-3, "IGD {d}");
}

/// The default plan's reported members are polished: from each of 10 members spread over the
/// front, 25 more rounds of the ε-constraint search (at the member's own travel time and
/// acceleration) lower S3 by 0.4 % on average (measured, seed 1; at most 3.0 %), against 1.2 %
/// (at most 5.3 %) without the polish (`polish_share` 0).
#[test]
fn reported_members_are_polished_onto_the_front() {
    use trajswarm::mopso::SwarmRng;
    use trajswarm::refine::{Goal, Mode, Poll, PollConfig};
    let (config, problem) = paper_config();
    // the relative S3 that 25 further rounds take off each of 10 members
    let gains = |config: &PlanConfig| -> Vec<f64> {
        let front = run(config, &problem).result.front;
        let mut e = CpuEvaluator::new(&problem);
        let mut poll = Poll::new(
            PollConfig::default(),
            problem.lower_bounds(),
            problem.upper_bounds(),
        )
        .unwrap();
        let mut rng = SwarmRng::new(5);
        (0..10)
            .map(|i| {
                let s = &front[i * (front.len() - 1) / 9];
                let mut m = vec![poll.member(&s.x, &s.objectives, &s.constraints, Goal::Front)];
                for _ in 0..25 {
                    poll.round(&mut m, &mut e, usize::MAX, Mode::Explore, &mut rng)
                        .unwrap();
                }
                1.0 - m[0].f[2] / s.objectives[2]
            })
            .collect()
    };
    let mean = |g: &[f64]| g.iter().sum::<f64>() / g.len() as f64;
    let polished = gains(&config);
    assert!(mean(&polished) < 0.006, "{polished:?}");
    assert!(polished.iter().all(|g| *g < 0.04), "{polished:?}");
    let mut unpolished = config.clone();
    unpolished.polish_share = Some(0.0);
    let unpolished = gains(&unpolished);
    assert!(mean(&unpolished) > 2.0 * mean(&polished), "{unpolished:?}");
}
