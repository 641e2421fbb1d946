//! The `trajswarm` command line: one module per subcommand (or family of subcommands).

mod bench;
mod checkpointing;
mod eval;
mod export;
mod interrupt;
mod jsonl;
mod plan;
mod plan_checks;
mod progress;
mod robot_tools;
mod scenario;
mod select;
mod summary;
mod warm_start;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Multi-objective trajectory planning for robot arms (Wang et al., Sensors 2024, 24, 7663).
#[derive(Parser)]
#[command(name = "trajswarm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Forward kinematics, JSON Lines: {"q":[..]} -> {"T":[[..] x4]} (end frame in the base, rows).
    Fk(robot_tools::RobotArgs),
    /// Inverse kinematics (Pieper closed form or numerical), JSON Lines: {"T":[[..] x4]} -> {"solutions":[[..],..]}.
    Ik(robot_tools::RobotArgs),
    /// Inverse dynamics (Newton–Euler), JSON Lines: {"q":[..],"qd":[..],"qdd":[..]} -> {"tau":[..]} [N·m].
    Rne(robot_tools::RobotArgs),
    /// Evaluate trajectories of a scenario, JSON Lines: {"times":[..]} or {"dt":[..]} (optional
    /// "via") -> {"objectives":[S1,S2,S3],"feasible":..,"ratios":{..}}; or one with --times/--dt.
    Eval(eval::EvalArgs),
    /// Optimise a scenario (default: the paper's) or a benchmark problem (--problem) with the
    /// MOPSO; writes front.json, front.csv and history.csv and prints a summary.
    Plan(plan::PlanArgs),
    /// Evaluations per second of the CPU and GPU backends at several swarm sizes, and the
    /// share of a generation spent in the archive update.
    Bench(bench::BenchArgs),
    /// Scenario files: `scenario show` prints the paper scenario as a starting point.
    #[command(subcommand)]
    Scenario(scenario::ScenarioCommand),
    /// Choose one solution of a front file: knee, weighted, ideal (TOPSIS) or constrained.
    Select(select::SelectCmd),
    /// Sample a trajectory at a control rate and write t, q, qd, qdd, qddd, tau (CSV or JSON).
    Export(export::ExportCmd),
}

/// Parses the command line, runs the subcommand, and turns an error into a message on stderr
/// and a non-zero exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Fk(args) => robot_tools::fk(&args),
        Command::Ik(args) => robot_tools::ik(&args),
        Command::Rne(args) => robot_tools::rne_tool(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Plan(args) => plan::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Scenario(cmd) => scenario::run(&cmd),
        Command::Select(args) => select::run(&args),
        Command::Export(args) => export::run(&args),
    }
}

/// Prints `err` on stderr as `trajswarm: ...`, followed by those of its causes that its own
/// message does not already include, and returns exit status 1.
fn fail(err: &crate::Error) -> ExitCode {
    let mut text = err.to_string();
    eprintln!("trajswarm: {text}");
    let mut source = std::error::Error::source(err);
    while let Some(s) = source {
        let cause = s.to_string();
        if !text.contains(&cause) {
            eprintln!("  caused by: {cause}");
            text.push_str(&cause);
        }
        source = s.source();
    }
    ExitCode::FAILURE
}
