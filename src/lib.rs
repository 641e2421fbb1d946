#![doc = include_str!("../README.md")]

pub mod cli;
pub mod error;
pub mod eval;
pub mod indicators;
pub mod mopso;
pub mod problem;
pub mod robot;

pub use error::{Error, Result};
