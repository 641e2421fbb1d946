//! Plans a URDF robot's scenario through the library alone, with no command line or picture
//! types (this example builds with `--no-default-features`): the UR5 pick-and-place swing of
//! `scenarios/ur5.toml`, whose robot file names the UR5's URDF. It plans on the CPU within a
//! small budget, turns the run into a [`Front`] (the value `front.json` holds), chooses the knee
//! and samples it at 100 Hz with joint torques.
//!
//! Checked (the example fails otherwise): every reported member is feasible and within the
//! bounds; the knee's trajectory starts and ends at the first and last via points, at rest,
//! lasts its S1, and its sampled velocities and torques stay within the UR5's limits.
//!
//! Run: `cargo run --release --example 07_library_plan`

use std::path::Path;

use trajswarm::Front;
use trajswarm::eval::{Capped, CpuEvaluator, Evaluator};
use trajswarm::pareto::decision::Method;
use trajswarm::planner::plan;
use trajswarm::report::export::sample_at_rate;
use trajswarm::scenario::Scenario;

fn main() -> trajswarm::Result<()> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/ur5.toml");
    let scenario = Scenario::load(Some(&path))?;
    let problem = scenario.problem()?;
    // the scenario's own settings, on a budget of 6,000 evaluations (a second or two)
    let mut config = scenario.optimizer.clone();
    config.budget = Some(6_000);
    config.swarm.population = 60;
    config.swarm.archive = 20;
    config.swarm.hv_reference = Some(problem.default_hv_reference()?);
    let mut evaluator = Capped::new(CpuEvaluator::new(&problem), scenario.caps.clone())?;
    let mut planned = plan(&config, &mut evaluator, |_| {})?;
    let front = Front::of_trajectory(&config, &mut planned, &problem, &scenario.caps)?;
    println!(
        "{} ({}): {} evaluations on {}, {} of {} members feasible, hypervolume {:.4}",
        scenario.name,
        scenario.robot.name,
        front.evaluations,
        evaluator.backend(),
        front.feasible_count,
        front.front_size,
        front.hypervolume.unwrap_or(f64::NAN)
    );
    assert!(front.front_size > 0 && front.feasible_count == front.front_size);
    let (lo, hi) = (evaluator.lower_bounds(), evaluator.upper_bounds());
    for entry in &front.front {
        let dt = entry
            .dt
            .as_ref()
            .expect("a trajectory entry has its intervals");
        assert!(
            dt.iter()
                .zip(lo.iter().zip(hi))
                .all(|(d, (l, h))| l <= d && d <= h)
        );
    }

    let choice = front.select(&Method::Knee)?;
    let knee = &front.front[choice.index];
    let times = knee.via_times()?;
    println!(
        "knee (member {}): S1 {:.3} s, S2 {:.4} rad/s², S3 {:.4} rad/s³, via times {:.3?} s",
        choice.index, knee.objectives[0], knee.objectives[1], knee.objectives[2], times
    );
    let samples = sample_at_rate(&problem, &times, 100.0)?;
    let n = samples.dof;
    let last = samples.len() - 1;
    println!(
        "sampled at 100 Hz: {} samples of {} joints over {:.3} s",
        samples.len(),
        n,
        samples.duration()
    );
    assert!((samples.duration() - knee.objectives[0]).abs() < 1e-9);
    let (first_via, last_via) = (&scenario.via[0], &scenario.via[scenario.via.len() - 1]);
    for j in 0..n {
        assert!(
            (samples.q[j] - first_via[j]).abs() < 1e-9,
            "starts at via 0"
        );
        assert!(
            (samples.q[last * n + j] - last_via[j]).abs() < 1e-9,
            "ends at the last via"
        );
        assert!(samples.qd[j].abs() < 1e-9 && samples.qd[last * n + j].abs() < 1e-9);
    }
    let limits = &scenario.robot.limits;
    let worst = |values: &[f64], limit: &[f64]| -> f64 {
        values
            .chunks(n)
            .flat_map(|row| row.iter().zip(limit).map(|(v, l)| v.abs() / l))
            .fold(0.0, f64::max)
    };
    let (velocity, torque) = (
        worst(&samples.qd, &limits.velocity),
        worst(&samples.tau, &limits.torque),
    );
    println!("largest sampled share of a limit: velocity {velocity:.3}, torque {torque:.3}");
    // the planner checks the limits continuously (torque to its stated tolerance, 1e-3)
    assert!(velocity <= 1.0 + 1e-9 && torque <= 1.0 + 1e-3);
    Ok(())
}
