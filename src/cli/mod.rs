//! The `trajswarm` command line: one module per subcommand (or family of subcommands).

mod jsonl;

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
enum Command {}

/// Parses the command line, runs the subcommand, and turns an error into a message on stderr
/// and a non-zero exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {}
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
