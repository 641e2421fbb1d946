//! [`RobotModel`]: links in modified DH with their inertial parameters, and joint limits.

use serde::Deserialize;

use crate::error::{Error, Result};

/// One link `i` of a serial chain of revolute joints, modified DH (Craig):
/// `{i-1} -> {i} = RotX(alpha_prev) · TransX(a_prev) · RotZ(q_i + theta_offset) · TransZ(d)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// `alpha_{i-1}` [rad].
    pub alpha_prev: f64,
    /// `a_{i-1}` [m].
    pub a_prev: f64,
    /// `d_i` [m].
    pub d: f64,
    /// Constant added to the joint angle: `theta_i = q_i + theta_offset` [rad].
    pub theta_offset: f64,
    /// Link mass [kg].
    pub mass: f64,
    /// Centre of mass in frame {i} [m].
    pub com: [f64; 3],
    /// Inertia about the centre of mass, axes parallel to frame {i}:
    /// `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]` [kg·m²].
    pub inertia: [f64; 6],
    /// Motor rotor inertia, motor side [kg·m²] (0 = none).
    pub motor_inertia: f64,
    /// Gear ratio motor/link (dimensionless; the armature seen by the link is `G² Jm`).
    pub gear_ratio: f64,
}

/// Symmetric per-joint limits: `|x_i| <= limit_i` (paper Table 2, eq. 48).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Joint angle [rad].
    pub angle: Vec<f64>,
    /// Joint velocity [rad/s].
    pub velocity: Vec<f64>,
    /// Joint acceleration [rad/s²].
    pub acceleration: Vec<f64>,
    /// Joint torque [N·m].
    pub torque: Vec<f64>,
}

/// An immutable robot model: links, gravity and joint limits.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    /// Display name.
    pub name: String,
    /// Links `1..=n`, base to tip.
    pub links: Vec<Link>,
    /// Gravity in the base frame [m/s²], e.g. `[0, 0, -9.81]`.
    pub gravity: [f64; 3],
    /// Per-joint limits (each of length `n`).
    pub limits: JointLimits,
    /// Whether the dynamics add the motor armature `G² Jm qdd` (off: rigid body, the reference).
    pub include_motor_inertia: bool,
}

impl RobotModel {
    /// Number of joints `n`.
    pub fn dof(&self) -> usize {
        self.links.len()
    }

    /// The Puma560 of the paper: Table 1 kinematics (modified DH), Armstrong–Khatib–Burdick
    /// dynamics (as in Corke's `mdl_puma560akb.m`), Table 2 limits. Rigid body by default.
    pub fn puma560() -> Self {
        // The data ship inside the crate; parsing them cannot fail (tested).
        parse_akb_json(include_str!("../../data/puma560_akb.json"))
            .expect("embedded Puma560 data are valid")
    }
}

#[derive(Deserialize)]
struct AkbFile {
    name: String,
    gravity_base: [f64; 3],
    kinematics: AkbKinematics,
    dynamics: AkbDynamics,
    table2_limits: AkbLimits,
}
#[derive(Deserialize)]
struct AkbKinematics {
    alpha_prev: Vec<f64>,
    a_prev: Vec<f64>,
    d: Vec<f64>,
    theta_offset: Vec<f64>,
}
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct AkbDynamics {
    mass: Vec<f64>,
    com: Vec<[f64; 3]>,
    inertia_com: Vec<[f64; 6]>,
    Jm: Vec<f64>,
    G: Vec<f64>,
}
#[derive(Deserialize)]
struct AkbLimits {
    angle_abs: Vec<f64>,
    velocity_abs: Vec<f64>,
    acceleration_abs: Vec<f64>,
    torque_abs: Vec<f64>,
}

fn parse_akb_json(text: &str) -> Result<RobotModel> {
    let f: AkbFile = serde_json::from_str(text).map_err(|e| Error::Parse {
        path: "puma560_akb.json".into(),
        message: e.to_string(),
    })?;
    let k = &f.kinematics;
    let dy = &f.dynamics;
    let links = (0..k.d.len())
        .map(|i| Link {
            alpha_prev: k.alpha_prev[i],
            a_prev: k.a_prev[i],
            d: k.d[i],
            theta_offset: k.theta_offset[i],
            mass: dy.mass[i],
            com: dy.com[i],
            inertia: dy.inertia_com[i],
            motor_inertia: dy.Jm[i],
            gear_ratio: dy.G[i],
        })
        .collect();
    let l = f.table2_limits;
    Ok(RobotModel {
        name: f.name,
        links,
        gravity: f.gravity_base,
        limits: JointLimits {
            angle: l.angle_abs,
            velocity: l.velocity_abs,
            acceleration: l.acceleration_abs,
            torque: l.torque_abs,
        },
        include_motor_inertia: false,
    })
}
