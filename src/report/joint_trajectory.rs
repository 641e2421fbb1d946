//! A chosen trajectory as a ROS `trajectory_msgs/JointTrajectory` in JSON (`trajswarm export
//! --format joint-trajectory`): `{"joint_names": [...], "points": [{"positions",
//! "velocities", "accelerations", "effort", "time_from_start": {"sec", "nanosec"}}, ...]}`,
//! the message's field names, in \[rad\], [rad/s], [rad/s²], [N·m] (Newton–Euler, paper
//! eq. 24-32, of the problem's robot) and `builtin_interfaces/Duration` (`sec` an int32,
//! `0 <= nanosec < 1e9`).
//!
//! **Sparse (the default): one point per via point.** The trajectory is the quintic B-spline of
//! the paper (eq. 33-44), one polynomial of degree 5 per span, with its knots at the via times.
//! A quintic is fixed by `q`, `q̇`, `q̈` at both ends of its span, so the via points with their
//! velocities and accelerations replay the spline exactly in a controller that interpolates a
//! quintic per segment (ROS 2 `joint_trajectory_controller` does when every point has
//! positions, velocities and accelerations). **Dense (`rate`):** points on the grid of
//! [`crate::report::export`] at `rate` \[Hz\], the last one at `T`.
//!
//! **Time stamps.** `time_from_start` counts from the first via time `t_0` and has a resolution
//! of 1 ns, so the via times are rounded first: `n_k = round((t_k - t_0) · 1e9)` (to the nearest
//! nanosecond, halves away from zero), and the spline is fitted through the via points at the
//! rounded times `t_0 + n_k / 1e9`. Every point then holds the spline's values at exactly its own
//! stamp (a dense sample time is rounded likewise before the spline is evaluated there), the
//! last point is `T` rounded to the nanosecond, and interpolating the sparse points reproduces
//! the dense ones to round-off. Against the unrounded via times each knot moves by at most
//! 0.5 ns (nothing for times given to 9 decimals, as the paper's are). The stamps strictly
//! increase: via times that round to the same nanosecond are an error, and a dense rate may not
//! exceed 1 GHz. Durations up to 2^53 ns (104 days) are exact in float64; longer ones are an
//! error.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::output_dir::write_atomic_with;
use crate::problem::trajectory::TrajectoryProblem;
use crate::report::export::{check_rate, fit, rate_grid, sample_spline};

/// Nanoseconds per second.
const NS_PER_S: u64 = 1_000_000_000;
/// The longest duration \[ns\], 2^53: every whole number of nanoseconds up to it is exact in
/// float64 (and its seconds fit the int32 of `builtin_interfaces/Duration`).
const MAX_NS: f64 = 9_007_199_254_740_992.0;
/// The finest dense rate \[Hz\]: one point per nanosecond.
const MAX_RATE_HZ: f64 = 1e9;

/// `builtin_interfaces/Duration`: `sec + nanosec / 1e9` seconds, `0 <= nanosec < 1e9`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`, `< 1e9`.
    pub nanosec: u32,
}

impl Duration {
    /// The duration of `ns` nanoseconds (`ns <= 2^53`, so `sec` fits an int32).
    fn from_nanoseconds(ns: u64) -> Duration {
        Duration {
            sec: i32::try_from(ns / NS_PER_S).expect("at most 2^53 ns: about 9.0e6 s"),
            nanosec: u32::try_from(ns % NS_PER_S).expect("below 1e9"),
        }
    }
}

/// One point of a [`JointTrajectory`] (`trajectory_msgs/JointTrajectoryPoint`), one entry per
/// joint in each list.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointTrajectoryPoint {
    /// Joint angles \[rad\].
    pub positions: Vec<f64>,
    /// Joint velocities [rad/s].
    pub velocities: Vec<f64>,
    /// Joint accelerations [rad/s²].
    pub accelerations: Vec<f64>,
    /// Joint torques by Newton–Euler (paper eq. 24-32) [N·m].
    pub effort: Vec<f64>,
    /// Time after the first via time `t_0` (module documentation).
    pub time_from_start: Duration,
}

/// `trajectory_msgs/JointTrajectory` without its header: the joint names (the robot's, base to
/// tip) and the points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointTrajectory {
    /// Joint names, base to tip.
    pub joint_names: Vec<String>,
    /// Points in time order, strictly increasing `time_from_start`.
    pub points: Vec<JointTrajectoryPoint>,
}

/// `offset` \[s\] rounded to whole nanoseconds; `what` names the time in the error (not finite,
/// negative, or past 2^53 ns).
fn nanoseconds(offset: f64, what: &str) -> Result<u64> {
    let ns = (offset * 1e9).round();
    if ns.is_finite() && (0.0..=MAX_NS).contains(&ns) {
        // Exact: a whole number within 2^53.
        Ok(ns as u64)
    } else {
        Err(Error::invalid(
            what,
            format!(
                "{offset} s after the first via time is not a time from start between 0 and \
                 2^53 ns (104 days)"
            ),
        ))
    }
}

/// The trajectory of `problem` through its via points at via times `times` (`m + 1`, strictly
/// increasing \[s\]) as a [`JointTrajectory`]: one point per via point, or with `rate` \[Hz\]
/// (finite, `0 < rate <= 1e9`) points at that rate; see the module documentation for the
/// rounding of the times.
pub fn joint_trajectory(
    problem: &TrajectoryProblem,
    times: &[f64],
    rate: Option<f64>,
) -> Result<JointTrajectory> {
    if let Some(rate) = rate {
        check_rate(rate)?;
        if rate > MAX_RATE_HZ {
            return Err(Error::invalid(
                "rate",
                format!(
                    "{rate} Hz is finer than the 1 ns resolution of time_from_start (at most \
                     1e9 Hz)"
                ),
            ));
        }
    }
    let t0 = times.first().copied().unwrap_or(0.0);
    let via_ns = times
        .iter()
        .enumerate()
        .map(|(k, &t)| nanoseconds(t - t0, &format!("times[{k}]")))
        .collect::<Result<Vec<u64>>>()?;
    if let Some(k) = via_ns.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::invalid(
            format!("times[{}]", k + 1),
            format!(
                "via times must increase by at least 1 ns (the resolution of time_from_start): \
                 {} after {}",
                times[k + 1],
                times[k]
            ),
        ));
    }
    let at = |ns: u64| t0 + ns as f64 / 1e9;
    let rounded: Vec<f64> = via_ns.iter().map(|&ns| at(ns)).collect();
    let spline = fit(problem, &rounded)?;
    let stamps = match rate {
        None => via_ns,
        Some(rate) => {
            let grid = rate_grid(spline.start_time(), spline.end_time(), rate)?;
            let end = *via_ns.last().expect("the fit needs at least 2 via times");
            let mut stamps: Vec<u64> = Vec::with_capacity(grid.len());
            for t in &grid[..grid.len() - 1] {
                let ns = nanoseconds(t - t0, "rate")?;
                if ns < end && stamps.last().is_none_or(|&last| ns > last) {
                    stamps.push(ns);
                }
            }
            stamps.push(end);
            stamps
        }
    };
    let ts: Vec<f64> = stamps.iter().map(|&ns| at(ns)).collect();
    let s = sample_spline(problem, &spline, &ts);
    let n = s.dof;
    let row = |v: &[f64], i: usize| v[i * n..(i + 1) * n].to_vec();
    let points = stamps
        .iter()
        .enumerate()
        .map(|(i, &ns)| JointTrajectoryPoint {
            positions: row(&s.q, i),
            velocities: row(&s.qd, i),
            accelerations: row(&s.qdd, i),
            effort: row(&s.tau, i),
            time_from_start: Duration::from_nanoseconds(ns),
        })
        .collect();
    Ok(JointTrajectory {
        joint_names: s.joint_names,
        points,
    })
}

/// Writes `traj` as one line of JSON (numbers in shortest round-trip form) and a newline.
pub fn write_joint_trajectory(w: &mut impl Write, traj: &JointTrajectory) -> std::io::Result<()> {
    serde_json::to_writer(&mut *w, traj).map_err(std::io::Error::other)?;
    writeln!(w)
}

/// Writes `traj` to `path` (which must end in `.json`) atomically
/// ([`crate::output_dir::write_atomic_with`]).
pub fn write_joint_trajectory_file(path: &Path, traj: &JointTrajectory) -> Result<()> {
    let json = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if !json {
        return Err(Error::invalid(
            "output",
            format!(
                "{}: a joint trajectory is JSON, the extension must be .json",
                path.display()
            ),
        ));
    }
    write_atomic_with(path, |w| write_joint_trajectory(w, traj))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_round_to_whole_nanoseconds() {
        assert_eq!(nanoseconds(9.0883, "t").unwrap(), 9_088_300_000);
        assert_eq!(nanoseconds(1.234_567_890_4, "t").unwrap(), 1_234_567_890);
        assert_eq!(nanoseconds(1.234_567_890_6, "t").unwrap(), 1_234_567_891);
        assert_eq!(nanoseconds(0.4e-9, "t").unwrap(), 0);
        assert_eq!(nanoseconds(MAX_NS / 1e9, "t").unwrap(), 1 << 53);
        for bad in [-1e-9, f64::NAN, f64::INFINITY, 1e8] {
            let err = nanoseconds(bad, "times[3]").unwrap_err().to_string();
            assert!(err.contains("times[3]") && err.contains("2^53"), "{err}");
        }
        let d = Duration::from_nanoseconds(9_088_300_000);
        assert_eq!((d.sec, d.nanosec), (9, 88_300_000));
        let d = Duration::from_nanoseconds(1 << 53);
        assert_eq!((d.sec, d.nanosec), (9_007_199, 254_740_992));
    }
}
