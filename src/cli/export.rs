//! `trajswarm export [FRONT.json] [--index N | --method …] [--times …|--dt …] [--rate HZ]
//! [--format csv|json|joint-trajectory] [--out FILE.csv|FILE.json] [--scenario FILE]`: samples
//! one trajectory at a control rate and writes t, q, qd, qdd, qddd and tau per joint
//! ([`crate::report::export`]); CSV on stdout without `--out`. `--format joint-trajectory`
//! writes a ROS `trajectory_msgs/JointTrajectory` as JSON instead
//! ([`crate::report::joint_trajectory`]): one point per via point, or with `--rate` dense. The
//! format defaults to the extension of `--out` (CSV on stdout) and must agree with it.
//!
//! The trajectory is an entry of a front file (by `--index`, by `--method`, or the only one of a
//! file written by `trajswarm select --out`), or given by `--times`/`--dt`. The scenario
//! (default: the paper's) supplies the robot and the via points and must be the one the front
//! was planned on.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use super::fail;
use super::select::{SelectArgs, pick};
use crate::error::{Error, Result};
use crate::front_file::read_front;
use crate::report::export::{sample_at_rate, write_csv, write_trajectory};
use crate::report::joint_trajectory::{
    joint_trajectory, write_joint_trajectory, write_joint_trajectory_file,
};
use crate::scenario::Scenario;

/// What `trajswarm export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// Samples at the rate: t, q, qd, qdd, qddd, tau per joint, as CSV (.csv).
    Csv,
    /// The same samples as JSON (.json).
    Json,
    /// ROS trajectory_msgs/JointTrajectory as JSON (.json): one point per via point (positions,
    /// velocities, accelerations, effort, time_from_start), or with --rate points at that rate.
    JointTrajectory,
}

impl ExportFormat {
    /// The file extension this format writes.
    fn extension(self) -> &'static str {
        match self {
            ExportFormat::Csv => "csv",
            ExportFormat::Json | ExportFormat::JointTrajectory => "json",
        }
    }
}

/// Arguments of `trajswarm export`.
#[derive(Args)]
pub struct ExportCmd {
    /// Front file (front.json from `trajswarm plan`, or a choice from `trajswarm select --out`).
    front: Option<PathBuf>,
    /// Entry of the front file (0-based; the default for a one-entry file).
    #[arg(long)]
    index: Option<usize>,
    #[command(flatten)]
    how: SelectArgs,
    /// Via times t_0,…,t_m \[s\] (instead of a front file).
    #[arg(long, value_delimiter = ',', conflicts_with_all = ["front", "dt"])]
    times: Option<Vec<f64>>,
    /// Time intervals Δt_1,…,Δt_m \[s\] (instead of a front file).
    #[arg(long, value_delimiter = ',', conflicts_with = "front")]
    dt: Option<Vec<f64>>,
    /// Sample rate \[Hz\]; default: the scenario's `[output] rate` (1000 for the paper), and
    /// for joint-trajectory one point per via point.
    #[arg(long, allow_negative_numbers = true)]
    rate: Option<f64>,
    /// Output format; default: from the extension of --out, CSV on stdout.
    #[arg(long, value_enum)]
    format: Option<ExportFormat>,
    /// Output file, .csv or .json; default: stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Scenario TOML file; default: the built-in paper scenario.
    #[arg(long)]
    scenario: Option<PathBuf>,
}

/// Runs `trajswarm export`.
pub fn run(args: &ExportCmd) -> ExitCode {
    match export(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn export(args: &ExportCmd) -> Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let problem = scenario.problem()?;
    if args.front.is_none() && (args.index.is_some() || args.how.method.is_some()) {
        return Err(Error::invalid(
            "--index/--method",
            "choose from a front file only",
        ));
    }
    let times = match (&args.front, &args.times, &args.dt) {
        (Some(front), None, None) => {
            let file = read_front(front)?;
            if let Some(message) =
                file.scenario_mismatch(front, &scenario, "pass its file with --scenario")
            {
                return Err(Error::invalid("--scenario", message));
            }
            let (i, _) = pick(&file.front, &args.how, args.index)?;
            file.front[i].via_times()?
        }
        (None, Some(t), None) => t.clone(),
        (None, None, Some(dt)) => problem.times_from_dt(dt)?,
        _ => {
            return Err(Error::invalid(
                "trajectory",
                "give a front file, --times or --dt (exactly one)",
            ));
        }
    };
    let format = output_format(args.format, args.out.as_deref())?;
    if format == ExportFormat::JointTrajectory {
        let traj = joint_trajectory(&problem, &times, args.rate)?;
        return match &args.out {
            Some(path) => write_joint_trajectory_file(path, &traj),
            None => to_stdout(|w| write_joint_trajectory(w, &traj)),
        };
    }
    let rate = args.rate.unwrap_or(scenario.output.rate);
    let traj = sample_at_rate(&problem, &times, rate)?;
    match &args.out {
        Some(path) => write_trajectory(path, &traj, &times, Some(rate)),
        None => to_stdout(|w| write_csv(w, &traj)),
    }
}

/// The format of `--format`, which must agree with the extension of `out`; without it the
/// extension's (CSV on stdout; an unknown extension is left to the writer's error).
fn output_format(format: Option<ExportFormat>, out: Option<&Path>) -> Result<ExportFormat> {
    let ext = out
        .and_then(|p| p.extension())
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match (format, out) {
        (None, _) if ext.as_deref() == Some("json") => Ok(ExportFormat::Json),
        (None, _) => Ok(ExportFormat::Csv),
        (Some(f), Some(path)) if ext.as_deref() != Some(f.extension()) => Err(Error::invalid(
            "--out",
            format!(
                "{}: --format {} writes a .{} file",
                path.display(),
                f.to_possible_value()
                    .map_or("?".into(), |v| v.get_name().to_string()),
                f.extension()
            ),
        )),
        (Some(f), _) => Ok(f),
    }
}

/// Writes through `fill` to stdout, flushed.
fn to_stdout(
    fill: impl FnOnce(&mut std::io::BufWriter<std::io::StdoutLock<'static>>) -> std::io::Result<()>,
) -> Result<()> {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    fill(&mut out)
        .and_then(|_| std::io::Write::flush(&mut out))
        .map_err(|e| Error::io("<stdout>", e))
}
