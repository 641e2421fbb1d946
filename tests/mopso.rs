//! End-to-end tests of the optimiser on benchmark problems: convergence, constraints,
//! reproducibility across thread counts.

use trajswarm::eval::{CpuEvaluator, Evaluator};
use trajswarm::indicators::{hypervolume, igd};
use trajswarm::mopso::{Mopso, MopsoConfig, RunResult, Variant};
use trajswarm::problem::Problem;
use trajswarm::problem::dtlz::Dtlz2;
use trajswarm::problem::zdt::{Zdt, ZdtKind};

fn objectives(r: &RunResult) -> Vec<f64> {
    r.front.iter().flat_map(|s| s.objectives.clone()).collect()
}

fn config(variant: Variant, population: usize, iterations: usize, seed: u64) -> MopsoConfig {
    MopsoConfig {
        algorithm: variant,
        population,
        iterations,
        seed,
        ..MopsoConfig::default()
    }
}

#[test]
fn zdt1_converges_at_small_budget() {
    let p = Zdt::new(ZdtKind::Zdt1);
    let truth = p.true_front(500);
    let r = Mopso::new(config(Variant::Improved, 100, 100, 3))
        .unwrap()
        .run_problem(&p)
        .unwrap();
    assert_eq!(r.evaluations, 100 * 101);
    assert_eq!(r.history.len(), 101);
    assert!(r.front.len() <= 100 && r.front.len() > 20);
    let d = igd(&objectives(&r), &truth, 2).unwrap();
    // a random sample of 5,000 points has IGD ≈ 2; the converged front is within 0.05
    assert!(d < 0.05, "IGD {d}");
    // the history's hypervolume never decreases by much and ends high
    let hvs: Vec<f64> = r.history.iter().map(|h| h.hypervolume.unwrap()).collect();
    let worst_drop = hvs
        .windows(2)
        .map(|w| (w[0] - w[1]) / w[0])
        .fold(f64::NEG_INFINITY, f64::max);
    // measured: at most 2.1e-4 (grid truncation may drop a member that held volume)
    assert!(
        worst_drop < 1e-3,
        "the HV history fell by {worst_drop:e} relative"
    );
    let hv_end = r.history.last().unwrap().hypervolume.unwrap();
    let hv_exact = hypervolume(&objectives(&r), &r.hv_reference).unwrap();
    assert_eq!(hv_end, hv_exact);
    assert!(hv_end > r.history[0].hypervolume.unwrap());
}

#[test]
fn same_seed_same_front_for_any_thread_count() {
    let p = Dtlz2::three();
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            // population > the evaluator's chunk so that 2 threads really split the swarm
            let cfg = config(Variant::Improved, 300, 15, seed);
            Mopso::new(cfg).unwrap().run_problem(&p).unwrap()
        })
    };
    let a = run(1, 7);
    let b = run(2, 7);
    let c = run(2, 8);
    let bits = |r: &RunResult| -> Vec<u64> {
        r.front
            .iter()
            .flat_map(|s| {
                s.x.iter()
                    .chain(&s.objectives)
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.history, b.history);
    assert_ne!(bits(&a), bits(&c));
}

/// BNH (Binh & Korn 1997): two objectives, two constraints, feasible front known.
struct Bnh {
    lower: [f64; 2],
    upper: [f64; 2],
}

impl Problem for Bnh {
    type Workspace = ();
    fn name(&self) -> &str {
        "bnh"
    }
    fn n_vars(&self) -> usize {
        2
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn n_constraints(&self) -> usize {
        2
    }
    fn lower_bounds(&self) -> &[f64] {
        &self.lower
    }
    fn upper_bounds(&self) -> &[f64] {
        &self.upper
    }
    fn workspace(&self) {}
    fn evaluate(&self, x: &[f64], _: &mut (), f: &mut [f64], g: &mut [f64]) {
        f[0] = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
        f[1] = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
        // normalised: ((x1-5)² + x2²)/25 - 1 <= 0, 1 - ((x1-8)² + (x2+3)²)/7.7 <= 0
        g[0] = ((x[0] - 5.0).powi(2) + x[1] * x[1]) / 25.0 - 1.0;
        g[1] = 1.0 - ((x[0] - 8.0).powi(2) + (x[1] + 3.0).powi(2)) / 7.7;
    }
}

#[test]
fn constrained_front_is_feasible() {
    // a box where most of the space violates g1: x1 in [0, 15]
    let p = Bnh {
        lower: [0.0, 0.0],
        upper: [15.0, 3.0],
    };
    for variant in [Variant::Improved, Variant::Traditional] {
        let r = Mopso::new(config(variant, 60, 60, 1))
            .unwrap()
            .run_problem(&p)
            .unwrap();
        assert!(!r.front.is_empty());
        for s in &r.front {
            assert!(s.feasible(), "{variant:?}: {s:?}");
            assert!(s.constraints.iter().all(|&g| g <= 0.0));
        }
        // the BNH front runs from (0, 50) to (136, 4): both ends approached
        let f1_min = r
            .front
            .iter()
            .map(|s| s.objectives[0])
            .fold(f64::INFINITY, f64::min);
        let f2_min = r
            .front
            .iter()
            .map(|s| s.objectives[1])
            .fold(f64::INFINITY, f64::min);
        assert!(
            f1_min < 10.0 && f2_min < 6.0,
            "{variant:?}: {f1_min} {f2_min}"
        );
        assert!(r.history.iter().all(|h| h.archive_size <= 100));
    }
}

/// One variable, one objective, a constraint met only in a narrow band: x ∈ [0.70, 0.71].
struct Narrow;

impl Problem for Narrow {
    type Workspace = ();
    fn name(&self) -> &str {
        "narrow"
    }
    fn n_vars(&self) -> usize {
        1
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn n_constraints(&self) -> usize {
        1
    }
    fn lower_bounds(&self) -> &[f64] {
        &[0.0]
    }
    fn upper_bounds(&self) -> &[f64] {
        &[1.0]
    }
    fn workspace(&self) {}
    fn evaluate(&self, x: &[f64], _: &mut (), f: &mut [f64], g: &mut [f64]) {
        f[0] = x[0];
        f[1] = 1.0 - x[0];
        g[0] = (x[0] - 0.705).abs() - 0.005;
    }
}

#[test]
fn infeasible_start_is_driven_to_feasibility() {
    // 4 particles rarely start in the band; the least-violating leader pulls them in
    let mut ever_infeasible_archive = false;
    for seed in 0..5 {
        let r = Mopso::new(config(Variant::Improved, 4, 60, seed))
            .unwrap()
            .run_problem(&Narrow)
            .unwrap();
        ever_infeasible_archive |= !r.history[0].archive_feasible;
        assert!(r.history.last().unwrap().archive_feasible, "seed {seed}");
        assert!(
            r.front
                .iter()
                .all(|s| s.feasible() && (0.70..=0.71).contains(&s.x[0]))
        );
    }
    assert!(
        ever_infeasible_archive,
        "the test should start infeasible at least once"
    );
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let p = Zdt::new(ZdtKind::Zdt1);
    let m = Mopso::new(MopsoConfig::default()).unwrap();
    let dims = CpuEvaluator::new(&p).dims();
    let mut lower = p.lower_bounds().to_vec();
    let upper = p.upper_bounds().to_vec();
    let err = m
        .initial_swarm(dims, &lower[1..], &upper, &[])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("lower bounds") && err.contains("29 values"),
        "{err}"
    );
    lower[3] = 2.0;
    let err = m
        .initial_swarm(dims, &lower, &upper, &[])
        .unwrap_err()
        .to_string();
    assert!(err.contains("bounds[3]"), "{err}");
    let bad_ref = MopsoConfig {
        hv_reference: Some(vec![1.0]),
        ..MopsoConfig::default()
    };
    let err = Mopso::new(bad_ref)
        .unwrap()
        .run_problem(&p)
        .unwrap_err()
        .to_string();
    assert!(err.contains("hv_reference"), "{err}");
    let err = Mopso::new(MopsoConfig {
        population: 0,
        ..MopsoConfig::default()
    })
    .unwrap_err()
    .to_string();
    assert!(err.contains("population"), "{err}");
}
