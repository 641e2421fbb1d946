//! The `trajswarm` command line: one module per subcommand (or family of subcommands).

mod bench;
mod eval;
mod jsonl;
mod robot_tools;
mod scenario;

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
    /// Inverse kinematics (Pieper closed form), JSON Lines: {"T":[[..] x4]} -> {"solutions":[[..],..]}.
    Ik(robot_tools::RobotArgs),
    /// Inverse dynamics (Newton–Euler), JSON Lines: {"q":[..],"qd":[..],"qdd":[..]} -> {"tau":[..]} [N·m].
    Rne(robot_tools::RobotArgs),
    /// Evaluate trajectories of a scenario, JSON Lines: {"times":[..]} or {"dt":[..]} (optional
    /// "via") -> {"objectives":[S1,S2,S3],"feasible":..,"ratios":{..}}; or one with --times/--dt.
    Eval(eval::EvalArgs),
    /// Evaluations per second of the CPU and GPU backends at several swarm sizes, and the
    /// share of a generation spent in the archive update.
    Bench(bench::BenchArgs),
    /// Scenario files: `scenario show` prints the paper scenario as a starting point.
    #[command(subcommand)]
    Scenario(scenario::ScenarioCommand),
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
        Command::Bench(args) => bench::run(&args),
        Command::Scenario(cmd) => scenario::run(&cmd),
    }
}

/// Prints `err` (with its causes) on stderr as `trajswarm: ...` and returns exit status 1.
#[allow(dead_code)]
fn fail(err: &crate::Error) -> ExitCode {
    eprintln!("trajswarm: {err}");
    let mut source = std::error::Error::source(err);
    while let Some(s) = source {
        eprintln!("  caused by: {s}");
        source = s.source();
    }
    ExitCode::FAILURE
}
