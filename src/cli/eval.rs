//! `trajswarm eval [SCENARIO] [--backend cpu|gpu|auto] [--table] [--times …|--dt …]`: evaluates
//! trajectories of a scenario (default: the paper's).
//!
//! JSON Lines on stdin (see [`super::jsonl`] for the error handling), one answer per line:
//! in `{"times":[t_0,…,t_m]}` or `{"dt":[Δt_1,…,Δt_m]}` \[s\], optionally with
//! `"via":[[q per joint],…]` (`m + 1` rows \[rad\]) replacing the scenario's via points; out
//! `{"objectives":[S1,S2,S3],"feasible":bool,"ratios":{"angle":[…],"velocity":[…],
//! "acceleration":[…],"jerk":[…],"torque":[…]}}` (ratio = max |x| / limit per joint; the
//! angle's `max |q - centre| / half-range` of its range, the jerk's 0 when unlimited).
//!
//! With `--times` or `--dt` one trajectory is taken from the command line instead; `--table`
//! prints it as a readable table.
//!
//! The backend is chosen by [`crate::eval::select_backend`] (its reason goes to stderr). Lines
//! are answered in batches of up to [`jsonl::BATCH`] ([`jsonl::run_batched`]): the lines of a
//! batch that use the scenario's via points are evaluated as one swarm by the batch evaluator
//! (the CPU's float64 lanes, or the GPU's float32), whose objectives and constraint values give
//! the answer (ratio = g + 1). One trajectory on the command line (`--times`, `--dt`) is
//! answered on the CPU from [`TrajectoryProblem::evaluate_details`]. A result that is not finite
//! (an overflow) is an error for its line on either backend. `--table` needs the CPU's details (times of the maxima): with `--backend auto` it
//! uses the CPU, with `--backend gpu` it is an error.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use serde::Deserialize;
use serde_json::{Value, json};

use super::{fail, jsonl};
use crate::error::{Error, Result};
use crate::eval::{BackendKind, Evaluations, Selected, select_backend};
use crate::front_file::Ratios;
use crate::problem::trajectory::{CATEGORIES, TrajectoryDetails, TrajectoryProblem};
use crate::report::joint_labels::{has_default_name, joint_label};
use crate::scenario::Scenario;

/// Arguments of `trajswarm eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// Scenario TOML file; default: the built-in paper scenario.
    scenario: Option<PathBuf>,
    /// Evaluator backend.
    #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
    backend: BackendKind,
    /// Via times t_0,…,t_m \[s\] of one trajectory (instead of reading stdin).
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        conflicts_with = "dt"
    )]
    times: Option<Vec<f64>>,
    /// Time intervals Δt_1,…,Δt_m \[s\] of one trajectory (instead of reading stdin).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    dt: Option<Vec<f64>>,
    /// Print the trajectory given by --times/--dt as a readable table.
    #[arg(long)]
    table: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvalRequest {
    times: Option<Vec<f64>>,
    dt: Option<Vec<f64>>,
    via: Option<Vec<Vec<f64>>>,
}

/// Runs `trajswarm eval`.
pub fn run(args: &EvalArgs) -> ExitCode {
    match prepare(args) {
        Err(e) => fail(&e),
        Ok((scenario, problem)) => {
            let kind = if args.table && args.backend == BackendKind::Auto {
                BackendKind::Cpu
            } else {
                args.backend
            };
            match select_backend(kind, &problem) {
                Err(e) => fail(&e),
                Ok(selected) if !selected.on_gpu && (args.times.is_some() || args.dt.is_some()) => {
                    eprintln!("trajswarm: {}", selected.reason);
                    drop(selected);
                    run_cpu(args, &scenario, &problem)
                }
                Ok(mut selected) => {
                    eprintln!("trajswarm: {}", selected.reason);
                    run_batch(args, kind, &problem, &mut selected)
                }
            }
        }
    }
}

/// Answers with the batch evaluator (the CPU's or the GPU's, as for `plan`): the lines of a
/// batch on the scenario's via points are one swarm; a line with its own `via` is a swarm of
/// one on its own problem.
fn run_batch(
    args: &EvalArgs,
    kind: BackendKind,
    problem: &TrajectoryProblem,
    selected: &mut Selected<'_>,
) -> ExitCode {
    let gpu = selected.on_gpu;
    // A line with its own via points: a swarm of one on its own problem.
    let with_via = |req: &EvalRequest, via: &[Vec<f64>]| -> Result<Value> {
        let replaced = problem.with_via(via.to_vec())?;
        let dt = request_dt(&replaced, req, gpu)?;
        let mut other = select_backend(kind, &replaced)?;
        batch_answers(&replaced, &mut other, &dt).remove(0)
    };
    match (&args.times, &args.dt) {
        (None, None) => jsonl::run_batched(stdin(), std::io::stdout().lock(), |batch| {
            let mut replies: Vec<Option<Result<Value>>> = Vec::with_capacity(batch.len());
            let (mut xs, mut rows) = (Vec::new(), Vec::new());
            for request in batch {
                let reply = request.and_then(|req: EvalRequest| match &req.via {
                    None => request_dt(problem, &req, gpu).map(|dt| {
                        xs.extend(dt);
                        rows.push(replies.len());
                        None
                    }),
                    Some(via) => Ok(Some(with_via(&req, via))),
                });
                replies.push(reply.transpose().map(|r| r.and_then(|v| v)));
            }
            if !rows.is_empty() {
                for (row, reply) in rows.into_iter().zip(batch_answers(problem, selected, &xs)) {
                    replies[row] = Some(reply);
                }
            }
            replies.into_iter().flatten().collect()
        }),
        (times, dt) => {
            let req = EvalRequest {
                times: times.clone(),
                dt: dt.clone(),
                via: None,
            };
            let reply = request_dt(problem, &req, gpu)
                .and_then(|dt| batch_answers(problem, selected, &dt).remove(0));
            match reply {
                Ok(v) => {
                    println!("{v}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(&e),
            }
        }
    }
}

/// The time intervals of a request for the batch evaluator: checked like the CPU path does,
/// and for the `gpu` within the float32 range.
fn request_dt(problem: &TrajectoryProblem, req: &EvalRequest, gpu: bool) -> Result<Vec<f64>> {
    let m = problem.n_intervals();
    match (&req.times, &req.dt) {
        (Some(times), None) => {
            jsonl::finite_vec("times", times, m + 1)?;
            if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
                return Err(Error::invalid(
                    format!("times[{k}]"),
                    format!(
                        "via times must increase, got {:?} after {:?}",
                        times[k],
                        times[k - 1]
                    ),
                ));
            }
            let dt: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
            problem.times_from_dt(&dt)?;
            Ok(dt)
        }
        (None, Some(dt)) => {
            jsonl::finite_vec("dt", dt, m)?;
            problem.times_from_dt(dt)?;
            Ok(dt.clone())
        }
        _ => Err(Error::invalid(
            "request",
            "give exactly one of \"times\" and \"dt\"",
        )),
    }
    .and_then(|dt| {
        // The batch evaluator is the GPU's (float32): a wider interval would fail the batch.
        match dt.iter().position(|d| gpu && *d > f64::from(f32::MAX)) {
            Some(j) => Err(Error::invalid(
                format!("dt[{j}]"),
                format!(
                    "{:?} s is beyond the float32 range of the GPU backend",
                    dt[j]
                ),
            )),
            None => Ok(dt),
        }
    })
}

/// The trajectories with intervals `xs` (`rows × m`, each checked by [`request_dt`]) through
/// the batch evaluator as one swarm, answered in the CPU path's JSON shape, one result per row.
/// A row whose values are not all finite is an error.
fn batch_answers(
    problem: &TrajectoryProblem,
    selected: &mut Selected<'_>,
    xs: &[f64],
) -> Vec<Result<Value>> {
    let (m, n) = (problem.n_intervals(), problem.n_joints());
    let rows = xs.len() / m;
    let mut out = Evaluations::default();
    if let Err(e) = selected.evaluator.evaluate(xs, &mut out) {
        let text = e.to_string();
        return (0..rows)
            .map(|_| Err(Error::invalid("evaluation", text.clone())))
            .collect();
    }
    let c = out.constraints.len() / rows.max(1);
    (0..rows)
        .map(|r| {
            let objectives = &out.objectives[r * 3..(r + 1) * 3];
            let g = &out.constraints[r * c..(r + 1) * c];
            jsonl::finite_result("objectives", objectives)?;
            jsonl::finite_result("constraints", g)?;
            let ratios: [Vec<f64>; 5] =
                std::array::from_fn(|k| g[k * n..(k + 1) * n].iter().map(|g| g + 1.0).collect());
            Ok(json!({
                "objectives": objectives,
                "feasible": g.iter().all(|&g| g <= 0.0),
                "ratios": Ratios::from(ratios),
            }))
        })
        .collect()
}

/// Standard input for the JSON Lines loop (read on its own thread).
fn stdin() -> std::io::BufReader<std::io::Stdin> {
    std::io::BufReader::new(std::io::stdin())
}

/// Answers one trajectory of the command line with the CPU's details.
fn run_cpu(args: &EvalArgs, scenario: &Scenario, problem: &TrajectoryProblem) -> ExitCode {
    let req = EvalRequest {
        times: args.times.clone(),
        dt: args.dt.clone(),
        via: None,
    };
    let result = evaluate(problem, &req).map(|d| {
        if args.table {
            table(scenario, problem, &d)
        } else {
            to_json(&d).to_string()
        }
    });
    match result {
        Ok(text) => {
            println!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

fn prepare(args: &EvalArgs) -> Result<(Scenario, TrajectoryProblem)> {
    if args.table && args.times.is_none() && args.dt.is_none() {
        return Err(Error::invalid(
            "--table",
            "needs one trajectory on the command line (--times or --dt)",
        ));
    }
    if args.table && args.backend == BackendKind::Gpu {
        return Err(Error::invalid(
            "--table",
            "needs the CPU evaluator's details (times of the maxima); use --backend cpu or auto",
        ));
    }
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let problem = scenario.problem()?;
    Ok((scenario, problem))
}

/// A request in detail on the CPU.
fn evaluate(problem: &TrajectoryProblem, req: &EvalRequest) -> Result<TrajectoryDetails> {
    let m = problem.n_intervals();
    match (&req.times, &req.dt) {
        (Some(times), None) => {
            jsonl::finite_vec("times", times, m + 1)?;
            problem.evaluate_times(times)
        }
        (None, Some(dt)) => {
            jsonl::finite_vec("dt", dt, m)?;
            problem.evaluate_details(dt)
        }
        _ => Err(Error::invalid(
            "request",
            "give exactly one of \"times\" and \"dt\"",
        )),
    }
}

fn to_json(d: &TrajectoryDetails) -> Value {
    json!({
        "objectives": d.objectives.as_array(),
        "feasible": d.feasible,
        "ratios": Ratios::from(d.ratios.clone()),
    })
}

fn table(scenario: &Scenario, problem: &TrajectoryProblem, d: &TrajectoryDetails) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let o = &d.objectives;
    let n = problem.n_joints();
    let times: Vec<String> = d.times.iter().map(|t| format!("{t:.4}")).collect();
    let _ = writeln!(
        s,
        "scenario {} ({}, {n} joints, {} intervals)",
        scenario.name,
        problem.robot().name,
        problem.n_intervals()
    );
    let _ = writeln!(s, "times [s]: {}", times.join(", "));
    let _ = writeln!(
        s,
        "S1 = {:.6} s   S2 = {:.6} rad/s²   S3 = {:.6} rad/s³",
        o.s1, o.s2, o.s3
    );
    let _ = writeln!(s, "feasible: {}", if d.feasible { "yes" } else { "NO" });
    let _ = writeln!(
        s,
        "\nratio = max |x| / limit (> 1 violates the limit; angle: max |q - centre| / \
         half-range of [lower, upper]; jerk: 0 when unlimited)"
    );
    // A name column when a joint has a name of its own (none for a robot without names).
    let names = problem.robot().joint_names();
    let named = names
        .iter()
        .enumerate()
        .any(|(j, n)| !has_default_name(j, n));
    let width = names.iter().map(|n| n.chars().count()).fold(4, usize::max);
    let name_cell = |name: &str| {
        if named {
            format!(" {name:<width$}")
        } else {
            String::new()
        }
    };
    // Column widths: the category name's, at least 9, plus the violation mark.
    let widths = CATEGORIES.map(|c| c.len().max(9));
    let _ = write!(s, "{:>5}{}", "joint", name_cell("name"));
    for (c, w) in CATEGORIES.iter().zip(widths) {
        let _ = write!(s, " {c:>0$}", w + 1);
    }
    for (j, name) in names.iter().enumerate() {
        let _ = write!(s, "\n{:>5}{}", j + 1, name_cell(name));
        for (r, w) in d.ratios.iter().zip(widths) {
            let mark = if r[j] > 1.0 { "*" } else { " " };
            let _ = write!(s, " {:>w$.4}{mark}", r[j]);
        }
    }
    s.push('\n');
    let maxima = [
        &d.kinematic.angle,
        &d.kinematic.velocity,
        &d.kinematic.acceleration,
        &d.kinematic.jerk,
        &d.torque,
    ];
    let (mut best_c, mut best_j) = (0, 0);
    for c in 0..CATEGORIES.len() {
        for j in 0..n {
            if d.ratios[c][j] > d.ratios[best_c][best_j] {
                (best_c, best_j) = (c, j);
            }
        }
    }
    let _ = write!(
        s,
        "\ntightest: {} of {} (ratio {:.4}, |x| = {:.6} at t = {:.4} s)",
        CATEGORIES[best_c],
        joint_label(best_j, names[best_j]),
        d.ratios[best_c][best_j],
        maxima[best_c].max_abs[best_j],
        maxima[best_c].t_at[best_j]
    );
    s
}
