//! The robot: a serial chain of revolute joints in modified DH (Craig), its kinematics,
//! inverse kinematics and rigid-body dynamics.

mod dynamics;
mod ik;
mod kinematics;
mod model;
mod trig;
mod vec3;

pub(crate) use dynamics::LinkConst;
pub use dynamics::{RneWorkspace, gravity_torque, mass_matrix, rne};
pub use ik::{IkSolution, ik_all, ik_closest, wrap_angle};
pub use kinematics::{FkWorkspace, fk_end, fk_frames};
pub use model::{JointLimits, Link, RobotModel};
