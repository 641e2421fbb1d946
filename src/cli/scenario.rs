//! `trajswarm scenario show [SCENARIO]`: prints the built-in paper scenario (with its comments,
//! a starting point for your own), or a scenario file as resolved (via points in joint space,
//! every default written out), which loads back to the same scenario.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Subcommand;

use super::fail;
use crate::scenario::{PAPER_TOML, Scenario};

/// `trajswarm scenario …`.
#[derive(Subcommand)]
pub enum ScenarioCommand {
    /// Print the paper scenario (no argument) or a scenario file as resolved.
    Show {
        /// Scenario TOML file.
        scenario: Option<PathBuf>,
    },
}

/// Runs `trajswarm scenario …`.
pub fn run(cmd: &ScenarioCommand) -> ExitCode {
    match cmd {
        ScenarioCommand::Show { scenario: None } => {
            print!("{PAPER_TOML}");
            ExitCode::SUCCESS
        }
        ScenarioCommand::Show {
            scenario: Some(path),
        } => match Scenario::from_file(path) {
            Ok(s) => {
                print!("{}", s.to_toml());
                ExitCode::SUCCESS
            }
            Err(e) => fail(&e),
        },
    }
}
