//! Whole optimiser runs on the paper scenario at small budgets: the same seed gives a
//! bit-identical front for 1, 2, 3 and 8 threads (the trajectory problem's 8-lane batch path,
//! whose chunk sizes follow the thread count), and the improved MOPSO beats the traditional one
//! on every seed (normalised hypervolume, `tests/quality`).

mod quality;

use trajswarm::eval::CpuEvaluator;
use trajswarm::mopso::{Mopso, MopsoConfig, RunResult, Variant};
use trajswarm::scenario::Scenario;

/// A run of the paper scenario's settings with the given variant, budget and seed, in a rayon
/// pool of `threads` threads.
fn paper_run(
    variant: Variant,
    population: usize,
    iterations: usize,
    seed: u64,
    threads: usize,
) -> RunResult {
    let scenario = Scenario::paper();
    let problem = scenario.problem().expect("paper problem");
    let config = MopsoConfig {
        algorithm: variant,
        population,
        iterations,
        seed,
        ..scenario.optimizer.swarm.clone()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("rayon pool");
    pool.install(|| {
        Mopso::new(config)
            .expect("config")
            .run(&mut CpuEvaluator::new(&problem), |_| {})
            .expect("run")
    })
}

fn hv(r: &RunResult) -> f64 {
    quality::normalised_hypervolume(
        r.front
            .iter()
            .map(|s| (s.objectives.as_slice(), s.feasible())),
    )
}

/// Every bit of a run's outcome: decision vectors, objectives and constraints of the front.
fn bits(r: &RunResult) -> Vec<u64> {
    r.front
        .iter()
        .flat_map(|s| s.x.iter().chain(&s.objectives).chain(&s.constraints))
        .map(|v| v.to_bits())
        .collect()
}

/// 100 particles: chunks of 32, 16, 16 and 8 particles for 1, 2, 3 and 8 threads, each with
/// a tail of 4, a partial group of the 8 SIMD lanes.
#[test]
fn same_seed_same_paper_front_for_1_2_3_and_8_threads() {
    let one = paper_run(Variant::Improved, 100, 20, 5, 1);
    assert!(one.front.len() > 10, "front of {}", one.front.len());
    for threads in [2, 3, 8] {
        let other = paper_run(Variant::Improved, 100, 20, 5, threads);
        assert_eq!(bits(&one), bits(&other), "{threads} threads");
        assert_eq!(one.history, other.history, "{threads} threads");
    }
    // The comparison sees a change: another seed gives another front.
    assert_ne!(
        bits(&one),
        bits(&paper_run(Variant::Improved, 100, 20, 6, 1))
    );
}

/// The paper's claim at a reduced budget (30 particles × 30 iterations, seeds 1-3): the
/// improved MOPSO's normalised hypervolume is above the traditional one's on every seed by
/// more than 5 %. Measured (2 threads): improved 1.1932 / 1.1906 / 1.1888 against traditional
/// 1.0515 / 1.0572 / 1.0668, margins +13.5 / +12.6 / +11.4 %; on seeds 4-6 +24.8 / +12.6 /
/// +8.8 %.
#[test]
fn improved_beats_traditional_on_every_seed() {
    for seed in 1..=3 {
        let improved = hv(&paper_run(Variant::Improved, 30, 30, seed, 2));
        let traditional = hv(&paper_run(Variant::Traditional, 30, 30, seed, 2));
        assert!(
            improved > 1.05 * traditional,
            "seed {seed}: improved HV {improved:.4}, traditional {traditional:.4}"
        );
    }
}
