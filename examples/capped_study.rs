//! The capped runs of BENCHMARKS.md ("Targeted runs reach below the paper's B and C"): the
//! paper scenario's improved MOPSO (200 × 200, archive 100) with objective caps at the T and
//! S2 of the points the reference reaches below the paper's B and C (`REACHABLE`), one run per
//! seed. Per cap: the best S3 of the front, its excess over the reachable S3, and how many
//! members dominate the paper's own point; median and range over the seeds.
//!
//! Run: `cargo run --release --example capped_study -- [SEEDS]` (default 10, seeds 1..=SEEDS).
//!
//! `cargo run --release --example capped_study -- members`: how far the uncapped front is from
//! converged in S3 at a given T and S2. Ten members of the seed-1 uncapped front, evenly spread
//! over its members sorted by T, are each re-planned with caps at their own S1 and S2 (seed 1);
//! the gap is the member's S3 over the capped run's best.
//!
//! `STUDY_CFG` (TOML) overrides the optimiser settings, e.g. `STUDY_CFG='iterations = 5'` for a
//! smoke run; with `STUDY_JSON=FILE` every run is also appended to FILE as a JSON line
//! (`scripts/figures.sh`).

use trajswarm::eval::{Capped, CpuEvaluator, ObjectiveCaps};
use trajswarm::mopso::{Mopso, MopsoConfig};
use trajswarm::problem::trajectory::TrajectoryProblem;
use trajswarm::report::paper::{REACHABLE, TABLE4};
use trajswarm::scenario::Scenario;

#[path = "support/stats.rs"]
mod stats;
#[path = "support/study_cfg.rs"]
mod study_cfg;
use stats::{median, range};
use study_cfg::study_config;
#[path = "support/record.rs"]
mod record;
use record::record;

/// The objectives of the feasible front members (sorted by S1) of a run with caps on S1 and
/// S2 (`None`: uncapped), and the front's size.
fn feasible_front(
    problem: &TrajectoryProblem,
    base: &MopsoConfig,
    caps: Option<(f64, f64)>,
    seed: u64,
) -> trajswarm::Result<(Vec<Vec<f64>>, usize)> {
    let caps = caps.map_or(vec![None; 3], |(t, s2)| vec![Some(t), Some(s2), None]);
    let caps = ObjectiveCaps::new(caps, &["S1", "S2", "S3"])?;
    let mut evaluator = Capped::new(CpuEvaluator::new(problem), caps)?;
    let config = MopsoConfig {
        seed,
        ..base.clone()
    };
    let run = Mopso::new(config)?.run(&mut evaluator, |_| {})?;
    let feasible = run
        .front
        .iter()
        .filter(|s| s.feasible())
        .map(|s| s.objectives.clone())
        .collect();
    Ok((feasible, run.front.len()))
}

fn best_s3(front: &[Vec<f64>]) -> f64 {
    front.iter().map(|f| f[2]).fold(f64::INFINITY, f64::min)
}

/// The runs capped at the reachable points below B and C, seeds `1..=seeds`.
fn below_b_and_c(
    problem: &TrajectoryProblem,
    base: &MopsoConfig,
    seeds: u64,
) -> trajswarm::Result<()> {
    for (name, reach) in REACHABLE {
        let paper = TABLE4.iter().find(|(n, _)| *n == name).expect("Table 4").1;
        let (mut best, mut excess, mut dominating) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 1..=seeds {
            let (feasible, size) = feasible_front(problem, base, Some((reach[0], reach[1])), seed)?;
            let s3 = best_s3(&feasible);
            let dom = feasible
                .iter()
                .filter(|f| {
                    f.iter().zip(&paper).all(|(a, b)| a <= b)
                        && f.iter().zip(&paper).any(|(a, b)| a < b)
                })
                .count();
            println!(
                "caps at {name}, seed {seed}: {} feasible of {size}, best S3 {s3:.4} ({:+.1} % over reachable), {dom} dominate the paper's {name}",
                feasible.len(),
                100.0 * (s3 / reach[2] - 1.0)
            );
            record(serde_json::json!({
                "study": "capped_study",
                "caps_at": name,
                "seed": seed,
                "feasible": feasible.len(),
                "front": size,
                "best_s3": s3,
                "excess_over_reachable_percent": 100.0 * (s3 / reach[2] - 1.0),
                "dominating_paper_point": dom,
            }));
            best.push(s3);
            excess.push(100.0 * (s3 / reach[2] - 1.0));
            dominating.push(dom as f64);
        }
        let ((b0, b1), (e0, e1), (d0, _)) = (range(&best), range(&excess), range(&dominating));
        println!(
            "caps at {name} (paper S3 {}, reachable {}): best S3 {:.4} ({b0:.4}-{b1:.4}), {:+.1} % ({e0:+.1}...{e1:+.1} %) over reachable, members dominating the paper's point {} ({d0})\n",
            paper[2],
            reach[2],
            median(&best),
            median(&excess),
            median(&dominating)
        );
    }
    Ok(())
}

/// The `members` study (module documentation).
fn members(problem: &TrajectoryProblem, base: &MopsoConfig) -> trajswarm::Result<()> {
    let (front, _) = feasible_front(problem, base, None, 1)?;
    let mut gaps = Vec::new();
    for i in 0..10 {
        let m = &front[i * (front.len() - 1) / 9];
        let (capped, _) = feasible_front(problem, base, Some((m[0], m[1])), 1)?;
        let best = best_s3(&capped);
        let gap = 100.0 * (m[2] / best - 1.0);
        println!(
            "member ({:.3}, {:.3}, {:.4}): capped run's S3 {best:.4}, gap {gap:+.1} %",
            m[0], m[1], m[2]
        );
        record(serde_json::json!({
            "study": "capped_study_members",
            "member": m,
            "capped_best_s3": best,
            "gap_percent": gap,
        }));
        gaps.push(gap);
    }
    println!("median gap {:+.1} %", median(&gaps));
    Ok(())
}

fn main() -> trajswarm::Result<()> {
    let scenario = Scenario::paper();
    let problem = scenario.problem()?;
    let base = study_config(&scenario.optimizer.swarm, &[]);
    match std::env::args().nth(1).as_deref() {
        Some("members") => members(&problem, &base),
        arg => {
            let seeds = arg.map_or(10, |s| s.parse().expect("SEEDS: a number or `members`"));
            below_b_and_c(&problem, &base, seeds)
        }
    }
}
