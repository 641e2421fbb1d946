//! Forward kinematics, all inverse-kinematics solutions and the Newton–Euler torques of the
//! Puma560 at the paper's first Table 3 via point.
//! Run: `cargo run --release --example 01_robot_kinematics`.

use trajswarm::robot::{RneWorkspace, RobotModel, fk_end, ik_all, rne};

fn main() -> trajswarm::Result<()> {
    let model = RobotModel::puma560();
    let q = [0.5821, -0.3805, -0.8168, 0.6283, -0.939, 0.2531];
    let t = fk_end(&model, &q);
    println!("end frame (wrist centre) at q = {q:?}:{t:.6}");
    let solutions = ik_all(&model, &t)?;
    println!("{} IK solutions (rad):", solutions.len());
    for s in &solutions {
        let back = (fk_end(&model, &s.q) - t).amax();
        println!(
            "  {:>9.5?}  within limits: {:5}  |FK - T| = {back:.1e}",
            s.q, s.within_limits
        );
    }
    let mut ws = RneWorkspace::new(&model);
    let mut tau = [0.0; 6];
    rne(&model, &mut ws, &q, &[0.0; 6], &[0.0; 6], &mut tau);
    println!("holding torques (N·m): {tau:.4?}");
    Ok(())
}
