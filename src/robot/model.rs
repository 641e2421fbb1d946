//! [`RobotModel`]: links (the joint model of [`super::transform`]) with their inertial
//! parameters, joint limits, and the base and tool transforms; read from modified-DH TOML.

use std::path::Path;

use serde::Deserialize;

use super::transform::{JointFrame, Transform, mat_vec, transpose};
use crate::error::{Error, Result};

/// One link `i` of a serial chain of revolute joints: where its joint sits
/// ([`JointFrame`], the one joint model that modified DH and URDF both compile to), and its
/// inertial parameters in its frame {i}.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Name of the joint that moves this link (unique in the model; `joint i` by default).
    pub joint_name: String,
    /// `{i-1} -> {i} = Trans(origin) · RotX(alpha) · RotZ(q_i + theta_offset)`.
    pub frame: JointFrame,
    /// Link mass \[kg\].
    pub mass: f64,
    /// Centre of mass in frame {i} \[m\].
    pub com: [f64; 3],
    /// Inertia about the centre of mass, axes parallel to frame {i}:
    /// `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]` [kg·m²].
    pub inertia: [f64; 6],
    /// Motor rotor inertia, motor side [kg·m²] (0 = none).
    pub motor_inertia: f64,
    /// Gear ratio motor/link (dimensionless; the armature seen by the link is `G² Jm`).
    pub gear_ratio: f64,
}

/// The default name of joint `i` (0-based): `joint i+1`.
pub fn default_joint_name(i: usize) -> String {
    format!("joint {}", i + 1)
}

/// Per-joint limits (paper Table 2, eq. 48): the joint angle within `[angle_lower,
/// angle_upper]`, and `|q̇|`, `|q̈|`, `|q⃛|`, `|τ|` at most their limits.
///
/// The angle constraint is written as `|q_j - centre_j| <= half_range_j`
/// ([`JointLimits::angle_centre`], [`JointLimits::angle_half_range`]); for symmetric limits
/// ([`JointLimits::symmetric`]) the centre is exactly 0 and the half-range exactly the limit,
/// so the constraint is the paper's `|q_j| <= limit_j` bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest joint angle \[rad\].
    pub angle_lower: Vec<f64>,
    /// Highest joint angle \[rad\].
    pub angle_upper: Vec<f64>,
    /// Largest `|q̇|` [rad/s].
    pub velocity: Vec<f64>,
    /// Largest `|q̈|` [rad/s²].
    pub acceleration: Vec<f64>,
    /// Largest `|q⃛|` [rad/s³]; `f64::INFINITY` = unlimited.
    pub jerk: Vec<f64>,
    /// Largest `|τ|` [N·m].
    pub torque: Vec<f64>,
}

impl JointLimits {
    /// Symmetric limits `|q_j| <= angle_j` \[rad\], `|q̇_j| <= velocity_j` [rad/s],
    /// `|q̈_j| <= acceleration_j` [rad/s²], `|τ_j| <= torque_j` [N·m], and no jerk limit.
    pub fn symmetric(
        angle: Vec<f64>,
        velocity: Vec<f64>,
        acceleration: Vec<f64>,
        torque: Vec<f64>,
    ) -> Self {
        JointLimits {
            angle_lower: angle.iter().map(|a| -a).collect(),
            jerk: vec![f64::INFINITY; angle.len()],
            angle_upper: angle,
            velocity,
            acceleration,
            torque,
        }
    }

    /// Centre `(lower + upper) / 2` of each joint's angle range \[rad\] (exactly 0 for
    /// symmetric limits).
    pub fn angle_centre(&self) -> Vec<f64> {
        self.angle_lower
            .iter()
            .zip(&self.angle_upper)
            .map(|(lo, hi)| 0.5 * (lo + hi))
            .collect()
    }

    /// Half-range `(upper - lower) / 2` of each joint's angle range \[rad\] (exactly the limit
    /// for symmetric limits).
    pub fn angle_half_range(&self) -> Vec<f64> {
        self.angle_lower
            .iter()
            .zip(&self.angle_upper)
            .map(|(lo, hi)| 0.5 * (hi - lo))
            .collect()
    }

    /// Whether joint angles `q` \[rad\] (one per joint) lie within `[angle_lower, angle_upper]`.
    pub fn angles_within(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(self.angle_lower.iter().zip(&self.angle_upper))
            .all(|(q, (lo, hi))| lo <= q && q <= hi)
    }

    /// Checks the limits of an `n`-joint robot; the error ([`Error::Invalid`]) names the field
    /// and joint, `limits.<field>[j]`: every list has `n` entries and no NaN;
    /// `angle_lower < angle_upper`; velocity, acceleration, jerk and torque limits are positive.
    /// A limit may be infinite: not given (a URDF without one, and the jerk by default; the
    /// trajectory problem asks for the finite ones it needs, [`JointLimits::require_finite`]).
    pub fn validate(&self, n: usize) -> Result<()> {
        for (name, v) in self.lists() {
            if v.len() != n {
                return Err(Error::invalid(
                    name,
                    format!("expected {n} entries (one per link), got {}", v.len()),
                ));
            }
            no_nan(name, v)?;
            if name.starts_with("limits.angle") {
                continue;
            }
            if let Some(i) = v.iter().position(|x| *x <= 0.0) {
                return Err(Error::invalid(
                    format!("{name}[{i}]"),
                    format!("must be > 0, got {}", v[i]),
                ));
            }
        }
        let range = self.angle_lower.iter().zip(&self.angle_upper);
        if let Some((i, (lo, hi))) = range.enumerate().find(|(_, (lo, hi))| lo >= hi) {
            return Err(Error::invalid(
                format!("limits.angle_upper[{i}]"),
                format!("must be above angle_lower[{i}] = {lo}, got {hi}"),
            ));
        }
        Ok(())
    }

    /// After [`JointLimits::validate`]: the limits a trajectory problem needs are finite (the
    /// angle range, velocity, acceleration and torque; the jerk may be unlimited). The error
    /// names the field and joint.
    pub fn require_finite(&self) -> Result<()> {
        for (name, v) in self.lists() {
            if name == "limits.jerk" {
                continue;
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::invalid(
                    format!("{name}[{i}]"),
                    format!(
                        "not finite ({}): a trajectory needs this limit; give it in the \
                         scenario's or the robot file's [limits] (or a joint_limits.yaml)",
                        v[i]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The lists with their field names, in constraint order (the angle range first).
    fn lists(&self) -> [(&'static str, &Vec<f64>); 6] {
        [
            ("limits.angle_lower", &self.angle_lower),
            ("limits.angle_upper", &self.angle_upper),
            ("limits.velocity", &self.velocity),
            ("limits.acceleration", &self.acceleration),
            ("limits.jerk", &self.jerk),
            ("limits.torque", &self.torque),
        ]
    }
}

/// The angle, jerk and other limit lists of a TOML `[limits]` table (robot file or scenario
/// override), each optional: `angle` (symmetric, `|q| <= angle`) or `angle_lower` and
/// `angle_upper` together, never both forms.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TomlLimits {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) angle: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) angle_lower: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) angle_upper: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) velocity: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) acceleration: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) jerk: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) torque: Option<Vec<f64>>,
}

impl TomlLimits {
    /// `base` with every list given here replacing its own (a symmetric `angle = a` sets
    /// `[-a, a]`, and must be positive), for `n` joints. Not validated otherwise:
    /// [`JointLimits::validate`] follows. The error names the key: a list without `n` entries,
    /// both angle forms given, only one of `angle_lower` and `angle_upper`, or a symmetric
    /// angle that is NaN or not positive.
    pub(crate) fn apply(self, mut base: JointLimits, n: usize) -> Result<JointLimits> {
        let lists = [
            ("angle", &self.angle),
            ("angle_lower", &self.angle_lower),
            ("angle_upper", &self.angle_upper),
            ("velocity", &self.velocity),
            ("acceleration", &self.acceleration),
            ("jerk", &self.jerk),
            ("torque", &self.torque),
        ];
        for (key, v) in lists {
            if let Some(v) = v.as_ref().filter(|v| v.len() != n) {
                return Err(Error::invalid(
                    format!("limits.{key}"),
                    format!("expected {n} entries (one per joint), got {}", v.len()),
                ));
            }
        }
        match (self.angle, self.angle_lower, self.angle_upper) {
            (None, None, None) => {}
            (Some(a), None, None) => {
                no_nan("limits.angle", &a)?;
                if let Some(i) = a.iter().position(|x| *x <= 0.0) {
                    return Err(Error::invalid(
                        format!("limits.angle[{i}]"),
                        format!("must be > 0, got {}", a[i]),
                    ));
                }
                base.angle_lower = a.iter().map(|x| -x).collect();
                base.angle_upper = a;
            }
            (None, Some(lo), Some(hi)) => {
                base.angle_lower = lo;
                base.angle_upper = hi;
            }
            (Some(_), _, _) => {
                return Err(Error::invalid(
                    "limits.angle",
                    "give either `angle` (symmetric) or `angle_lower` and `angle_upper`, not both",
                ));
            }
            (None, lo, _) => {
                let missing = if lo.is_some() {
                    "angle_upper"
                } else {
                    "angle_lower"
                };
                return Err(Error::invalid(
                    format!("limits.{missing}"),
                    "`angle_lower` and `angle_upper` go together",
                ));
            }
        }
        for (over, slot) in [
            (self.velocity, &mut base.velocity),
            (self.acceleration, &mut base.acceleration),
            (self.jerk, &mut base.jerk),
            (self.torque, &mut base.torque),
        ] {
            if let Some(v) = over {
                *slot = v;
            }
        }
        Ok(base)
    }

    /// The limits of a robot file of `n` links: `velocity`, `acceleration`, `torque` and one
    /// angle form are required, `jerk` is optional (default: unlimited). Not validated.
    fn robot_limits(self, n: usize) -> Result<JointLimits> {
        let required = [
            (
                "angle",
                self.angle.is_some() || self.angle_lower.is_some() || self.angle_upper.is_some(),
            ),
            ("velocity", self.velocity.is_some()),
            ("acceleration", self.acceleration.is_some()),
            ("torque", self.torque.is_some()),
        ];
        if let Some((key, _)) = required.iter().find(|(_, given)| !given) {
            return Err(Error::invalid(
                format!("limits.{key}"),
                "missing (a robot file gives angle, velocity, acceleration and torque limits)",
            ));
        }
        let unlimited = JointLimits {
            angle_lower: Vec::new(),
            angle_upper: Vec::new(),
            velocity: Vec::new(),
            acceleration: Vec::new(),
            jerk: vec![f64::INFINITY; n],
            torque: Vec::new(),
        };
        self.apply(unlimited, n)
    }

    /// The TOML form of `limits`: `angle` where the range is symmetric (`lower = -upper`),
    /// else `angle_lower` and `angle_upper`; `jerk` only where some joint has a jerk limit.
    pub(crate) fn from_limits(limits: &JointLimits) -> Self {
        let symmetric = limits
            .angle_lower
            .iter()
            .zip(&limits.angle_upper)
            .all(|(lo, hi)| *lo == -*hi);
        let (angle, angle_lower, angle_upper) = if symmetric {
            (Some(limits.angle_upper.clone()), None, None)
        } else {
            (
                None,
                Some(limits.angle_lower.clone()),
                Some(limits.angle_upper.clone()),
            )
        };
        TomlLimits {
            angle,
            angle_lower,
            angle_upper,
            velocity: Some(limits.velocity.clone()),
            acceleration: Some(limits.acceleration.clone()),
            jerk: limits
                .jerk
                .iter()
                .any(|j| j.is_finite())
                .then(|| limits.jerk.clone()),
            torque: Some(limits.torque.clone()),
        }
    }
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
    /// Frame {0} of the chain in the robot's base frame, the frame of `gravity` and of every
    /// pose (identity for modified DH; from a URDF, the fixed joints before the first moving
    /// one and the turn the joint model's reduction moves there).
    pub base: Transform,
    /// The tool (end) frame in frame {n} (identity for modified DH; from a URDF, the tip link).
    pub tool: Transform,
}

impl RobotModel {
    /// Number of joints `n`.
    pub fn dof(&self) -> usize {
        self.links.len()
    }

    /// The joint names, base to tip.
    pub fn joint_names(&self) -> Vec<&str> {
        self.links.iter().map(|l| l.joint_name.as_str()).collect()
    }

    /// Gravity in frame {0} of the chain [m/s²] (the frame the Newton–Euler recursion starts
    /// in): `baseᵀ · gravity`.
    pub fn gravity_in_chain_base(&self) -> [f64; 3] {
        mat_vec(&transpose(&self.base.rotation), self.gravity)
    }

    /// Reads a robot from TOML text; `origin` names the text in messages (a file name).
    ///
    /// # Format
    ///
    /// ```toml
    /// name = "Puma560-AKB"              # required, non-empty
    /// gravity = [0.0, 0.0, -9.81]       # required, base frame [m/s²]
    /// include_motor_inertia = false     # optional (default false: rigid body)
    ///
    /// [limits]                          # required; each list has one entry per joint
    /// angle = [3.1, 3.1, 3.1, 3.1, 3.1, 3.1]                    # |q| [rad], > 0; or instead
    /// # angle_lower = [-3.1, …]  angle_upper = [3.1, …]         # lower <= q <= upper [rad]
    /// velocity = [0.876, 0.876, 1.598, 0.876, 0.926, 0.926]     # |qd| [rad/s], > 0
    /// acceleration = [0.725, 0.725, 2.378, 0.725, 1.45, 1.45]   # |qdd| [rad/s²], > 0
    /// # jerk = [50.0, inf, …]           # optional, |qddd| [rad/s³], > 0 (default inf: none)
    /// torque = [44.94, 44.94, 8.866, 44.94, 0.05, 0.05]         # |tau| [N·m], > 0
    ///
    /// [[links]]                         # one table per joint, base to tip (at least one)
    /// joint_name = "waist"              # optional, unique (default "joint i")
    /// alpha_prev = 0.0                  # alpha_{i-1} [rad]      (modified DH, Craig)
    /// a_prev = 0.0                      # a_{i-1} [m]
    /// d = 0.0                           # d_i [m]
    /// theta_offset = 0.0                # optional, theta_i = q_i + theta_offset [rad] (default 0)
    /// mass = 0.0                        # [kg], >= 0
    /// com = [0.0, 0.0, 0.0]             # centre of mass in frame {i} [m]
    /// inertia = [0.0, 0.0, 0.35, 0.0, 0.0, 0.0]  # about the COM, axes of {i} [kg·m²]:
    ///                                   # [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] or a 3×3 matrix (rows)
    /// motor_inertia = 291e-6            # optional, rotor inertia Jm, motor side [kg·m²] (default 0)
    /// gear_ratio = -62.6111             # optional, G (motor/link) (default 1)
    /// ```
    ///
    /// Rules (checked by [`RobotModel::validate`]; every error names the field, e.g.
    /// `links[2].mass`): unknown keys and missing required keys are errors; every number is
    /// finite, except limits, which may be infinite (none: the jerk's default; a trajectory
    /// problem needs finite angle, velocity, acceleration and torque limits, and says so)
    /// and never NaN; the limit lists have one entry per link, the
    /// angle limits are given either as `angle` (symmetric, `[-angle, angle]`) or as
    /// `angle_lower` and `angle_upper` (with `lower < upper`), never both, and the other limits
    /// are positive ([`JointLimits::validate`]); `mass >= 0`,
    /// `motor_inertia >= 0`, `gear_ratio != 0`; lengths, gravity, masses, inertias and gear
    /// ratios are at most the maxima of [`crate::maxima`] in magnitude (`1e6` m, `1e6` m/s²,
    /// `1e9` kg, `1e12` kg·m², `1e6`), so that kinematics and dynamics stay finite; the inertia matrix is symmetric (a 3×3 matrix
    /// form must be) and positive semidefinite (eigenvalues `>= -1e-12·max|I|`), and the inertia
    /// of the link about its joint axis, `Izz + m·(cx² + cy²)`, is positive. (Semidefinite, not
    /// definite, on purpose: the Puma560's link 1 is known only by `Izz = 0.35` about its axis,
    /// with `Ixx = Iyy = 0` and no mass.) `examples/robots/puma560.toml` is a complete example.
    ///
    /// # Errors
    /// [`Error::Parse`] with `origin` as the path: TOML syntax, unknown or missing keys, wrong
    /// types or lengths of fixed-size arrays, and any rule above (`invalid <field>: <reason>`).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<RobotModel> {
        let raw: TomlRobot = toml::from_str(text).map_err(|e| Error::Parse {
            path: origin.into(),
            message: e.to_string(),
        })?;
        let n = raw.links.len();
        let links = raw
            .links
            .into_iter()
            .enumerate()
            .map(|(i, l)| {
                finite(&format!("links[{i}].alpha_prev"), &[l.alpha_prev])?;
                finite(&format!("links[{i}].a_prev"), &[l.a_prev])?;
                finite(&format!("links[{i}].d"), &[l.d])?;
                finite(&format!("links[{i}].theta_offset"), &[l.theta_offset])?;
                for (name, v) in [("a_prev", l.a_prev), ("d", l.d)] {
                    crate::maxima::check_magnitude(
                        &format!("links[{i}].{name}"),
                        &[v],
                        crate::maxima::MAX_ROBOT_LENGTH,
                    )?;
                }
                Ok(Link {
                    joint_name: l.joint_name.unwrap_or_else(|| default_joint_name(i)),
                    frame: JointFrame::mdh(l.alpha_prev, l.a_prev, l.d, l.theta_offset),
                    mass: l.mass,
                    com: l.com,
                    inertia: l.inertia.six(&format!("links[{i}].inertia"))?,
                    motor_inertia: l.motor_inertia,
                    gear_ratio: l.gear_ratio,
                })
            })
            .collect::<Result<Vec<_>>>();
        let model = raw.limits.robot_limits(n).and_then(|limits| {
            links.map(|links| RobotModel {
                name: raw.name,
                links,
                gravity: raw.gravity,
                limits,
                include_motor_inertia: raw.include_motor_inertia,
                base: Transform::IDENTITY,
                tool: Transform::IDENTITY,
            })
        });
        model
            .and_then(|m| m.validate().map(|()| m))
            .map_err(|e| match e {
                Error::Invalid { field, reason } => Error::Parse {
                    path: origin.into(),
                    message: format!("invalid {field}: {reason}"),
                },
                other => other,
            })
    }

    /// Reads a robot from a TOML file (format: [`RobotModel::from_toml_str`]).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<RobotModel> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
            what: "robot file",
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Checks the model against the rules listed at [`RobotModel::from_toml_str`]; the error
    /// ([`Error::Invalid`]) names the first offending field.
    pub fn validate(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(Error::invalid("name", "must not be empty"));
        }
        let n = self.dof();
        if n == 0 {
            return Err(Error::invalid("links", "at least one link is needed"));
        }
        crate::maxima::check_max("links", n, crate::maxima::MAX_JOINTS)?;
        use crate::maxima::{
            MAX_GEAR_RATIO, MAX_ROBOT_GRAVITY, MAX_ROBOT_INERTIA, MAX_ROBOT_LENGTH, MAX_ROBOT_MASS,
            check_magnitude,
        };
        finite("gravity", &self.gravity)?;
        check_magnitude("gravity", &self.gravity, MAX_ROBOT_GRAVITY)?;
        for (name, t) in [("base", &self.base), ("tool", &self.tool)] {
            finite(name, t.rotation.as_flattened())?;
            finite(name, &t.translation)?;
            check_magnitude(name, &t.translation, MAX_ROBOT_LENGTH)?;
        }
        for (i, l) in self.links.iter().enumerate() {
            let f = |name: &str| format!("links[{i}].{name}");
            if l.joint_name.trim().is_empty() {
                return Err(Error::invalid(f("joint_name"), "must not be empty"));
            }
            if let Some(k) = self.links[..i]
                .iter()
                .position(|o| o.joint_name == l.joint_name)
            {
                return Err(Error::invalid(
                    f("joint_name"),
                    format!("{:?} is also the name of links[{k}]", l.joint_name),
                ));
            }
            finite(&f("frame.origin"), &l.frame.origin)?;
            finite(&f("frame.alpha"), &[l.frame.alpha])?;
            finite(&f("frame.theta_offset"), &[l.frame.theta_offset])?;
            finite(&f("mass"), &[l.mass])?;
            finite(&f("com"), &l.com)?;
            finite(&f("inertia"), &l.inertia)?;
            finite(&f("motor_inertia"), &[l.motor_inertia])?;
            finite(&f("gear_ratio"), &[l.gear_ratio])?;
            check_magnitude(&f("frame.origin"), &l.frame.origin, MAX_ROBOT_LENGTH)?;
            check_magnitude(&f("com"), &l.com, MAX_ROBOT_LENGTH)?;
            check_magnitude(&f("mass"), &[l.mass], MAX_ROBOT_MASS)?;
            check_magnitude(&f("inertia"), &l.inertia, MAX_ROBOT_INERTIA)?;
            check_magnitude(&f("motor_inertia"), &[l.motor_inertia], MAX_ROBOT_INERTIA)?;
            check_magnitude(&f("gear_ratio"), &[l.gear_ratio], MAX_GEAR_RATIO)?;
            if l.mass < 0.0 {
                return Err(Error::invalid(
                    f("mass"),
                    format!("must be >= 0, got {}", l.mass),
                ));
            }
            if l.motor_inertia < 0.0 {
                return Err(Error::invalid(
                    f("motor_inertia"),
                    format!("must be >= 0, got {}", l.motor_inertia),
                ));
            }
            if l.gear_ratio == 0.0 {
                return Err(Error::invalid(f("gear_ratio"), "must not be 0"));
            }
            check_inertia(&f("inertia"), l)?;
        }
        self.limits.validate(n)
    }

    /// The Puma560 of the paper: Table 1 kinematics (modified DH), Armstrong–Khatib–Burdick
    /// dynamics (as in Corke's `mdl_puma560akb.m`), Table 2 limits. Rigid body by default.
    pub fn puma560() -> Self {
        // The data ship inside the crate; parsing them cannot fail (tested).
        parse_akb_json(include_str!("../../data/puma560_akb.json"))
            .expect("embedded Puma560 data are valid")
    }
}

/// `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]` as a symmetric matrix.
fn inertia_matrix(i: &[f64; 6]) -> nalgebra::Matrix3<f64> {
    let [ixx, iyy, izz, ixy, iyz, ixz] = *i;
    nalgebra::Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
}

/// Positive semidefinite, and positive about the joint axis (see `from_toml_str`).
fn check_inertia(field: &str, l: &Link) -> Result<()> {
    let m = inertia_matrix(&l.inertia);
    let eig = m.symmetric_eigenvalues();
    let scale = m.amax();
    if let Some(e) = eig.iter().find(|e| **e < -1e-12 * scale) {
        return Err(Error::invalid(
            field,
            format!("must be positive semidefinite; it has the eigenvalue {e:e} kg·m²"),
        ));
    }
    let axis = l.inertia[2] + l.mass * (l.com[0] * l.com[0] + l.com[1] * l.com[1]);
    if axis <= 0.0 {
        return Err(Error::invalid(
            field,
            "the inertia about the joint axis, Izz + m·(cx² + cy²), must be positive",
        ));
    }
    Ok(())
}

/// Error naming `name[i]` if an entry is NaN.
fn no_nan(name: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| x.is_nan()) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(format!("{name}[{i}]"), "not a number (NaN)")),
    }
}

/// Error naming `name[i]` if an entry is not finite.
fn finite(name: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) if v.len() == 1 => Err(Error::invalid(name, format!("not finite ({})", v[i]))),
        Some(i) => Err(Error::invalid(
            format!("{name}[{i}]"),
            format!("not finite ({})", v[i]),
        )),
    }
}

/// The TOML robot file (see [`RobotModel::from_toml_str`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlRobot {
    name: String,
    gravity: [f64; 3],
    #[serde(default)]
    include_motor_inertia: bool,
    limits: TomlLimits,
    links: Vec<TomlLink>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlLink {
    #[serde(default)]
    joint_name: Option<String>,
    alpha_prev: f64,
    a_prev: f64,
    d: f64,
    #[serde(default)]
    theta_offset: f64,
    mass: f64,
    com: [f64; 3],
    inertia: TomlInertia,
    #[serde(default)]
    motor_inertia: f64,
    #[serde(default = "unit_gear")]
    gear_ratio: f64,
}

fn unit_gear() -> f64 {
    1.0
}

/// The inertia, as six numbers or as a 3×3 matrix (checked for symmetry).
#[derive(Deserialize)]
#[serde(untagged)]
enum TomlInertia {
    Six([f64; 6]),
    Matrix([[f64; 3]; 3]),
    Other(toml::Value),
}

impl TomlInertia {
    fn six(self, field: &str) -> Result<[f64; 6]> {
        match self {
            TomlInertia::Six(v) => Ok(v),
            TomlInertia::Matrix(m) => {
                finite(field, m.as_flattened())?;
                let tol = 1e-12 * m.as_flattened().iter().fold(1.0f64, |a, x| a.max(x.abs()));
                for (r, c) in [(0, 1), (1, 2), (0, 2)] {
                    if (m[r][c] - m[c][r]).abs() > tol {
                        return Err(Error::invalid(
                            field,
                            format!(
                                "must be symmetric: [{r}][{c}] = {} but [{c}][{r}] = {}",
                                m[r][c], m[c][r]
                            ),
                        ));
                    }
                }
                Ok([m[0][0], m[1][1], m[2][2], m[0][1], m[1][2], m[0][2]])
            }
            TomlInertia::Other(v) => Err(Error::invalid(
                field,
                format!(
                    "expected [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] or a 3×3 matrix of numbers, got {v}"
                ),
            )),
        }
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
            joint_name: default_joint_name(i),
            frame: JointFrame::mdh(k.alpha_prev[i], k.a_prev[i], k.d[i], k.theta_offset[i]),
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
        limits: JointLimits::symmetric(
            l.angle_abs,
            l.velocity_abs,
            l.acceleration_abs,
            l.torque_abs,
        ),
        include_motor_inertia: false,
        base: Transform::IDENTITY,
        tool: Transform::IDENTITY,
    })
}
