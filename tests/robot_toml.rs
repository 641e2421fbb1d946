//! Robot TOML files: the shipped examples load, and bad files give errors that name the field.

use trajswarm::robot::{RneWorkspace, RobotModel, fk_end, ik_all, rne};

const PUMA: &str = include_str!("../examples/robots/puma560.toml");

#[test]
fn puma_example_equals_the_preset() {
    let file = RobotModel::from_toml_file("examples/robots/puma560.toml").unwrap();
    assert_eq!(file, RobotModel::puma560());
    RobotModel::puma560().validate().unwrap();
}

#[test]
fn arm3_example_has_fk_rne_and_numerical_ik() {
    let arm = RobotModel::from_toml_file("examples/robots/arm3.toml").unwrap();
    assert_eq!(arm.dof(), 3);
    // Stretched out horizontally: the elbow is 0.4 m in front of the shoulder, 0.3 m up.
    let t = fk_end(&arm, &[0.0, 0.0, 0.0]);
    assert!((t[(0, 3)] - 0.4).abs() < 1e-15 && (t[(2, 3)] - 0.3).abs() < 1e-15);
    // Static holding torque at the shoulder: both links' weight times their lever arms.
    let mut ws = RneWorkspace::new(&arm);
    let mut tau = [0.0; 3];
    rne(&arm, &mut ws, &[0.0; 3], &[0.0; 3], &[0.0; 3], &mut tau);
    let lever = 9.81 * (3.0 * 0.2 + 1.5 * (0.4 + 0.175));
    assert!((tau[1].abs() - lever).abs() < 1e-12, "{tau:?} vs {lever}");
    assert!((tau[2].abs() - 9.81 * 1.5 * 0.175).abs() < 1e-12);
    assert!(tau[0].abs() < 1e-12);
    // Not of the Pieper type: solved numerically, the one solution of this pose is q = 0.
    let sols = ik_all(&arm, &t).unwrap();
    assert_eq!(sols.len(), 1);
    assert!(sols[0].q.iter().all(|x| x.abs() < 1e-9), "{sols:?}");
}

/// Parses `text` and returns the error message, which must exist.
fn error_of(text: &str) -> String {
    match RobotModel::from_toml_str(text, "bad.toml") {
        Ok(_) => panic!("accepted a bad robot:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// The Puma file with the first occurrence of `from` replaced by `to`.
fn puma_with(from: &str, to: &str) -> String {
    assert!(PUMA.contains(from), "{from}");
    PUMA.replacen(from, to, 1)
}

#[test]
fn bad_robot_files_name_the_field() {
    let cases = [
        // (edit, words the message must contain)
        (
            puma_with("mass = 17.4", "mass = 17.4\nmas = 1.0"),
            vec!["unknown field", "mas"],
        ),
        (
            puma_with("name = \"Puma560-AKB\"", ""),
            vec!["missing field", "name"],
        ),
        (
            puma_with("mass = 17.4\n", ""),
            vec!["missing field", "mass"],
        ),
        (
            puma_with("mass = 17.4", "mass = -17.4"),
            vec!["links[1].mass", ">= 0"],
        ),
        (
            puma_with(
                "torque = [44.94, 44.94, 8.866, 44.94, 0.05, 0.05]",
                "torque = [1.0]",
            ),
            vec!["limits.torque", "expected 6"],
        ),
        (
            puma_with("velocity = [0.876,", "velocity = [0.0,"),
            vec!["limits.velocity[0]", "> 0"],
        ),
        (
            puma_with("d = 0.2435", "d = nan"),
            vec!["links[1].d", "finite"],
        ),
        (
            puma_with("com = [0.068,", "com = [inf,"),
            vec!["links[1].com[0]", "finite"],
        ),
        (
            puma_with(
                "inertia = [0.13, 0.524, 0.539, 0.0, 0.0, 0.0]",
                "inertia = [0.13, 0.524, 0.539, 1.0, 0.0, 0.0]",
            ),
            vec!["links[1].inertia", "semidefinite"],
        ),
        (
            puma_with(
                "inertia = [0.13, 0.524, 0.539, 0.0, 0.0, 0.0]",
                "inertia = [[0.13, 0.01, 0.0], [0.0, 0.524, 0.0], [0.0, 0.0, 0.539]]",
            ),
            vec!["links[1].inertia", "symmetric"],
        ),
        (
            puma_with(
                "inertia = [0.13, 0.524, 0.539, 0.0, 0.0, 0.0]",
                "inertia = [0.13, 0.524]",
            ),
            vec!["links[1].inertia", "Ixx"],
        ),
        (
            puma_with(
                "inertia = [0.0, 0.0, 0.35, 0.0, 0.0, 0.0]",
                "inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
            ),
            vec!["links[0].inertia", "joint axis"],
        ),
        (
            puma_with("gear_ratio = 107.815", "gear_ratio = 0.0"),
            vec!["gear_ratio"],
        ),
        (
            puma_with("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]"),
            vec!["gravity"],
        ),
        // Finite but so large that Newton–Euler gave NaN torques (found by tests/fuzz.rs).
        (
            puma_with("d = 0.4331", "d = -1e308"),
            vec!["links[3].d", "maximum magnitude"],
        ),
        (
            puma_with("mass = 17.4", "mass = 1e200"),
            vec!["links[1].mass", "maximum magnitude"],
        ),
        (
            puma_with("com = [0.068,", "com = [1e7,"),
            vec!["links[1].com[0]", "maximum magnitude"],
        ),
        (
            puma_with("gear_ratio = 107.815", "gear_ratio = 1e150"),
            vec!["links[1].gear_ratio", "maximum magnitude"],
        ),
        (
            puma_with(
                "gravity = [0.0, 0.0, -9.81]",
                "gravity = [0.0, 0.0, -1e308]",
            ),
            vec!["gravity[2]", "maximum magnitude"],
        ),
        ("this is not toml".to_string(), vec!["bad.toml"]),
    ];
    for (text, words) in cases {
        let msg = error_of(&text);
        for w in words {
            assert!(msg.contains(w), "message {msg:?} lacks {w:?}");
        }
        assert!(msg.contains("bad.toml"), "{msg}");
    }
    let err = RobotModel::from_toml_file("no/such/robot.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("no/such/robot.toml"), "{err}");
}

#[test]
fn validate_checks_a_model_built_in_code() {
    let mut m = RobotModel::puma560();
    m.limits.angle_upper.pop();
    assert!(
        m.validate()
            .unwrap_err()
            .to_string()
            .contains("limits.angle")
    );
    let mut m = RobotModel::puma560();
    m.links.clear();
    let err = m.validate().unwrap_err().to_string();
    assert!(err.contains("links"), "{err}");
}

/// The Puma file with its symmetric `angle` line replaced by `lines` (and `extra` after the
/// torque line).
fn puma_limits(lines: &str, extra: &str) -> String {
    let angle = "angle = [3.1, 3.1, 3.1, 3.1, 3.1, 3.1]                   # |q| [rad]";
    let torque = "torque = [44.94, 44.94, 8.866, 44.94, 0.05, 0.05]        # |tau| [N·m]";
    puma_with(angle, lines).replacen(torque, &format!("{torque}\n{extra}"), 1)
}

#[test]
fn asymmetric_angle_and_jerk_limits_parse() {
    let text = puma_limits(
        "angle_lower = [-3.1, -2.0, -1.0, -3.0, -0.5, 0.25]\n\
         angle_upper = [3.1, 1.0, 2.5, -0.5, 0.5, 1.0]",
        "jerk = [50.0, inf, 20.0, 1e3, inf, 7.5]",
    );
    let m = RobotModel::from_toml_str(&text, "asym.toml").unwrap();
    let l = &m.limits;
    assert_eq!(l.angle_lower, [-3.1, -2.0, -1.0, -3.0, -0.5, 0.25]);
    assert_eq!(l.angle_upper, [3.1, 1.0, 2.5, -0.5, 0.5, 1.0]);
    assert_eq!(l.jerk, [50.0, f64::INFINITY, 20.0, 1e3, f64::INFINITY, 7.5]);
    assert_eq!(l.angle_centre(), [0.0, -0.5, 0.75, -1.75, 0.0, 0.625]);
    assert_eq!(l.angle_half_range(), [3.1, 1.5, 1.75, 1.25, 0.5, 0.375]);
    // The symmetric form is [-angle, angle], centre exactly 0, half-range exactly the limit,
    // and no jerk limit.
    let puma = RobotModel::puma560();
    assert_eq!(puma.limits.angle_lower, [-3.1; 6]);
    assert_eq!(puma.limits.jerk, [f64::INFINITY; 6]);
    assert!(puma.limits.angle_centre().iter().all(|c| c.to_bits() == 0));
    assert_eq!(puma.limits.angle_half_range(), puma.limits.angle_upper);
}

#[test]
fn bad_limits_name_the_field_and_joint() {
    let asym = "angle_lower = [-3.1, -3.1, -3.1, -3.1, -3.1, -3.1]\n\
                angle_upper = [3.1, 3.1, 3.1, 3.1, 3.1, 3.1]";
    let cases = [
        // (the angle lines, a line after torque, words the message must contain)
        (
            format!("angle = [3.1, 3.1, 3.1, 3.1, 3.1, 3.1]\n{asym}"),
            "",
            vec!["limits.angle", "not both"],
        ),
        (
            "angle = [3.1, 3.1, 3.1, 3.1, 3.1, 3.1]\nangle_lower = [-1.0, -1.0, -1.0, -1.0, -1.0, -1.0]".into(),
            "",
            vec!["limits.angle", "not both"],
        ),
        (
            "angle_lower = [-1.0, -1.0, -1.0, -1.0, -1.0, -1.0]".into(),
            "",
            vec!["limits.angle_upper", "together"],
        ),
        (
            "angle_upper = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]".into(),
            "",
            vec!["limits.angle_lower", "together"],
        ),
        (
            "angle_lower = [-1.0, -1.0, 0.5, -1.0, -1.0, -1.0]\n\
             angle_upper = [1.0, 1.0, 0.5, 1.0, 1.0, 1.0]"
                .into(),
            "",
            vec!["limits.angle_upper[2]", "above angle_lower[2]"],
        ),
        (
            "angle_lower = [-1.0, -1.0, -1.0, 2.0, -1.0, -1.0]\n\
             angle_upper = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]"
                .into(),
            "",
            vec!["limits.angle_upper[3]", "above angle_lower[3]"],
        ),
        (
            "angle_lower = [-1.0, nan, -1.0, -1.0, -1.0, -1.0]\n\
             angle_upper = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]"
                .into(),
            "",
            vec!["limits.angle_lower[1]", "NaN"],
        ),
        (
            "angle_lower = [-1.0, -1.0, -1.0, -1.0, -1.0]\n\
             angle_upper = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]"
                .into(),
            "",
            vec!["limits.angle_lower", "expected 6"],
        ),
        (
            "angle = [3.1, 3.1, 3.1, 3.1, 0.0, 3.1]".into(),
            "",
            vec!["limits.angle[4]", "> 0"],
        ),
        (
            "angle = [3.1, nan, 3.1, 3.1, 3.1, 3.1]".into(),
            "",
            vec!["limits.angle[1]", "NaN"],
        ),
        ("".into(), "", vec!["limits.angle", "missing"]),
        (
            asym.into(),
            "jerk = [1.0, 1.0, 0.0, 1.0, 1.0, 1.0]",
            vec!["limits.jerk[2]", "> 0"],
        ),
        (
            asym.into(),
            "jerk = [1.0, 1.0, 1.0, 1.0, 1.0, -inf]",
            vec!["limits.jerk[5]", "> 0"],
        ),
        (
            asym.into(),
            "jerk = [nan, 1.0, 1.0, 1.0, 1.0, 1.0]",
            vec!["limits.jerk[0]", "NaN"],
        ),
        (
            asym.into(),
            "jerk = [1.0, 1.0]",
            vec!["limits.jerk", "expected 6"],
        ),
    ];
    for (angle, extra, words) in cases {
        let msg = error_of(&puma_limits(&angle, extra));
        for w in words {
            assert!(msg.contains(w), "message {msg:?} lacks {w:?}");
        }
        assert!(msg.contains("bad.toml"), "{msg}");
    }
}
