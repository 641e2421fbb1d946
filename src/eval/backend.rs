//! Backend choice, in one place: [`select_backend`] turns a [`BackendKind`] (`--backend`) and
//! a trajectory problem into an evaluator and a one-line reason saying which backend runs and
//! why.

use std::borrow::Borrow;

use crate::error::{Error, Result};
use crate::eval::{CpuEvaluator, Evaluator};
use crate::problem::Problem;
use crate::problem::trajectory::TrajectoryProblem;

/// Which evaluator to run (`--backend`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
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
    /// The evaluator (`Send`: a caller may run it on another thread, e.g. with a language
    /// binding's interpreter lock released).
    pub evaluator: Box<dyn Evaluator + Send + 'p>,
    /// One line: which backend runs and why.
    pub reason: String,
    /// Whether the GPU backend was chosen.
    pub on_gpu: bool,
}

/// Chooses and builds the evaluator for `problem` (see [`BackendKind`]): a borrowed
/// `&TrajectoryProblem`, or an owned one (by value or `Arc`, for a long-lived service or a
/// language binding: the evaluator then owns it, and `Selected<'static>` follows).
///
/// Errors: `Gpu` without an adapter (or without the `gpu` cargo feature), or when the GPU
/// fails to set up, names the cause; `Auto` never fails for want of a GPU.
pub fn select_backend<'p, P>(kind: BackendKind, problem: P) -> Result<Selected<'p>>
where
    P: Problem + Borrow<TrajectoryProblem> + Send + 'p,
{
    let cpu = |problem: P, why: String| Selected {
        evaluator: Box::new(CpuEvaluator::new(problem)),
        reason: format!("backend: cpu ({why})"),
        on_gpu: false,
    };
    match kind {
        BackendKind::Cpu => Ok(cpu(problem, "--backend cpu".into())),
        BackendKind::Gpu => gpu(problem.borrow(), false),
        BackendKind::Auto => match gpu(problem.borrow(), true) {
            Ok(selected) => Ok(selected),
            Err(e) => Ok(cpu(problem, format!("auto: {e}"))),
        },
    }
}

#[cfg(feature = "gpu")]
fn gpu(problem: &TrajectoryProblem, auto: bool) -> Result<Selected<'static>> {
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
fn gpu(_problem: &TrajectoryProblem, _auto: bool) -> Result<Selected<'static>> {
    Err(Error::Gpu {
        reason: "this build has no GPU backend (cargo feature `gpu` is off)".into(),
    })
}

/// A private runtime directory given to the GPU adapter probe; removed when dropped.
///
/// Why: Mesa's Vulkan device-selection layer connects to a Wayland display while the adapter
/// list is enumerated (wgpu enables every surface extension), and libwayland prints `error:
/// XDG_RUNTIME_DIR is invalid or not set in the environment.` on stderr when that variable is
/// unset or not an absolute path. The probe needs no display; the message only alarms a reader.
/// An absolute path quiets it (the connection then fails silently, as it does on any machine
/// without a compositor). The variable is the only switch libwayland offers, and
/// `NODEVICE_SELECT=1` would change the driver's device order, so the variable it is.
#[cfg(all(feature = "gpu", unix))]
#[derive(Debug)]
pub struct ProbeRuntimeDir(std::path::PathBuf);

#[cfg(all(feature = "gpu", unix))]
impl Drop for ProbeRuntimeDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Sets `XDG_RUNTIME_DIR` to a new private (mode 0700) directory under the system temporary
/// folder when the variable is unset or not an absolute path (libwayland's own test), so that
/// the adapter probe prints nothing (see [`ProbeRuntimeDir`]). A valid value is left alone, and
/// so is the environment if no directory can be made. Returns the directory's guard.
///
/// # Safety
///
/// Changes the process environment: call it before any other thread exists (at the start of
/// `main`), as [`std::env::set_var`] requires.
#[cfg(all(feature = "gpu", unix))]
pub unsafe fn quiet_adapter_probe() -> Option<ProbeRuntimeDir> {
    use std::os::unix::fs::DirBuilderExt;
    let valid =
        std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|v| std::path::Path::new(&v).is_absolute());
    if valid {
        return None;
    }
    let base = std::env::temp_dir();
    if !base.is_absolute() {
        return None;
    }
    let dir = (0..16).find_map(|k| {
        let dir = base.join(format!("trajswarm-runtime-{}-{k}", std::process::id()));
        let made = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        made.ok().map(|_| dir)
    })?;
    // Safety: the caller guarantees that no other thread reads or writes the environment.
    unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    Some(ProbeRuntimeDir(dir))
}
