//! Inverse kinematics of a pose (Pieper closed form, paper eq. 4-23 with the eq. 12 erratum
//! corrected): the end pose of via point 3 of Table 3 has 8 solutions; each maps back to the
//! same pose by FK, and one of them is the via point itself; a pose out of reach has none, and
//! the solution closest to q = 0 is the via point. The example fails if any of this is not so.
//!
//! Run: `cargo run --release --example 02_inverse_kinematics`

use trajswarm::robot::{RobotModel, fk_end, ik_all, ik_closest, wrap_angle};

fn main() -> trajswarm::Result<()> {
    let robot = RobotModel::puma560();
    let q = [0.0383, -0.1212, 0.0608, 0.4289, -0.4005, 0.6502];
    let t = fk_end(&robot, &q);
    println!(
        "pose of via point 3: position ({:.4}, {:.4}, {:.4}) m",
        t[(0, 3)],
        t[(1, 3)],
        t[(2, 3)]
    );
    let solutions = ik_all(&robot, &t)?;
    println!("{} IK solutions (angles in rad):", solutions.len());
    assert_eq!(solutions.len(), 8, "IK solutions");
    let mut via_found = 0;
    for (k, s) in solutions.iter().enumerate() {
        let err = (fk_end(&robot, &s.q) - t).norm();
        let same =
            s.q.iter()
                .zip(&q)
                .all(|(a, b)| wrap_angle(a - b).abs() < 1e-9);
        assert!(
            err < 1e-12,
            "solution {k}: FK(q) misses the pose by {err:e}"
        );
        via_found += usize::from(same);
        let angles: Vec<String> = s.q.iter().map(|v| format!("{v:+.4}")).collect();
        println!(
            "  {k}: [{}]  |FK(q) - T| = {err:.1e}  within limits: {}{}",
            angles.join(", "),
            s.within_limits,
            if same { "  <- the via point" } else { "" }
        );
    }
    assert_eq!(via_found, 1, "the via point is one of the solutions");
    let near = ik_closest(&robot, &t, &[0.0; 6])?;
    if let Some(s) = near {
        let back =
            s.q.iter()
                .zip(&q)
                .all(|(a, b)| wrap_angle(a - b).abs() < 1e-9);
        assert!(back, "the closest solution to q = 0 is the via point");
        println!(
            "closest to q = 0: {:?}",
            s.q.iter()
                .map(|v| (v * 1e4).round() / 1e4)
                .collect::<Vec<_>>()
        );
    }
    let far = nalgebra::Matrix4::new_translation(&nalgebra::Vector3::new(2.0, 0.0, 0.0));
    let unreachable = ik_all(&robot, &far)?.len();
    println!("a pose 2 m away: {unreachable} solutions (unreachable)");
    assert_eq!(unreachable, 0, "a pose 2 m away");
    Ok(())
}
