#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod checkpoint;
#[cfg(feature = "cli")]
pub mod cli;
pub mod error;
pub mod eval;
pub mod f64_bits;
pub mod front_file;
pub mod indicators;
pub mod maxima;
pub mod mopso;
pub mod output_dir;
pub mod pareto;
pub mod planner;
pub mod problem;
pub mod refine;
pub mod report;
pub mod robot;
pub mod run_files;
pub mod scenario;
pub mod stats;
pub mod trajectory;

pub use error::{Error, Result};
pub use front_file::Front;
