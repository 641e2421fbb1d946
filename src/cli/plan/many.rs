//! `trajswarm plan A.toml B.toml …` and `plan --scenarios DIR`: several scenarios planned
//! together ([`crate::planner::plan_many`]: one generation of each at a time, all side by side
//! in one rayon pass on the CPU). Each scenario's run is the one `plan
//! SCENARIO` would make with the same options, bit for bit; it is written into
//! `OUT/<scenario name>/` (the files and pictures of a single `plan`; `OUT` is `--out`, default
//! `./trajswarm-out`; a name already taken gets `-2`, `-3`, …), and `OUT/summary.csv` has one
//! line per scenario ([`SUMMARY_HEADER`]).
//!
//! A scenario that fails to load or to set up, or plans nothing feasible, is reported on stderr
//! and in `summary.csv`, and the others go on; the exit status is then 1. Options that save,
//! continue or repeat one run (`--checkpoint`, `--resume`, `--init`, `--log`, `--compare`,
//! `--seeds`) are refused, and so is `--backend gpu` (the batch runs on the CPU). SIGINT or
//! SIGTERM ends every run after the current generation, writes what was planned (each
//! `front.json` marked `"interrupted": true`), and exits with status 130. A scenario's
//! `timing.optimise_s` is the wall time of the whole batch.

use std::fmt::Write as _;
use std::io::Write as _;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use super::{PlanArgs, Prepared, save};
use crate::cli::fail;
use crate::cli::interrupt::{EXIT_INTERRUPTED, Interrupt};
use crate::error::{Error, Result};
use crate::eval::{BackendKind, Capped, CpuEvaluator};
use crate::output_dir::{check_writable, write_atomic};
use crate::pareto::decision::Method;
use crate::planner::{Job, plan_many};
use crate::run_files::Outcome;
use crate::scenario::Scenario;

/// The first line of `summary.csv`: the scenario's folder name, its status (`ok`,
/// `infeasible`, `interrupted` or `failed`), the reported front's size and feasible members,
/// the least S1 \[s\] of a feasible member, the knee member's S1 \[s\], S2 \[rad/s²\] and S3
/// \[rad/s³\], the front's hypervolume, and the error of a failed scenario.
pub const SUMMARY_HEADER: &str =
    "name,status,front_size,feasible,min_s1,knee_s1,knee_s2,knee_s3,hypervolume,error";

/// The backend line of every scenario's `front.json`.
const BACKEND_CHOICE: &str =
    "backend: cpu (several scenarios: planned together, one rayon pass per generation)";

/// One scenario of the batch: its folder name, its file, and what became of it.
struct Entry {
    name: String,
    file: PathBuf,
    state: Result<Prepared>,
}

/// Runs `plan` on several scenarios (see the module docs).
pub fn run(args: &PlanArgs, interrupt: &Interrupt) -> ExitCode {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("trajswarm-out"));
    let files = match refuse_single_run_options(args)
        .and_then(|()| scenario_files(args))
        .and_then(|files| check_writable(&out).map(|()| files))
    {
        Ok(files) => files,
        Err(e) => return fail(&e),
    };
    let mut taken = Vec::new();
    let entries: Vec<Entry> = files
        .into_iter()
        .map(|file| {
            let loaded = Scenario::from_file(&file);
            let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
            let base = loaded
                .as_ref()
                .map_or(stem.unwrap_or_default(), |s| s.name.clone());
            let name = unique_name(&folder_name(&base), &mut taken);
            let state = loaded.and_then(|s| {
                let prepared = Prepared::new(s, args)?;
                check_writable(&out.join(&name))?;
                Ok(prepared)
            });
            if let Err(e) = &state {
                eprintln!("trajswarm: {name} ({}): {e}", file.display());
            }
            Entry { name, file, state }
        })
        .collect();
    let started = Instant::now();
    let planned = match plan_together(&entries, interrupt) {
        Ok(p) => p,
        Err(e) => return fail(&e),
    };
    let seconds = started.elapsed().as_secs_f64();
    let mut planned = planned.into_iter();
    let mut csv = format!("{SUMMARY_HEADER}\n");
    let mut stdout = std::io::stdout().lock();
    let (mut failed, mut stopped) = (false, false);
    for entry in entries {
        let dir = out.join(&entry.name);
        let written = entry.state.and_then(|prepared| {
            let p = planned.next().expect("one run per prepared scenario")?;
            let outcome = prepared.outcome(p, seconds, BACKEND_CHOICE.into())?;
            let pictures = prepared
                .drawing
                .then(|| prepared.pictures(Vec::new(), args));
            save(&dir, &outcome, pictures.as_ref())?;
            Ok(outcome)
        });
        let line = summary_line(&entry.name, written.as_ref());
        match &written {
            Ok(o) if o.front.feasible_count == 0 => {
                eprintln!("trajswarm: {}: planned nothing feasible", entry.name);
                failed = true;
            }
            Ok(o) => stopped |= o.front.run.interrupted == Some(true),
            Err(e) => {
                eprintln!("trajswarm: {} ({}): {e}", entry.name, entry.file.display());
                failed = true;
            }
        }
        if let Ok(o) = &written {
            let (n, f) = (o.front.front_size, o.front.feasible_count);
            let _ = writeln!(
                stdout,
                "{}: front {n} ({f} feasible); wrote {}",
                entry.name,
                dir.display()
            );
        }
        csv.push_str(&line);
        csv.push('\n');
    }
    let path = out.join("summary.csv");
    if let Err(e) = write_atomic(&path, csv.as_bytes()) {
        return fail(&e);
    }
    let _ = writeln!(stdout, "wrote {}", path.display());
    let _ = stdout.flush();
    if stopped {
        eprintln!("trajswarm: interrupted; the outputs hold the fronts so far");
        ExitCode::from(EXIT_INTERRUPTED)
    } else if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// Plans the prepared entries together on the CPU, stopping after the generation in which
/// `interrupt` is asked for; prints on stderr how many scenarios are done as that changes.
/// Returns one result per prepared entry, in order.
fn plan_together(
    entries: &[Entry],
    interrupt: &Interrupt,
) -> Result<Vec<Result<crate::planner::Planned>>> {
    let mut jobs = entries
        .iter()
        .filter_map(|e| e.state.as_ref().ok())
        .map(|p| {
            let evaluator = Capped::new(CpuEvaluator::new(&p.problem), p.caps.clone())?;
            Ok(Job {
                config: p.config.clone(),
                evaluator,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut done = 0;
    Ok(plan_many(&mut jobs, |g| {
        if g.finished != done {
            done = g.finished;
            eprintln!(
                "plan: {done}/{} scenarios done, {} evaluations",
                g.problems, g.evaluations
            );
        }
        // generation 0 is the initial swarm, as in a single run's history
        if interrupt.requested(g.generation - 1) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }))
}

/// Refuses the options that save, continue or repeat one run, and the GPU backend.
fn refuse_single_run_options(args: &PlanArgs) -> Result<()> {
    let refused = [
        (args.continuity.uses_checkpoints(), "--checkpoint/--resume"),
        (args.continuity.init().is_some(), "--init"),
        (args.log.is_some(), "--log"),
        (args.compare, "--compare"),
        (args.seeds > 1, "--seeds"),
    ];
    if let Some((_, option)) = refused.iter().find(|(given, _)| *given) {
        return Err(Error::invalid(
            *option,
            "serves one run; plan the scenarios one at a time to use it",
        ));
    }
    if args.backend == BackendKind::Gpu {
        return Err(Error::invalid(
            "--backend gpu",
            "several scenarios are planned together on the CPU; plan them one at a time on \
             the GPU",
        ));
    }
    Ok(())
}

/// The scenario files: the SCENARIO arguments, then DIR's `*.toml` files by name.
fn scenario_files(args: &PlanArgs) -> Result<Vec<PathBuf>> {
    let mut files = args.scenarios.clone();
    if let Some(dir) = &args.scenario_dir {
        let listing = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        let mut found = Vec::new();
        for item in listing {
            let path = item.map_err(|e| Error::io(dir, e))?.path();
            if path.extension().is_some_and(|x| x == "toml") && path.is_file() {
                found.push(path);
            }
        }
        if found.is_empty() {
            return Err(Error::invalid(
                "--scenarios",
                format!("{} holds no .toml file", dir.display()),
            ));
        }
        found.sort();
        files.extend(found);
    }
    Ok(files)
}

/// A folder name for a scenario named `name`: every character other than a letter, a digit,
/// `-`, `_` or `.` replaced by `_` (and `scenario` for an empty name or one of dots only).
fn folder_name(name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.chars().all(|c| c == '.') {
        "scenario".into()
    } else {
        clean
    }
}

/// `name`, or the first of `name-2`, `name-3`, … not in `taken`; added to `taken`.
fn unique_name(name: &str, taken: &mut Vec<String>) -> String {
    let chosen = std::iter::once(name.to_string())
        .chain((2..).map(|k| format!("{name}-{k}")))
        .find(|n| !taken.contains(n))
        .expect("an unused suffix");
    taken.push(chosen.clone());
    chosen
}

/// The `summary.csv` line of the scenario `name` (see [`SUMMARY_HEADER`]).
fn summary_line(name: &str, written: std::result::Result<&Outcome, &Error>) -> String {
    let mut line = csv_field(name);
    let o = match written {
        Ok(o) => o,
        Err(e) => {
            // one line per scenario: a message's lines (a TOML error's excerpt) joined
            let text = e.to_string();
            let message = text.lines().map(str::trim).collect::<Vec<_>>().join(" ");
            let _ = write!(line, ",failed,,,,,,,,{}", csv_field(&message));
            return line;
        }
    };
    let front = &o.front;
    let status = if front.feasible_count == 0 {
        "infeasible"
    } else if front.run.interrupted == Some(true) {
        "interrupted"
    } else {
        "ok"
    };
    let number = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let min_s1 = front
        .front
        .iter()
        .filter(|m| m.feasible != Some(false))
        .map(|m| m.objectives[0])
        .min_by(f64::total_cmp);
    let knee = front.select(&Method::Knee).ok();
    let knee_s = |i: usize| number(knee.as_ref().map(|c| front.front[c.index].objectives[i]));
    let _ = write!(
        line,
        ",{status},{},{},{},{},{},{},{},",
        front.front_size,
        front.feasible_count,
        number(min_s1),
        knee_s(0),
        knee_s(1),
        knee_s(2),
        number(front.hypervolume),
    );
    line
}

/// `text` as one CSV field: quoted, with its quotes doubled, when it holds a comma, a quote or
/// a line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clashing_names_get_suffixes_and_folders_safe_names() {
        let mut taken = Vec::new();
        let names: Vec<String> = ["ur5", "ur5", "z1", "ur5"]
            .iter()
            .map(|n| unique_name(n, &mut taken))
            .collect();
        assert_eq!(names, ["ur5", "ur5-2", "z1", "ur5-3"]);
        assert_eq!(folder_name("a/b c"), "a_b_c");
        assert_eq!(folder_name(".."), "scenario");
        assert_eq!(csv_field("a, \"b\""), "\"a, \"\"b\"\"\"");
    }
}
