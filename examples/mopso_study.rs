//! The optimiser studies of BENCHMARKS.md ("Optimiser"), reproducible.
//!
//! * `cargo run --release --example mopso_study -- zdt [SEEDS]`: improved vs traditional MOPSO on
//!   ZDT1-4, ZDT6 and DTLZ2 at 25,000 evaluations (population 100, 249 iterations after the
//!   initial swarm), IGD median of SEEDS (default 5) seeds.
//! * `cargo run --release --example mopso_study -- paper [SEEDS]`: the paper scenario (200 × 200,
//!   archive 100) with SEEDS (default 10) seeds of each variant: hypervolume median and spread
//!   (reference: `plan`'s default, `[m · dt_max, 1.1 S2, 1.1 S3 of the fastest trajectory]`),
//!   feasibility of every reported point, and how close the front comes to the points the
//!   reference README says are reachable below the paper's B and C.
//!
//! Optional TOML overrides of the optimiser settings in `STUDY_CFG` (e.g. `STUDY_CFG='h = 0.5'`);
//! `STUDY_ONLY=improved` (or `traditional`) runs one variant of the paper study. With
//! `STUDY_JSON=FILE` every run is also appended to FILE as a JSON line (`scripts/figures.sh`).

use std::time::Instant;

use trajswarm::indicators::{hypervolume, igd, spacing};
use trajswarm::mopso::{Mopso, MopsoConfig, RunResult, Variant};
use trajswarm::problem::Problem;
use trajswarm::problem::dtlz::Dtlz2;
use trajswarm::problem::zdt::{Zdt, ZdtKind};
use trajswarm::scenario::Scenario;

#[path = "support/stats.rs"]
mod stats;
use stats::{median, range};
#[path = "support/record.rs"]
mod record;
use record::record;
#[path = "support/study_cfg.rs"]
mod study_cfg;
use study_cfg::study_config as config;

fn objectives(r: &RunResult) -> Vec<f64> {
    r.front.iter().flat_map(|s| s.objectives.clone()).collect()
}

fn benchmark<P: Problem>(p: &P, truth: &[f64], seeds: u64) {
    let k = p.n_objectives();
    let mut cells = Vec::new();
    for variant in [Variant::Improved, Variant::Traditional] {
        let (mut igds, mut sps, mut sizes) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 1..=seeds {
            let cfg = config(
                &MopsoConfig::default(),
                &[
                    ("algorithm", variant.to_string().into()),
                    ("population", 100.into()),
                    ("iterations", 249.into()),
                    ("seed", (seed as i64).into()),
                ],
            );
            let r = Mopso::new(cfg).unwrap().run_problem(p).unwrap();
            let f = objectives(&r);
            igds.push(igd(&f, truth, k).unwrap());
            record(serde_json::json!({
                "study": "mopso_study_zdt",
                "problem": p.name(),
                "variant": variant.to_string(),
                "seed": seed,
                "igd": igds.last(),
                "front": r.front.len(),
            }));
            sps.push(spacing(&f, k).unwrap());
            sizes.push(r.front.len() as f64);
        }
        let (lo, hi) = range(&igds);
        cells.push(format!(
            "{:.4} ({lo:.4}–{hi:.4}) | {:.4} | {}",
            median(&igds),
            median(&sps),
            median(&sizes)
        ));
    }
    println!("| {} | {} | {} |", p.name(), cells[0], cells[1]);
}

/// The variants to run: both, or the one named in `STUDY_ONLY`.
fn variants() -> Vec<Variant> {
    match std::env::var("STUDY_ONLY") {
        Ok(v) => vec![v.parse().expect("STUDY_ONLY is improved or traditional")],
        Err(_) => vec![Variant::Improved, Variant::Traditional],
    }
}

fn zdt(seeds: u64) {
    println!(
        "| problem | improved IGD median (min–max) | spacing | front | traditional IGD median (min–max) | spacing | front |"
    );
    println!("|---|---|---|---|---|---|---|");
    for kind in ZdtKind::ALL {
        let p = Zdt::new(kind);
        benchmark(&p, &p.true_front(1000), seeds);
    }
    let d = Dtlz2::three();
    benchmark(&d, &d.true_front(44), seeds);
}

/// Smallest relative excess `max_i (p_i - z_i) / z_i` over the front: `<= 0` means a front
/// point weakly dominates `z`.
fn excess(front: &[f64], z: &[f64; 3]) -> f64 {
    front
        .chunks(3)
        .map(|p| {
            (0..3)
                .map(|i| (p[i] - z[i]) / z[i])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}

fn dominating(front: &[f64], z: &[f64; 3]) -> usize {
    front
        .chunks(3)
        .filter(|p| (0..3).all(|i| p[i] <= z[i]) && (0..3).any(|i| p[i] < z[i]))
        .count()
}

fn paper(seeds: u64) {
    let scenario = Scenario::paper();
    let problem = scenario.problem().unwrap();
    let fastest = problem
        .evaluate_details(problem.lower_bounds())
        .unwrap()
        .objectives;
    let t_max: f64 = problem.upper_bounds().iter().sum();
    let reference = vec![t_max, 1.1 * fastest.s2, 1.1 * fastest.s3];
    // the reference README: reachable with B's / C's T and S2, all constraints met
    let below_b = [4.8760, 1.6688, 2.770];
    let below_c = [9.0883, 0.4932, 0.4216];
    let paper_b = [4.8760, 1.6688, 3.0157];
    let paper_c = [9.0883, 0.4932, 0.4656];
    println!("HV reference point: {reference:?}");
    println!(
        "| variant | HV median | HV min–max | all feasible | min S1 | ε to B' | ε to C' | dominate paper B | dominate paper C | run time median [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for variant in variants() {
        let (mut hv, mut eb, mut ec, mut db, mut dc, mut secs, mut t_min) =
            (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
        let mut all_feasible = true;
        for seed in 1..=seeds {
            let cfg = config(
                &scenario.optimizer.swarm,
                &[
                    ("algorithm", variant.to_string().into()),
                    ("seed", (seed as i64).into()),
                ],
            );
            let started = Instant::now();
            let r = Mopso::new(cfg).unwrap().run_problem(&problem).unwrap();
            secs.push(started.elapsed().as_secs_f64());
            let f = objectives(&r);
            hv.push(hypervolume(&f, &reference).unwrap());
            record(serde_json::json!({
                "study": "mopso_study_paper",
                "variant": variant.to_string(),
                "seed": seed,
                "hv": hv.last(),
            }));
            for s in &r.front {
                all_feasible &= s.feasible() && problem.evaluate_details(&s.x).unwrap().feasible;
            }
            eb.push(excess(&f, &below_b));
            ec.push(excess(&f, &below_c));
            db.push(dominating(&f, &paper_b) as f64);
            dc.push(dominating(&f, &paper_c) as f64);
            t_min.push(range(&f.chunks(3).map(|p| p[0]).collect::<Vec<_>>()).0);
        }
        let (lo, hi) = range(&hv);
        let pct = |v: &[f64]| {
            let (a, b) = range(v);
            format!(
                "{:+.2} % ({:+.2}…{:+.2})",
                100.0 * median(v),
                100.0 * a,
                100.0 * b
            )
        };
        println!(
            "| {variant} | {:.4} | {lo:.4}–{hi:.4} | {} | {:.4} | {} | {} | {} | {} | {:.2} |",
            median(&hv),
            if all_feasible { "yes" } else { "NO" },
            median(&t_min),
            pct(&eb),
            pct(&ec),
            median(&db),
            median(&dc),
            median(&secs)
        );
    }
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "zdt".into());
    let seeds: Option<u64> = std::env::args().nth(2).and_then(|s| s.parse().ok());
    match mode.as_str() {
        "zdt" => zdt(seeds.unwrap_or(5)),
        "paper" => paper(seeds.unwrap_or(10)),
        other => {
            eprintln!("unknown study {other:?}: use zdt or paper");
            std::process::exit(2);
        }
    }
}
