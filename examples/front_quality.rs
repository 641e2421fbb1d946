//! The "Fronts against budget" table of BENCHMARKS.md: the default `plan` search (method
//! "refined") on the paper scenario at several budgets and seeds, against the paper's
//! algorithm at 40,000 evaluations.
//!
//! Per run: the normalised hypervolume of the feasible front (ideal [3.75, 0, 0], nadir
//! [35, 3.5, 9], reference 1.1 per objective, at most 1.331), whether some member dominates the
//! paper's B and C, the wall time, and the **S3 excess**: for `SAMPLE` members spread evenly over
//! the front sorted by T, the member's S3 over the best S3 reachable with `T <= its T` and
//! `S2 <= its S2`. The best reachable is the least S3 among the member itself and a capped run
//! (the same search, `--max-s1 T --max-s2 S2`, budget `CAP_BUDGET`, front 20, seed 99).
//!
//! Run: `cargo run --release --example front_quality -- [BUDGETS] [SEEDS] [SAMPLE] [CAP_BUDGET]
//! [METHODS]`, e.g. `-- 40000,400000 1,2,3 12 200000 paper,refined` (the defaults). `SAMPLE = 0`
//! skips the excess; `METHODS` picks the paper's run (`paper`) and the budgeted ones
//! (`refined`). With `STUDY_JSON=FILE` every run is also appended to FILE as a JSON line
//! (`scripts/figures.sh`).

use std::time::Instant;

use trajswarm::eval::{Capped, CpuEvaluator, ObjectiveCaps};
use trajswarm::indicators::hypervolume;
use trajswarm::mopso::Solution;
use trajswarm::pareto::dominates;
use trajswarm::planner::{PlanConfig, plan};
use trajswarm::problem::trajectory::TrajectoryProblem;
use trajswarm::report::paper::TABLE4;
use trajswarm::scenario::Scenario;

#[path = "support/stats.rs"]
mod stats;
use stats::{median, range};
#[path = "support/record.rs"]
mod record;
use record::record;

fn list<T: std::str::FromStr>(arg: Option<&String>, default: &str) -> Vec<T> {
    arg.map_or(default, |s| s.as_str())
        .split(',')
        .map(|v| v.parse().ok().expect("a comma-separated list of numbers"))
        .collect()
}

/// The front of one planned run with optional caps on S1 and S2, and its wall time [s].
fn front(
    problem: &TrajectoryProblem,
    config: &PlanConfig,
    caps: Option<(f64, f64)>,
) -> trajswarm::Result<(Vec<Solution>, f64)> {
    let caps = caps.map_or(vec![None; 3], |(t, s2)| vec![Some(t), Some(s2), None]);
    let mut e = Capped::new(
        CpuEvaluator::new(problem),
        ObjectiveCaps::new(caps, &["S1", "S2", "S3"])?,
    )?;
    let started = Instant::now();
    let r = plan(config, &mut e, |_| {})?;
    let front = r
        .result
        .front
        .into_iter()
        .filter(|s| s.feasible())
        .collect();
    Ok((front, started.elapsed().as_secs_f64()))
}

fn normalised_hv(front: &[Solution]) -> f64 {
    let (ideal, nadir) = ([3.75, 0.0, 0.0], [35.0, 3.5, 9.0]);
    let f: Vec<f64> = front
        .iter()
        .flat_map(|s| (0..3).map(move |j| (s.objectives[j] - ideal[j]) / (nadir[j] - ideal[j])))
        .collect();
    hypervolume(&f, &[1.1; 3]).expect("finite objectives")
}

/// S3 excess [%] of `sample` members spread over the front (sorted by S1).
fn excesses(
    problem: &TrajectoryProblem,
    base: &PlanConfig,
    members: &[Solution],
    sample: usize,
    cap_budget: usize,
) -> trajswarm::Result<Vec<f64>> {
    let mut capped = base.clone();
    capped.budget = Some(cap_budget);
    capped.swarm.archive = 20;
    capped.swarm.seed = 99;
    capped.improve_on.clear();
    let mut out = Vec::new();
    for j in 0..sample.min(members.len()) {
        let i = j * (members.len() - 1) / (sample.max(2) - 1);
        let p = &members[i].objectives;
        let (capped_front, _) = front(problem, &capped, Some((p[0], p[1])))?;
        let best = capped_front
            .iter()
            .map(|s| s.objectives[2])
            .fold(f64::INFINITY, f64::min);
        out.push(100.0 * (p[2] / best.min(p[2]) - 1.0));
    }
    Ok(out)
}

fn main() -> trajswarm::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let budgets: Vec<usize> = list(args.first(), "40000,400000");
    let seeds: Vec<u64> = list(args.get(1), "1,2,3");
    let sample: usize = list(args.get(2), "12")[0];
    let cap_budget: usize = list(args.get(3), "200000")[0];
    let methods: Vec<String> = args
        .get(4)
        .map_or("paper,refined", |s| s.as_str())
        .split(',')
        .map(String::from)
        .collect();
    let scenario = Scenario::load(None)?;
    let problem = scenario.problem()?;
    let base = scenario.optimizer.clone();
    let b = TABLE4[1].1;
    let c = TABLE4[2].1;
    println!(
        "| method | budget | seed | HV | dominates B / C | excess median | excess p90 | wall [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut runs: Vec<(String, PlanConfig)> = vec![("paper".into(), {
        let mut p = PlanConfig::paper(base.swarm.clone());
        p.swarm.archive_cap = None;
        p
    })];
    for &budget in &budgets {
        let mut r = base.clone();
        r.budget = Some(budget);
        runs.push(("refined".into(), r));
    }
    runs.retain(|(name, _)| methods.contains(name));
    for (name, config) in &runs {
        let mut hvs = Vec::new();
        for &seed in &seeds {
            let mut cfg = config.clone();
            cfg.swarm.seed = seed;
            let (f, wall) = front(&problem, &cfg, None)?;
            let hv = normalised_hv(&f);
            hvs.push(hv);
            let beats = |t: [f64; 3]| f.iter().any(|s| dominates(&s.objectives, &t));
            let ex = if sample > 0 {
                excesses(&problem, &base, &f, sample, cap_budget)?
            } else {
                Vec::new()
            };
            let mut sorted = ex.clone();
            sorted.sort_by(f64::total_cmp);
            let p90 =
                (!ex.is_empty()).then(|| sorted[((ex.len() - 1) as f64 * 0.9).round() as usize]);
            let ex_median = (!ex.is_empty()).then(|| median(&ex));
            let (med, p90_text) = match (ex_median, p90) {
                (Some(m), Some(p)) => {
                    eprintln!(
                        "{name} {budget:?} seed {seed}: excesses [%] {sorted:.2?}",
                        budget = cfg.budget
                    );
                    (format!("{m:+.2} %"), format!("{p:+.2} %"))
                }
                _ => ("–".to_string(), "–".to_string()),
            };
            let evaluations = cfg.budget.unwrap_or(40_200);
            record(serde_json::json!({
                "study": "front_quality",
                "method": name,
                "budget": evaluations,
                "seed": seed,
                "hv": hv,
                "dominates_b": beats(b),
                "dominates_c": beats(c),
                "excess_sample": sample,
                "cap_budget": cap_budget,
                "excess_sorted": sorted,
                "excess_median": ex_median,
                "excess_p90": p90,
                "excess_max": sorted.last(),
                "wall_s": wall,
            }));
            let budget = cfg.budget.map_or("40,200".to_string(), |b| b.to_string());
            println!(
                "| {name} | {budget} | {seed} | {hv:.6} | {} / {} | {med} | {p90_text} | {wall:.2} |",
                beats(b),
                beats(c)
            );
        }
        let (lo, hi) = range(&hvs);
        println!(
            "| {name} | | median (range) | {:.6} ({lo:.6}–{hi:.6}) | | | | |",
            median(&hvs)
        );
    }
    Ok(())
}
