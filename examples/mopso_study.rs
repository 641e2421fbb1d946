//! The optimiser studies of BENCHMARKS.md, reproducible: improved vs traditional MOPSO on ZDT1,
//! ZDT2, ZDT3 and DTLZ2 at 25,000 evaluations (population 100 × 250 iterations; IGD median of 5
//! seeds).
//!
//! `cargo run --release --example mopso_study [-- SEEDS]`

use trajswarm::indicators::{igd, spacing};
use trajswarm::mopso::{Mopso, MopsoConfig, RunResult, Variant};
use trajswarm::problem::Problem;
use trajswarm::problem::dtlz::Dtlz2;
use trajswarm::problem::zdt::{Zdt, ZdtKind};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn objectives(r: &RunResult) -> Vec<f64> {
    r.front.iter().flat_map(|s| s.objectives.clone()).collect()
}

fn study<P: Problem>(p: &P, truth: &[f64], seeds: u64) {
    let k = p.n_objectives();
    let mut cells = Vec::new();
    for variant in [Variant::Improved, Variant::Traditional] {
        let mut igds = Vec::new();
        let mut sps = Vec::new();
        let mut sizes = Vec::new();
        for seed in 1..=seeds {
            let mut t: toml::Table =
                toml::from_str(&std::env::var("STUDY_CFG").unwrap_or_default()).unwrap();
            t.insert("algorithm".into(), variant.to_string().into());
            t.insert("population".into(), 100.into());
            t.insert("iterations".into(), 249.into());
            t.insert("seed".into(), (seed as i64).into());
            let cfg = MopsoConfig::from_table(&t).unwrap();
            let r = Mopso::new(cfg).unwrap().run_problem(p).unwrap();
            let f = objectives(&r);
            igds.push(igd(&f, truth, k).unwrap());
            sps.push(spacing(&f, k).unwrap());
            sizes.push(r.front.len() as f64);
        }
        cells.push(format!(
            "{:.4} ({:.4}–{:.4}), spacing {:.4}, size {}",
            median(igds.clone()),
            igds.iter().cloned().fold(f64::INFINITY, f64::min),
            igds.iter().cloned().fold(0.0, f64::max),
            median(sps),
            median(sizes)
        ));
    }
    println!("| {} | {} | {} |", p.name(), cells[0], cells[1]);
}

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    println!("| problem | improved IGD median (min–max) | traditional IGD median (min–max) |");
    println!("|---|---|---|");
    for kind in [
        ZdtKind::Zdt1,
        ZdtKind::Zdt2,
        ZdtKind::Zdt3,
        ZdtKind::Zdt4,
        ZdtKind::Zdt6,
    ] {
        let p = Zdt::new(kind);
        study(&p, &p.true_front(1000), seeds);
    }
    let d = Dtlz2::three();
    study(&d, &d.true_front(44), seeds);
}
