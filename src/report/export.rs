//! A chosen trajectory sampled at a control rate, with inverse-dynamics torques, and written as
//! CSV or JSON for a controller.
//!
//! Samples lie at `t_i = t_0 + i / rate` for every `t_i < T`, plus a last sample exactly at the
//! end time `T = t_m` (so the last spacing is `<= 1 / rate`; it is `1 / rate` when `(T - t_0) ·
//! rate` is an integer). Angles, velocities, accelerations and jerks come from the quintic
//! B-spline (paper eq. 33-44) and the torques from Newton–Euler (eq. 24-32) of the problem's
//! robot.

use std::borrow::Cow;
use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::output_dir::write_atomic_with;
use crate::problem::trajectory::TrajectoryProblem;
use crate::report::joint_labels::csv_column;
use crate::report::samples::{Quantity, SampledTrajectory};
use crate::robot::{RneWorkspace, rne};
use crate::trajectory::{QuinticBSpline, Samples};

/// Most samples one export may hold (10 million rows: about 1.5 GB of CSV for 6 joints).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Two times closer than this \[s\] are the same sample (a grid point that lands on `T`).
const SAME_TIME: f64 = 1e-9;

/// Samples the trajectory of `problem` through its via points at via times `times` (`m + 1`,
/// strictly increasing \[s\]) at `rate` \[Hz\] from `t_0` to `T = t_m` inclusive; see the module
/// documentation for the grid.
pub fn sample_at_rate(
    problem: &TrajectoryProblem,
    times: &[f64],
    rate: f64,
) -> Result<SampledTrajectory> {
    check_rate(rate)?;
    let spline = fit(problem, times)?;
    let ts = rate_grid(spline.start_time(), spline.end_time(), rate)?;
    Ok(sample_spline(problem, &spline, &ts))
}

/// Checks a sample rate: finite and positive \[Hz\].
pub(crate) fn check_rate(rate: f64) -> Result<()> {
    if rate.is_finite() && rate > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            "rate",
            format!("must be a positive number of samples per second [Hz], got {rate}"),
        ))
    }
}

/// The sample times at `rate` \[Hz\] (finite, positive: [`check_rate`]) from `t0` to `t_end`
/// inclusive (the grid of the module documentation); an error past [`MAX_SAMPLES`].
pub(crate) fn rate_grid(t0: f64, t_end: f64, rate: f64) -> Result<Vec<f64>> {
    let steps = ((t_end - t0) * rate + SAME_TIME * rate).floor();
    if !(steps.is_finite() && steps < MAX_SAMPLES as f64) {
        return Err(Error::invalid(
            "rate",
            format!(
                "{rate} Hz over {:.6} s gives more than {MAX_SAMPLES} samples",
                t_end - t0
            ),
        ));
    }
    let mut ts: Vec<f64> = (0..=steps as usize).map(|i| t0 + i as f64 / rate).collect();
    match ts.last_mut() {
        Some(last) if (t_end - *last).abs() <= SAME_TIME => *last = t_end,
        _ => ts.push(t_end),
    }
    Ok(ts)
}

/// Samples the trajectory at `count >= 2` uniformly spaced times from `t_0` to `T` inclusive
/// (for pictures).
pub fn sample_uniform(
    problem: &TrajectoryProblem,
    times: &[f64],
    count: usize,
) -> Result<SampledTrajectory> {
    let spline = fit(problem, times)?;
    let count = count.clamp(2, MAX_SAMPLES);
    let (t0, t_end) = (spline.start_time(), spline.end_time());
    let ts: Vec<f64> = (0..count)
        .map(|i| {
            if i + 1 == count {
                t_end
            } else {
                t0 + (t_end - t0) * i as f64 / (count - 1) as f64
            }
        })
        .collect();
    Ok(sample_spline(problem, &spline, &ts))
}

/// The quintic B-spline of `problem`'s via points at via times `times` (one per via point).
pub(crate) fn fit(problem: &TrajectoryProblem, times: &[f64]) -> Result<QuinticBSpline> {
    if times.len() != problem.n_intervals() + 1 {
        return Err(Error::invalid(
            "times",
            format!(
                "expected {} via times (one per via point), got {}",
                problem.n_intervals() + 1,
                times.len()
            ),
        ));
    }
    QuinticBSpline::new(
        times,
        problem.via(),
        problem.n_joints(),
        problem.boundary_conditions(),
    )
}

/// Spline states at `ts` and the Newton–Euler torques there, with the robot's joint names.
pub(crate) fn sample_spline(
    problem: &TrajectoryProblem,
    spline: &QuinticBSpline,
    ts: &[f64],
) -> SampledTrajectory {
    let mut s = Samples::default();
    spline.sample(ts, &mut s);
    let robot = problem.robot();
    let n = problem.n_joints();
    let mut ws = RneWorkspace::new(robot);
    let mut tau = vec![0.0; ts.len() * n];
    for (i, out) in tau.chunks_exact_mut(n).enumerate() {
        let r = i * n..(i + 1) * n;
        rne(
            robot,
            &mut ws,
            &s.q[r.clone()],
            &s.qd[r.clone()],
            &s.qdd[r],
            out,
        );
    }
    SampledTrajectory {
        dof: n,
        joint_names: robot.links.iter().map(|l| l.joint_name.clone()).collect(),
        t: s.t,
        q: s.q,
        qd: s.qd,
        qdd: s.qdd,
        qddd: s.qddd,
        tau,
    }
}

/// The quantities in file column order.
const COLUMNS: [Quantity; 5] = [
    Quantity::Angle,
    Quantity::Velocity,
    Quantity::Acceleration,
    Quantity::Jerk,
    Quantity::Torque,
];

/// Writes `traj` to `path`: CSV for `*.csv`, JSON for `*.json` (see [`write_csv`],
/// [`write_json`]). `via_times` \[s\] and `rate` \[Hz\] go into the JSON header.
pub fn write_trajectory(
    path: &Path,
    traj: &SampledTrajectory,
    via_times: &[f64],
    rate: Option<f64>,
) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("csv") => write_atomic_with(path, |w| write_csv(w, traj)),
        Some("json") => write_atomic_with(path, |w| write_json(w, traj, via_times, rate)),
        _ => Err(Error::invalid(
            "output",
            format!("{}: the extension must be .csv or .json", path.display()),
        )),
    }
}

/// CSV: header `t,q1..qn,qd1..qdn,qdd1..qddn,qddd1..qdddn,tau1..taun`, one row per sample,
/// units \[s\], \[rad\], [rad/s], [rad/s²], [rad/s³], [N·m]; numbers in shortest round-trip form
/// (exponent notation below 1e-5, e.g. round-off `4.440892098500626e-16`). A joint with a name
/// of its own has `q_<name>` etc. instead of `q<i>` ([`crate::report::joint_labels`]).
pub fn write_csv(w: &mut impl Write, traj: &SampledTrajectory) -> std::io::Result<()> {
    let n = traj.dof;
    let mut header = vec!["t".to_string()];
    for q in COLUMNS {
        header.extend((0..n).map(|j| csv_column(q.symbol(), j, &traj.joint_name(j))));
    }
    writeln!(w, "{}", header.join(","))?;
    for (i, t) in traj.t.iter().enumerate() {
        write!(w, "{t}")?;
        for q in COLUMNS {
            for &v in &traj.values(q)[i * n..(i + 1) * n] {
                if v == 0.0 || (1e-5..1e16).contains(&v.abs()) {
                    write!(w, ",{v}")?;
                } else {
                    write!(w, ",{v:e}")?;
                }
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

#[derive(Serialize)]
struct JsonExport<'a> {
    joints: usize,
    joint_names: Vec<Cow<'a, str>>,
    rate_hz: Option<f64>,
    duration_s: f64,
    via_times: &'a [f64],
    units: serde_json::Value,
    t: &'a [f64],
    q: Vec<&'a [f64]>,
    qd: Vec<&'a [f64]>,
    qdd: Vec<&'a [f64]>,
    qddd: Vec<&'a [f64]>,
    tau: Vec<&'a [f64]>,
}

/// JSON: `{"joints", "joint_names", "rate_hz", "duration_s", "via_times", "units", "t": [..],
/// "q": [[q1..qn], ..], "qd", "qdd", "qddd", "tau"}`, one row per sample in each array.
pub fn write_json(
    w: &mut impl Write,
    traj: &SampledTrajectory,
    via_times: &[f64],
    rate: Option<f64>,
) -> std::io::Result<()> {
    let n = traj.dof.max(1);
    let rows = |q: Quantity| traj.values(q).chunks(n).collect::<Vec<_>>();
    let units: serde_json::Map<String, serde_json::Value> =
        std::iter::once(("t".into(), "s".into()))
            .chain(COLUMNS.iter().map(|q| (q.symbol().into(), q.unit().into())))
            .collect();
    let doc = JsonExport {
        joints: traj.dof,
        joint_names: (0..traj.dof).map(|j| traj.joint_name(j)).collect(),
        rate_hz: rate,
        duration_s: traj.duration() - traj.t.first().copied().unwrap_or(0.0),
        via_times,
        units: units.into(),
        t: &traj.t,
        q: rows(Quantity::Angle),
        qd: rows(Quantity::Velocity),
        qdd: rows(Quantity::Acceleration),
        qddd: rows(Quantity::Jerk),
        tau: rows(Quantity::Torque),
    };
    serde_json::to_writer(&mut *w, &doc).map_err(std::io::Error::other)?;
    writeln!(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    /// The paper's solution E: via times on the 1 kHz grid.
    const E: [f64; 6] = [0.0, 1.3, 2.4, 5.3, 8.4, 10.4];
    /// The paper's solution C: T = 9.0883 is not on the 1 kHz grid.
    const C: [f64; 6] = [0.0, 1.199, 3.6445, 5.3612, 7.2749, 9.0883];

    fn problem() -> TrajectoryProblem {
        Scenario::paper().problem().unwrap()
    }

    #[test]
    fn samples_hit_the_via_points_at_the_via_times() {
        let p = problem();
        let tr = sample_at_rate(&p, &E, 1000.0).unwrap();
        let n = p.n_joints();
        for (k, &tv) in E.iter().enumerate() {
            let i = (tv * 1000.0).round() as usize;
            assert!(
                (tr.t[i] - tv).abs() < 1e-12,
                "sample {i} at {} not {tv}",
                tr.t[i]
            );
            for j in 0..n {
                let (got, want) = (tr.q[i * n + j], p.via()[k * n + j]);
                assert!(
                    (got - want).abs() < 1e-9,
                    "via {k} joint {j}: {got} vs {want}"
                );
            }
        }
        // Rest at both ends (boundary conditions qd = qdd = 0).
        let last = tr.len() - 1;
        for j in 0..n {
            for v in [
                tr.qd[j],
                tr.qdd[j],
                tr.qd[last * n + j],
                tr.qdd[last * n + j],
            ] {
                assert!(v.abs() < 1e-9, "{v}");
            }
        }
    }

    #[test]
    fn spacing_is_one_over_the_rate_and_the_last_sample_is_at_t() {
        let p = problem();
        for (times, rate) in [(&E, 1000.0), (&C, 1000.0), (&C, 250.0), (&E, 7.0)] {
            let tr = sample_at_rate(&p, times, rate).unwrap();
            let t_end = times[5];
            assert_eq!(*tr.t.last().unwrap(), t_end, "rate {rate}");
            assert_eq!(tr.t[0], 0.0);
            let full = tr.len() - 2;
            for w in tr.t[..=full].windows(2) {
                assert!(
                    (w[1] - w[0] - 1.0 / rate).abs() < 1e-9,
                    "{w:?} at {rate} Hz"
                );
            }
            let last_gap = tr.t[full + 1] - tr.t[full];
            assert!(
                last_gap > 0.0 && last_gap <= 1.0 / rate + 1e-12,
                "{last_gap}"
            );
        }
        // 10.4 s at 1 kHz: 10,401 samples, the last on the grid and exactly T.
        assert_eq!(sample_at_rate(&p, &E, 1000.0).unwrap().len(), 10_401);
        // C: 9.0883 s -> 9,089 grid samples (0..=9.088) plus T.
        assert_eq!(sample_at_rate(&p, &C, 1000.0).unwrap().len(), 9_090);
    }

    #[test]
    fn torques_are_newton_euler_of_the_samples() {
        let p = problem();
        let tr = sample_uniform(&p, &C, 50).unwrap();
        let n = p.n_joints();
        let mut ws = RneWorkspace::new(p.robot());
        let mut tau = vec![0.0; n];
        for i in [0, 17, 49] {
            let r = i * n..(i + 1) * n;
            rne(
                p.robot(),
                &mut ws,
                &tr.q[r.clone()],
                &tr.qd[r.clone()],
                &tr.qdd[r.clone()],
                &mut tau,
            );
            assert_eq!(&tr.tau[r], &tau[..]);
        }
        // The maximum |tau_2| over the samples approaches the problem's refined maximum from
        // below (C's tightest constraint: joint-2 torque, ratio 0.993 in the reference).
        let fine = sample_at_rate(&p, &C, 1000.0).unwrap();
        let peak = fine
            .joint(Quantity::Torque, 1)
            .map(|x| x.1.abs())
            .fold(0.0, f64::max);
        let refined = p.evaluate_times(&C).unwrap().torque.max_abs[1];
        assert!(
            peak <= refined + 1e-9 && peak > refined * (1.0 - 1e-3),
            "{peak} vs {refined}"
        );
    }

    #[test]
    fn csv_and_json_hold_every_column() {
        let p = problem();
        let tr = sample_at_rate(&p, &E, 10.0).unwrap();
        let mut csv = Vec::new();
        write_csv(&mut csv, &tr).unwrap();
        let text = String::from_utf8(csv).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), tr.len() + 1);
        assert!(lines[0].starts_with("t,q1,q2,q3,q4,q5,q6,qd1,"));
        assert!(lines[0].ends_with("tau5,tau6"));
        let last: Vec<f64> = lines[lines.len() - 1]
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(last.len(), 1 + 5 * 6);
        assert_eq!(last[0], 10.4);
        assert!((last[1] - p.via()[5 * 6]).abs() < 1e-9);
        assert_eq!(last[25], tr.tau[tr.tau.len() - 6]);

        let mut json = Vec::new();
        write_json(&mut json, &tr, &E, Some(10.0)).unwrap();
        let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
        assert_eq!(v["joints"], 6);
        assert_eq!(v["rate_hz"], 10.0);
        assert_eq!(v["t"].as_array().unwrap().len(), tr.len());
        // Exact: serde_json parses with `float_roundtrip` (its default parser may be 1 ulp off).
        for (i, row) in v["qddd"].as_array().unwrap().iter().enumerate() {
            let row: Vec<f64> = serde_json::from_value(row.clone()).unwrap();
            assert_eq!(row, tr.qddd[i * 6..(i + 1) * 6], "row {i}");
        }
        assert_eq!(v["units"]["tau"], "N·m");
    }

    #[test]
    fn bad_input_is_an_error() {
        let p = problem();
        for rate in [0.0, -5.0, f64::NAN, f64::INFINITY, 1e12] {
            assert!(sample_at_rate(&p, &E, rate).is_err(), "rate {rate}");
        }
        assert!(sample_at_rate(&p, &E[..5], 100.0).is_err());
        let unsorted = [0.0, 2.0, 1.0, 5.0, 8.0, 10.0];
        assert!(sample_at_rate(&p, &unsorted, 100.0).is_err());
        let tr = sample_at_rate(&p, &E, 10.0).unwrap();
        let err = write_trajectory(Path::new("/tmp/x.txt"), &tr, &E, None).unwrap_err();
        assert!(err.to_string().contains(".csv or .json"));
    }
}
