//! Robot files: a URDF, a modified-DH robot TOML, or a robot TOML that points at a URDF
//! ([`RobotModel::from_file`]), and MoveIt's `joint_limits.yaml`.

use std::path::Path;

use serde::Deserialize;

use super::model::{JointLimits, RobotModel, TomlLimits};
use super::urdf::{ChainSelection, from_urdf_file};
use crate::error::{Error, Result};

/// A robot TOML that takes its chain from a URDF (format at [`RobotModel::from_file`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlUrdfRobot {
    name: Option<String>,
    urdf: String,
    base_link: Option<String>,
    tip_link: Option<String>,
    gravity: Option<[f64; 3]>,
    joint_limits: Option<String>,
    /// Limits that replace the URDF's and the YAML's, per category.
    limits: Option<TomlLimits>,
}

impl RobotModel {
    /// Reads a robot from a file, by its kind:
    ///
    /// * `*.urdf`: the URDF's chain from its root link to the child of its last moving joint
    ///   (one chain; see [`crate::robot::from_urdf_str`] for what is read), gravity
    ///   `[0, 0, -9.81]` m/s² in the root link's frame;
    /// * a TOML file with `[[links]]`: modified DH ([`RobotModel::from_toml_str`]);
    /// * a TOML file with `urdf`: the chain of a URDF, chosen and completed by the TOML:
    ///
    /// ```toml
    /// name = "Panda"                     # optional (default: the URDF's robot name)
    /// urdf = "urdf/panda/panda.urdf"     # required, relative to this file
    /// base_link = "panda_link0"          # optional (default: the URDF's root link)
    /// tip_link = "panda_hand_tcp"        # optional (default: the last moving joint's child)
    /// gravity = [0.0, 0.0, -9.81]        # optional, in base_link's frame [m/s²]
    /// joint_limits = "joint_limits.yaml" # optional, MoveIt's: max_velocity, max_acceleration
    ///                                    # (and max_jerk) per joint, where has_*_limits is true
    /// [limits]                           # optional; each list one entry per chain joint,
    /// velocity = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]  # replacing the URDF's
    /// acceleration = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]   # and the YAML's
    /// ```
    ///
    /// Limits come from the URDF, then the YAML, then the TOML's `[limits]`, each later one
    /// replacing what it gives; a limit given nowhere is `+inf` (none), and the trajectory
    /// problem asks for the ones it needs. Errors name the file and the key, joint or link.
    ///
    /// ```
    /// use trajswarm::robot::{RobotModel, fk_end};
    ///
    /// let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/robots");
    /// let ur5 = RobotModel::from_file(format!("{dir}/ur5.toml"))?; // a robot TOML naming a URDF
    /// assert_eq!(ur5.dof(), 6);
    /// assert_eq!(ur5.joint_names()[0], "shoulder_pan_joint");
    /// assert_eq!(ur5.limits.acceleration, [5.0; 6]); // from the TOML's [limits]
    /// // at q = 0 the flange is |(a2 + a3, d4 + d6, d1 - d5)| from the base, with UR's
    /// // published DH lengths of the UR5 [m]
    /// let t = fk_end(&ur5, &[0.0; 6]);
    /// let (a2, a3, d1, d4, d5, d6): (f64, f64, f64, f64, f64, f64) = (0.425, 0.39225, 0.089159, 0.10915, 0.09465, 0.0823);
    /// let reach = ((a2 + a3) * (a2 + a3) + (d4 + d6) * (d4 + d6) + (d1 - d5) * (d1 - d5)).sqrt();
    /// let p = t.fixed_view::<3, 1>(0, 3);
    /// assert!((p.norm() - reach).abs() < 1e-9, "{} vs {reach}", p.norm());
    /// // the bare URDF reads too; a file that is not there is an error naming it
    /// let bare = RobotModel::from_file(format!("{dir}/urdf/ur5/ur5_robot.urdf"))?;
    /// assert_eq!(bare.dof(), 6);
    /// let err = RobotModel::from_file("no/such/robot.toml").unwrap_err().to_string();
    /// assert!(err.contains("no/such/robot.toml"), "{err}");
    /// # Ok::<(), trajswarm::Error>(())
    /// ```
    pub fn from_file(path: impl AsRef<Path>) -> Result<RobotModel> {
        let path = path.as_ref();
        let is_urdf = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
        if is_urdf {
            return from_urdf_file(path, &ChainSelection::default());
        }
        let text = read(path, "robot file")?;
        let origin = path.display().to_string();
        let table: toml::Table = toml::from_str(&text).map_err(|e| parse(&origin, e))?;
        if !table.contains_key("urdf") {
            return Self::from_toml_str(&text, &origin);
        }
        let raw: TomlUrdfRobot = toml::from_str(&text).map_err(|e| parse(&origin, e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let select = ChainSelection {
            base_link: raw.base_link,
            tip_link: raw.tip_link,
        };
        let mut model = from_urdf_file(&dir.join(&raw.urdf), &select)?;
        if let Some(name) = raw.name {
            model.name = name;
        }
        if let Some(g) = raw.gravity {
            model.gravity = g;
        }
        if let Some(yaml) = &raw.joint_limits {
            let yaml_path = dir.join(yaml);
            let text = read(&yaml_path, "joint_limits.yaml")?;
            apply_moveit_limits(&mut model, &text)
                .map_err(|message| parse(&yaml_path.display().to_string(), message))?;
        }
        let over = raw.limits.unwrap_or_default();
        let n = model.dof();
        model.limits = over.apply(model.limits, n).map_err(|e| parse(&origin, e))?;
        model.validate().map_err(|e| parse(&origin, e))?;
        Ok(model)
    }
}

fn read(path: &Path, what: &'static str) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Read {
        what,
        path: path.to_path_buf(),
        source,
    })
}

/// An error of the file `origin` (an [`Error::Invalid`] as `invalid <field>: <reason>`).
fn parse(origin: &str, message: impl std::fmt::Display) -> Error {
    Error::Parse {
        path: origin.into(),
        message: message.to_string(),
    }
}

/// A number of a YAML value (integers too).
fn number(v: &yaml_rust2::Yaml) -> Option<f64> {
    v.as_f64().or_else(|| v.as_i64().map(|i| i as f64))
}

/// Replaces the model's velocity, acceleration and jerk limits by those of a MoveIt
/// `joint_limits.yaml` (`joint_limits: <joint>: {has_velocity_limits, max_velocity,
/// has_acceleration_limits, max_acceleration, has_jerk_limits, max_jerk}`) for the joints it
/// names that are on the chain; other joints are left alone.
fn apply_moveit_limits(model: &mut RobotModel, text: &str) -> std::result::Result<(), String> {
    let docs = yaml_rust2::YamlLoader::load_from_str(text).map_err(|e| format!("not YAML: {e}"))?;
    let root = docs
        .first()
        .map(|d| &d["joint_limits"])
        .filter(|j| j.as_hash().is_some())
        .ok_or("no `joint_limits` table")?;
    let names: Vec<String> = model.links.iter().map(|l| l.joint_name.clone()).collect();
    let JointLimits {
        velocity,
        acceleration,
        jerk,
        ..
    } = &mut model.limits;
    for (i, name) in names.iter().enumerate() {
        let joint = &root[name.as_str()];
        if joint.is_badvalue() {
            continue;
        }
        for (kind, slot) in [
            ("velocity", &mut velocity[i]),
            ("acceleration", &mut acceleration[i]),
            ("jerk", &mut jerk[i]),
        ] {
            if joint[format!("has_{kind}_limits").as_str()].as_bool() != Some(true) {
                continue;
            }
            let key = format!("max_{kind}");
            let v = number(&joint[key.as_str()])
                .ok_or_else(|| format!("joint_limits.{name}.{key}: missing or not a number"))?;
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("joint_limits.{name}.{key}: must be > 0, got {v}"));
            }
            *slot = v;
        }
    }
    Ok(())
}
