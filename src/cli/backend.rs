//! Choosing the evaluator backend: the one place where `--backend` becomes an [`Evaluator`].
//!
//! The GPU evaluator is wired in here (and only here) once it exists.

use clap::ValueEnum;

use crate::error::{Error, Result};
use crate::eval::{CpuEvaluator, Evaluator};
use crate::problem::Problem;
use crate::problem::trajectory::TrajectoryProblem;

/// Which evaluator runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// float64 on the CPU.
    Cpu,
    /// The wgpu backend.
    Gpu,
    /// The GPU if one is usable, else the CPU.
    Auto,
}

/// The evaluator for a trajectory problem.
pub fn trajectory_evaluator(
    backend: Backend,
    problem: &TrajectoryProblem,
) -> Result<Box<dyn Evaluator + '_>> {
    match backend {
        Backend::Cpu | Backend::Auto => Ok(Box::new(CpuEvaluator::new(problem))),
        Backend::Gpu => Err(Error::Gpu {
            reason: "the GPU backend is not built yet; use --backend cpu".into(),
        }),
    }
}

/// The evaluator for a benchmark problem (ZDT, DTLZ): always the CPU.
pub fn benchmark_evaluator<P: Problem>(
    backend: Backend,
    problem: &P,
) -> Result<Box<dyn Evaluator + '_>> {
    match backend {
        Backend::Cpu | Backend::Auto => Ok(Box::new(CpuEvaluator::new(problem))),
        Backend::Gpu => Err(Error::invalid(
            "--backend",
            format!(
                "gpu evaluates trajectory problems only, not {}",
                problem.name()
            ),
        )),
    }
}
