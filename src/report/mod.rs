//! Results a person can look at: pictures ([`plot`]), choosing one solution from a front
//! ([`select`]), and a chosen trajectory sampled at a control rate ([`samples`], [`export`]).

pub mod export;
pub mod figures;
pub mod front_file;
pub mod output_dir;
pub mod paper;
pub mod plot;
pub mod run_report;
pub mod samples;
pub mod select;
