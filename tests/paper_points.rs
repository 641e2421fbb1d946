//! The paper's points B and C (Table 4) are dominated: the reference implementation reaches
//! S3 ≈ 2.770 and ≈ 0.4216 at their T and S2 (`REACHABLE`). A run of the paper's improved
//! MOPSO (Section 4 settings, 200 × 200, archive 100) with B's (C's) T and S2 as objective caps
//! must find a feasible front inside the caps whose best S3 dominates the paper's point and is
//! within 5 % of the reachable one (measured over 10 seeds with `cargo run --release --example
//! capped_study`: +0.5…+3.0 % at B, +0.8…+3.5 % at C; seed 1: +1.1 % and +1.9 %).

use trajswarm::eval::{Capped, CpuEvaluator, ObjectiveCaps};
use trajswarm::mopso::{Mopso, MopsoConfig};
use trajswarm::report::paper::{REACHABLE, TABLE4};
use trajswarm::scenario::Scenario;

fn capped_run(t: f64, s2: f64, seed: u64) -> Vec<trajswarm::mopso::Solution> {
    let scenario = Scenario::paper();
    let problem = scenario.problem().unwrap();
    let caps = ObjectiveCaps::new(vec![Some(t), Some(s2), None], &["S1", "S2", "S3"]).unwrap();
    let mut evaluator = Capped::new(CpuEvaluator::new(&problem), caps.clone()).unwrap();
    let config = MopsoConfig {
        seed,
        ..scenario.optimizer.swarm.clone()
    };
    let result = Mopso::new(config)
        .unwrap()
        .run(&mut evaluator, |_| {})
        .unwrap();
    for s in &result.front {
        assert!(s.feasible(), "{s:?}");
        assert!(caps.admits(&s.objectives), "{:?}", s.objectives);
        // feasible for the robot too, by the problem's own detailed evaluation
        assert!(problem.evaluate_details(&s.x).unwrap().feasible);
    }
    result.front
}

#[test]
fn capped_runs_reach_below_the_papers_b_and_c() {
    for (name, reach) in REACHABLE {
        let paper = TABLE4.iter().find(|(n, _)| *n == name).unwrap().1;
        let front = capped_run(reach[0], reach[1], 1);
        assert_eq!(front.len(), 100);
        let best = front
            .iter()
            .map(|s| s.objectives[2])
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < paper[2],
            "{name}: best S3 {best} vs paper {}",
            paper[2]
        );
        assert!(
            best <= 1.05 * reach[2],
            "{name}: best S3 {best} vs reachable {}",
            reach[2]
        );
    }
}
