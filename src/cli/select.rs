//! `trajswarm select FRONT.json --method knee|weighted|ideal|constrained [--weights a,b,c]
//! [--max-s2 a] [--max-s3 b] [--out FILE]`: chooses one solution of a front file
//! ([`crate::pareto::decision`] documents the methods) among its feasible entries, prints it as
//! one JSON line, and with `--out` writes it as a one-entry front file that `trajswarm export`
//! reads.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use serde_json::json;

use super::fail;
use crate::error::{Error, Result};
use crate::front_file::{Front, FrontEntry, Selection, choose, read_front};
use crate::output_dir::write_atomic;
use crate::pareto::decision::{Method, MethodName, Misfit};

/// How to choose a solution: shared by `select` and `export`.
#[derive(Args, Clone, Debug)]
pub struct SelectArgs {
    /// Selection method.
    #[arg(long, value_enum)]
    pub method: Option<MethodName>,
    /// Weights of S1, S2, S3 for `weighted` and `ideal` (non-negative, any scale).
    #[arg(long, value_delimiter = ',')]
    pub weights: Option<Vec<f64>>,
    /// Upper bound on S2 [rad/s²] for `constrained`.
    #[arg(long)]
    pub max_s2: Option<f64>,
    /// Upper bound on S3 [rad/s³] for `constrained`.
    #[arg(long)]
    pub max_s3: Option<f64>,
}

impl SelectArgs {
    /// The method for a front of `k` objectives; `None` when no `--method` was given.
    pub fn method(&self, k: usize) -> Result<Option<Method>> {
        let Some(name) = self.method else {
            if self.weights.is_some() || self.max_s2.is_some() || self.max_s3.is_some() {
                return Err(Error::invalid(
                    "--method",
                    "--weights/--max-s2/--max-s3 need a --method",
                ));
            }
            return Ok(None);
        };
        name.method(k, self.weights.as_deref(), self.max_s2, self.max_s3)
            .map(Some)
            .map_err(|misfit| match misfit {
                Misfit::BoundsWithoutConstrained => {
                    Error::invalid("--max-s2/--max-s3", "only apply to --method constrained")
                }
                Misfit::WeightsWithoutWeighting => {
                    Error::invalid("--weights", "only apply to --method weighted or ideal")
                }
                Misfit::ConstrainedWithoutBounds => {
                    Error::invalid("--method constrained", "needs --max-s2 and/or --max-s3")
                }
            })
    }
}

/// Arguments of `trajswarm select`.
#[derive(Args)]
pub struct SelectCmd {
    /// Front file (front.json from `trajswarm plan`).
    front: PathBuf,
    #[command(flatten)]
    how: SelectArgs,
    /// Write the choice as a one-entry front file (JSON) here.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Chooses an entry of `entries` by `how`, or takes `index`; with neither, the only entry of a
/// one-entry front. Returns the index and, for a method, its name and score.
pub fn pick(
    entries: &[FrontEntry],
    how: &SelectArgs,
    index: Option<usize>,
) -> Result<(usize, Option<(String, f64)>)> {
    let k = entries.first().map_or(0, |e| e.objectives.len());
    match (how.method(k)?, index) {
        (Some(_), Some(_)) => Err(Error::invalid("--index", "give either --index or --method")),
        (Some(m), None) => {
            let c = choose(entries, &m)?;
            let name = how
                .method
                .map(|m| format!("{m:?}").to_lowercase())
                .unwrap_or_default();
            Ok((c.index, Some((name, c.score))))
        }
        (None, Some(i)) if i < entries.len() => Ok((i, None)),
        (None, Some(i)) => Err(Error::invalid(
            "--index",
            format!(
                "{i} is past the end of the front ({} entries)",
                entries.len()
            ),
        )),
        (None, None) if entries.len() == 1 => Ok((0, None)),
        (None, None) => Err(Error::invalid(
            "--method",
            format!(
                "the front has {} entries: choose one with --method or --index",
                entries.len()
            ),
        )),
    }
}

/// Runs `trajswarm select`.
pub fn run(args: &SelectCmd) -> ExitCode {
    match select_cmd(args) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

fn select_cmd(args: &SelectCmd) -> Result<String> {
    if args.how.method.is_none() {
        return Err(Error::invalid(
            "--method",
            "is required (knee, weighted, ideal or constrained)",
        ));
    }
    let file = read_front(&args.front)?;
    let entries = &file.front;
    let (index, how) = pick(entries, &args.how, None)?;
    let (method, score) = how.unwrap_or_default();
    let entry = &entries[index];
    let line = json!({
        "index": index,
        "method": method,
        "score": score,
        "objectives": entry.objectives,
        "times": entry.via_times()?,
        "dt": entry.dt,
        "feasible": entry.feasible,
    });
    if let Some(out) = &args.out {
        let doc = Front {
            front_size: 1,
            feasible_count: usize::from(entry.feasible != Some(false)),
            files: Vec::new(),
            selected: Some(Selection {
                from: args.front.display().to_string(),
                index,
                method: method.to_string(),
                score,
            }),
            front: vec![entry.clone()],
            ..file.clone()
        };
        let text = serde_json::to_string_pretty(&doc)
            .map_err(|e| Error::invalid("front", e.to_string()))?;
        write_atomic(out, (text + "\n").as_bytes())?;
    }
    Ok(line.to_string())
}
