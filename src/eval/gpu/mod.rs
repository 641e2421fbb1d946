//! The GPU backend: the whole swarm evaluated by WGSL compute shaders with wgpu, in float32.
//!
//! Per generation only the decision vectors (time intervals, f32) go up and only the
//! objectives and constraint values come back. Three stages, one kernel per file in
//! `shaders/` (each with `shaders/prelude.wgsl` prepended), run back to back in one submission:
//!
//! 1. `spline_solve.wgsl`, per particle: knots (eq. 36-38), collocation solve of the clamped
//!    quintic B-spline for every joint (one banded factorisation shared by the joints), per-span
//!    Taylor coefficients, objectives `S1 = T`, `S2`, `S3` (eq. 46-47) by Gauss–Legendre
//!    quadrature per span (exact).
//! 2. `sample_rne.wgsl`, per particle × knot span: `q, q̇, q̈` at `S + 1` samples of the span,
//!    Newton–Euler torques (eq. 24-32), span maxima of `|q|, |q̇|, |q̈|, |τ|` refined by a
//!    parabola through three samples.
//! 3. `reduce.wgsl`, per particle: maxima over spans → `g = max/limit − 1` (eq. 48).
//!
//! Nothing about a particular robot is written in a shader: links, gravity, limits and via
//! points live in buffers. Maxima: [`MAX_JOINTS`] joints, [`MAX_VIA`] via points.
//!
//! [`GpuContext`] owns the adapter, device and queue (created separately from the evaluator so
//! tests and benches can share one); [`GpuEvaluator`] owns the pipelines and buffers of one
//! problem.

mod context;
mod evaluator;
mod layout;
pub mod shaders;

pub use context::{GpuContext, describe, is_software};
pub use evaluator::GpuEvaluator;
pub use layout::{
    GpuLink, GpuParams, GpuProblemData, MAX_JOINTS, MAX_VIA, MIN_SAMPLES_PER_SPAN,
    SAMPLES_PER_SPAN_RANGE,
};
