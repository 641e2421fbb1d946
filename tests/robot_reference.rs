//! The robot module against the independent reference values in `tests/data/oracle_public.json`
//! (numpy, roboticstoolbox-python and pinocchio agree on them to 3e-16 / 3e-14 N·m).

use serde_json::Value;
use trajswarm::robot::{
    FkWorkspace, RneWorkspace, RobotModel, fk_end, fk_frames, gravity_torque, rne,
};

fn oracle() -> Value {
    serde_json::from_str(include_str!("data/oracle_public.json")).expect("oracle JSON parses")
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(vec_of).collect()
}

#[test]
fn fk_matches_oracle_to_1e12() {
    let model = RobotModel::puma560();
    let mut ws = FkWorkspace::new(&model);
    let o = oracle();
    let cases = o["fk"].as_array().unwrap();
    assert!(cases.len() >= 10);
    for case in cases {
        let q = vec_of(&case["q"]);
        let want = mat_of(&case["T"]);
        let t = fk_end(&model, &q);
        let frames = fk_frames(&model, &q, &mut ws);
        assert_eq!(frames.len(), 6);
        for r in 0..4 {
            for c in 0..4 {
                assert!(
                    (t[(r, c)] - want[r][c]).abs() <= 1e-12,
                    "q={q:?} T[{r}][{c}] = {} want {}",
                    t[(r, c)],
                    want[r][c]
                );
                assert_eq!(frames[5][(r, c)], t[(r, c)]);
            }
        }
    }
}

#[test]
fn rne_matches_oracle_to_1e10() {
    let mut model = RobotModel::puma560();
    let mut ws = RneWorkspace::new(&model);
    let o = oracle();
    let cases = o["rne"].as_array().unwrap();
    assert!(cases.len() >= 10);
    let mut tau = [0.0; 6];
    for case in cases {
        let (q, qd, qdd) = (
            vec_of(&case["q"]),
            vec_of(&case["qd"]),
            vec_of(&case["qdd"]),
        );
        rne(&model, &mut ws, &q, &qd, &qdd, &mut tau);
        for (j, w) in vec_of(&case["tau"]).iter().enumerate() {
            assert!(
                (tau[j] - w).abs() <= 1e-10,
                "tau[{j}] = {} want {w}",
                tau[j]
            );
        }
        gravity_torque(&model, &mut ws, &q, &mut tau);
        for (j, w) in vec_of(&case["tau_gravity"]).iter().enumerate() {
            assert!((tau[j] - w).abs() <= 1e-10, "g[{j}] = {} want {w}", tau[j]);
        }
    }
    // With the motor armature switched on, the torques gain G² Jm qdd.
    model.include_motor_inertia = true;
    let mut ws = RneWorkspace::new(&model);
    for case in cases {
        let (q, qd, qdd) = (
            vec_of(&case["q"]),
            vec_of(&case["qd"]),
            vec_of(&case["qdd"]),
        );
        rne(&model, &mut ws, &q, &qd, &qdd, &mut tau);
        for (j, w) in vec_of(&case["tau_armature"]).iter().enumerate() {
            assert!(
                (tau[j] - w).abs() <= 1e-10,
                "tau_arm[{j}] = {} want {w}",
                tau[j]
            );
        }
    }
}
