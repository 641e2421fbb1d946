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
