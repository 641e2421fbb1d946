//! The robot: a serial chain of revolute joints in modified DH (Craig), its kinematics,
//! inverse kinematics and rigid-body dynamics.

mod model;

pub use model::{JointLimits, Link, RobotModel};
