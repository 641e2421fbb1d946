//! `trajswarm export [FRONT.json] [--index N | --method …] [--times …|--dt …] [--rate HZ]
//! [--out FILE.csv|FILE.json] [--scenario FILE]`: samples one trajectory at a control rate and
//! writes t, q, qd, qdd, qddd and tau per joint ([`crate::report::export`]); CSV on stdout
//! without `--out`.
//!
//! The trajectory is an entry of a front file (by `--index`, by `--method`, or the only one of a
//! file written by `trajswarm select --out`), or given by `--times`/`--dt`. The scenario
//! (default: the paper's) supplies the robot and the via points and must be the one the front
//! was planned on.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::fail;
use super::select::{SelectArgs, pick};
use crate::error::{Error, Result};
use crate::report::export::{sample_at_rate, write_csv, write_trajectory};
use crate::report::front_file::read_front;
use crate::scenario::Scenario;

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
    /// Sample rate \[Hz\]; default: the scenario's `[output] rate` (1000 for the paper).
    #[arg(long)]
    rate: Option<f64>,
    /// Output file, .csv or .json; default: CSV on stdout.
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
            if let Some(name) = file.run.scenario.as_ref().filter(|n| **n != scenario.name) {
                return Err(Error::invalid(
                    "--scenario",
                    format!(
                        "{} was planned on scenario {name:?}, not {:?}: pass its file with --scenario",
                        front.display(),
                        scenario.name
                    ),
                ));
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
    let rate = args.rate.unwrap_or(scenario.output.rate);
    let traj = sample_at_rate(&problem, &times, rate)?;
    match &args.out {
        Some(path) => write_trajectory(path, &traj, &times, Some(rate)),
        None => {
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            write_csv(&mut out, &traj)
                .and_then(|_| std::io::Write::flush(&mut out))
                .map_err(|e| Error::io("<stdout>", e))
        }
    }
}
