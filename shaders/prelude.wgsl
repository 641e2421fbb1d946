// Shared prelude of the GPU trajectory evaluator (concatenated in front of every stage by
// src/eval/gpu/shaders.rs; WGSL has no #include).
//
// Keep in sync with src/eval/gpu/layout.rs: `Params`, `Link` and the constants below have
// Rust twins (`GpuParams`, `GpuLink`, `MAX_JOINTS`, `MAX_VIA`); a test checks the sizes by naga
// reflection.
//
// Pipeline per generation (one kernel per file, in this order):
//   spline_solve.wgsl  per particle:        knots from dt, collocation solve, per-span Taylor
//                                           coefficients, objectives S1..S3 (eq. 46-47)
//   sample_rne.wgsl    per particle x span: q, qd, qdd at the samples, Newton-Euler torques,
//                                           refined per-span maxima of |q|,|qd|,|qdd|,|tau|
//   reduce.wgsl        per particle:        maxima over spans -> g = max/limit - 1 (eq. 48)

/// Most joints a robot may have (private arrays are sized by it).
const MAX_JOINTS: u32 = 8u;
/// Most via points (m + 1); m = MAX_VIA - 1 time intervals.
const MAX_VIA: u32 = 32u;
/// Most spline control points: m + 5.
const MAX_CTRL: u32 = 36u;
/// Most unknowns of the collocation system: m - 1.
const MAX_UNKNOWNS: u32 = 30u;
/// Threads per workgroup of every stage.
const WORKGROUP: u32 = 64u;

/// Problem sizes and gravity. Twin: `GpuParams`.
struct Params {
    /// Joints n (1..=MAX_JOINTS).
    n_joints: u32,
    /// Time intervals m = via points - 1 (1..MAX_VIA).
    n_spans: u32,
    /// Sample intervals per knot span for the maxima (samples at tau = k / S, k = 0..=S).
    samples_per_span: u32,
    /// Floats per (particle, span) in the coefficient buffer: 1 + 6 n.
    coeff_stride: u32,
    /// Gravity in the base frame [m/s^2] (w unused).
    gravity: vec4<f32>,
}

/// One link in modified DH with its inertial parameters, all in frame {i}. Twin: `GpuLink`.
struct Link {
    /// cos(alpha_{i-1}), sin(alpha_{i-1}), a_{i-1} [m], d_i [m].
    dh: vec4<f32>,
    /// theta offset [rad], mass [kg], armature G^2 Jm [kg m^2] (0 when not modelled), unused.
    offset_mass: vec4<f32>,
    /// Centre of mass [m] (w unused).
    com: vec4<f32>,
    /// Ixx, Iyy, Izz about the centre of mass [kg m^2] (w unused).
    inertia_diag: vec4<f32>,
    /// Ixy, Iyz, Ixz [kg m^2] (w unused).
    inertia_off: vec4<f32>,
}

/// Floats per particle in the output: 3 objectives then 4 n constraint values.
fn out_stride(n: u32) -> u32 {
    return 3u + 4u * n;
}

/// Floats per (particle, span) in the partial-maxima buffer.
fn partial_stride(n: u32) -> u32 {
    return 4u * n;
}
