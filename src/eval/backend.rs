//! Backend choice, in one place: [`select_backend`] turns a [`BackendKind`] (`--backend`) and
//! a trajectory problem into an evaluator and a one-line reason saying which backend runs and
//! why.

use crate::error::{Error, Result};
use crate::eval::{CpuEvaluator, Evaluator};
use crate::problem::trajectory::TrajectoryProblem;

/// Which evaluator to run (`--backend`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendKind {
    /// float64 on the CPU (rayon over particles).
    Cpu,
    /// float32 WGSL compute shaders through wgpu; an error when no adapter exists.
    Gpu,
    /// The GPU when a hardware adapter offering what the shaders need exists, else the CPU.
    /// A software adapter (Mesa lavapipe/llvmpipe) counts as none: on the same cores the CPU
    /// evaluator is faster.
    #[default]
    Auto,
}

/// An evaluator and why it was chosen.
pub struct Selected<'p> {
    /// The evaluator.
    pub evaluator: Box<dyn Evaluator + 'p>,
    /// One line: which backend runs and why.
    pub reason: String,
    /// Whether the GPU backend was chosen.
    pub on_gpu: bool,
}

/// Chooses and builds the evaluator for `problem` (see [`BackendKind`]).
///
/// Errors: `Gpu` without an adapter (or without the `gpu` cargo feature), or when the GPU
/// fails to set up, names the cause; `Auto` never fails for want of a GPU.
pub fn select_backend(kind: BackendKind, problem: &TrajectoryProblem) -> Result<Selected<'_>> {
    let cpu = |why: String| Selected {
        evaluator: Box::new(CpuEvaluator::new(problem)),
        reason: format!("backend: cpu ({why})"),
        on_gpu: false,
    };
    match kind {
        BackendKind::Cpu => Ok(cpu("--backend cpu".into())),
        BackendKind::Gpu => gpu(problem, false),
        BackendKind::Auto => gpu(problem, true).or_else(|e| Ok(cpu(format!("auto: {e}")))),
    }
}

#[cfg(feature = "gpu")]
fn gpu(problem: &TrajectoryProblem, auto: bool) -> Result<Selected<'_>> {
    use std::sync::Arc;

    use super::gpu::{GpuContext, GpuEvaluator};
    let adapter = GpuContext::request_adapter()?;
    let info = adapter.get_info();
    if auto && super::gpu::is_software(&info) {
        return Err(Error::Gpu {
            reason: format!(
                "only a software adapter, {}; the CPU evaluator is faster on the same cores \
                 (use --backend gpu to run it anyway)",
                super::gpu::describe(&info)
            ),
        });
    }
    let ctx = Arc::new(GpuContext::from_adapter(adapter)?);
    let evaluator = GpuEvaluator::for_problem(ctx, problem)?;
    let reason = format!(
        "backend: {} ({})",
        evaluator.backend(),
        if auto {
            "auto: a GPU adapter offers what the shaders need"
        } else {
            "--backend gpu"
        }
    );
    Ok(Selected {
        evaluator: Box::new(evaluator),
        reason,
        on_gpu: true,
    })
}

#[cfg(not(feature = "gpu"))]
fn gpu(_problem: &TrajectoryProblem, _auto: bool) -> Result<Selected<'_>> {
    Err(Error::Gpu {
        reason: "this build has no GPU backend (cargo feature `gpu` is off)".into(),
    })
}
