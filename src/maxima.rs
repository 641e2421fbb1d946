//! The documented maxima of every size a user sets, in one place. A value above its maximum is
//! an error naming its key before anything is computed; the memory a run needs is checked as
//! well (`trajswarm plan --max-memory`).
//!
//! | size | maximum | key |
//! |---|---|---|
//! | particles | [`MAX_POPULATION`] | `[optimizer] population`, `--population` |
//! | iterations | [`MAX_ITERATIONS`] | `[optimizer] iterations`, `--iterations` |
//! | archive cap | [`MAX_ARCHIVE`] | `[optimizer] archive`, `--archive` |
//! | torque samples per trajectory | [`MAX_TORQUE_SAMPLES`] | `[evaluation] torque_samples` |
//! | via points | [`MAX_VIA_POINTS`] | `[via]`, a line's `via` in `eval` |
//! | joints | [`MAX_JOINTS`] | the robot's `[[links]]` |
//! | time interval \[s\] | [`MIN_DT`] to [`MAX_DT`] | `bounds.dt` |
//! | via point angle \[rad\] | [`MAX_VIA_ANGLE`] in magnitude | `[via]`, a line's `via` |
//! | a robot's lengths \[m\] | [`MAX_ROBOT_LENGTH`] in magnitude | `a_prev`, `d`, `com`, base and tool |
//! | a robot's gravity \[m/s²\] | [`MAX_ROBOT_GRAVITY`] in magnitude | `gravity` |
//! | a link's mass \[kg\] | [`MAX_ROBOT_MASS`] | `mass` |
//! | a link's inertias \[kg·m²\] | [`MAX_ROBOT_INERTIA`] in magnitude | `inertia`, `motor_inertia` |
//! | a joint's gear ratio | [`MAX_GEAR_RATIO`] in magnitude | `gear_ratio` |

use crate::error::{Error, Result};

/// Most particles of a run.
pub const MAX_POPULATION: usize = 100_000_000;
/// Most iterations of a run.
pub const MAX_ITERATIONS: usize = 100_000_000;
/// Largest archive cap.
pub const MAX_ARCHIVE: usize = 1_000_000;
/// Most torque samples per trajectory (the paper's runs use 200).
pub const MAX_TORQUE_SAMPLES: usize = 100_000;
/// Most via points of a trajectory (the GPU backend takes fewer, see `eval::gpu::MAX_VIA`).
pub const MAX_VIA_POINTS: usize = 1_000;
/// Most joints of a robot (the GPU backend takes fewer, see `eval::gpu::MAX_JOINTS`).
pub const MAX_JOINTS: usize = 32;
/// Shortest time interval a scenario may allow \[s\]: below it the spline collocation (whose
/// entries scale with `1/Δt⁵`) loses its precision and then becomes singular.
pub const MIN_DT: f64 = 1e-6;
/// Longest time interval a scenario may allow \[s\] (about 11.6 days).
pub const MAX_DT: f64 = 1e6;

/// Largest magnitude of a via point's joint angle \[rad\] (far beyond any joint's range, and
/// far below where the spline's objectives would overflow float64).
pub const MAX_VIA_ANGLE: f64 = 1e6;

/// Largest magnitude of a robot's lengths \[m\]: link offsets (`a_prev`, `d`, a URDF joint's
/// origin), centres of mass and the base and tool translations. With the other robot maxima
/// below, forward kinematics and Newton–Euler stay finite at any joint angle and at
/// velocities and accelerations of everyday size (a link `d = 1e308`, once accepted, gave NaN
/// torques: `tests/fuzz.rs`).
pub const MAX_ROBOT_LENGTH: f64 = 1e6;
/// Largest magnitude of a robot's gravity vector's entries \[m/s²\].
pub const MAX_ROBOT_GRAVITY: f64 = 1e6;
/// Largest mass of a link \[kg\].
pub const MAX_ROBOT_MASS: f64 = 1e9;
/// Largest magnitude of a link's inertia entries and of its motor's rotor inertia \[kg·m²\].
pub const MAX_ROBOT_INERTIA: f64 = 1e12;
/// Largest magnitude of a joint's gear ratio.
pub const MAX_GEAR_RATIO: f64 = 1e6;

/// Checks that every entry of `v` is at most `max` in magnitude; the error names `key` (with
/// the entry's index when `v` has several).
pub fn check_magnitude(key: &str, v: &[f64], max: f64) -> Result<()> {
    match v.iter().position(|x| x.abs() > max) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(
            if v.len() == 1 {
                key.to_string()
            } else {
                format!("{key}[{i}]")
            },
            format!("{} is above the maximum magnitude of {max:e}", v[i]),
        )),
    }
}

/// Checks a value against its maximum; the error names `key`.
pub fn check_max(key: &str, value: usize, max: usize) -> Result<()> {
    if value > max {
        return Err(Error::invalid(
            key,
            format!("{value} is above the maximum of {max}"),
        ));
    }
    Ok(())
}
