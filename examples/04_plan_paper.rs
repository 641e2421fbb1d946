//! Plans the paper scenario with the improved MOPSO on a small budget (60 particles, 40
//! iterations: a few seconds) and chooses the knee of the front.
//!
//! Checked (the example fails otherwise): every archive member is feasible; the fastest one is close to the fastest feasible
//! trajectory, T ≈ 3.75 s (the reference finds 3.7513 s, limited by the joint-3 acceleration;
//! within 1 % here); the hypervolume of the archive grows from the initial swarm's (it may dip when the full
//! archive drops members). The full paper budget (200 × 200) is `trajswarm plan`.
//!
//! Run: `cargo run --release --example 04_plan_paper`

use trajswarm::mopso::Mopso;
use trajswarm::pareto::decision::{Method, select};
use trajswarm::scenario::Scenario;

fn main() -> trajswarm::Result<()> {
    let scenario = Scenario::paper();
    let problem = scenario.problem()?;
    let mut config = scenario.optimizer.swarm.clone();
    config.population = 60;
    config.iterations = 40;
    let start = std::time::Instant::now();
    let run = Mopso::new(config)?.run_problem(&problem)?;
    println!(
        "{} evaluations in {:.2} s ({}); {} solutions on the front, {} feasible",
        run.evaluations,
        start.elapsed().as_secs_f64(),
        run.backend,
        run.front.len(),
        run.front.iter().filter(|s| s.feasible()).count()
    );
    assert!(
        run.front.iter().all(|s| s.feasible()),
        "every archive member is feasible"
    );
    let hv: Vec<f64> = run.history.iter().filter_map(|h| h.hypervolume).collect();
    println!(
        "hypervolume: {:.4} at the start, {:.4} at the end",
        hv.first().copied().unwrap_or(f64::NAN),
        hv.last().copied().unwrap_or(f64::NAN)
    );
    assert!(hv.last() > hv.first(), "the hypervolume grew");
    let objectives: Vec<&[f64]> = run.front.iter().map(|s| s.objectives.as_slice()).collect();
    let fastest = &run.front[0];
    println!(
        "fastest: T = {:.4} s, S2 = {:.4}, S3 = {:.4}, dt = {:?}",
        fastest.objectives[0],
        fastest.objectives[1],
        fastest.objectives[2],
        round(&fastest.x)
    );
    let fastest_feasible = 3.7513;
    assert!(
        (fastest.objectives[0] - fastest_feasible).abs() < 0.01 * fastest_feasible,
        "the fastest member is within 1 % of T = {fastest_feasible} s"
    );
    let knee = select(&objectives, &Method::Knee)?;
    let s = &run.front[knee.index];
    println!(
        "knee:    T = {:.4} s, S2 = {:.4}, S3 = {:.4}, dt = {:?}",
        s.objectives[0],
        s.objectives[1],
        s.objectives[2],
        round(&s.x)
    );
    Ok(())
}

fn round(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| (x * 1e4).round() / 1e4).collect()
}
