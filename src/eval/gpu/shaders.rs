//! The WGSL sources of the four stages, each a complete module: the shared prelude (and, for
//! the stages that call Newton–Euler, `rne.wgsl` and `peaks.wgsl`; for the fit's solve,
//! `kinematic_maxima.wgsl`) prepended, as WGSL has no `#include`. naga validates each and
//! reads its memory layout (`tests/gpu_shaders.rs`).

/// Stage 1a, one invocation per particle: knots, the collocation matrix's banded LU factors
/// and the span derivative tables, into the fit buffer.
pub const SPLINE_FACTOR: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/spline_factor.wgsl")
);

/// Stage 1b, one invocation per (particle, joint): collocation solve, Taylor coefficients,
/// exact kinematic maxima and their constraint values, objectives summed over the joints.
pub const SPLINE_SOLVE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/kinematic_maxima.wgsl"),
    include_str!("../../../shaders/spline_solve.wgsl")
);

/// Stage 2, one workgroup per particle, one invocation per torque sample: Newton–Euler
/// torques, per-joint maxima and best sampled peaks by workgroup reductions, and the torque
/// error bound's candidate intervals.
pub const SAMPLE_RNE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/rne.wgsl"),
    include_str!("../../../shaders/peaks.wgsl"),
    include_str!("../../../shaders/sample_rne.wgsl")
);

/// Stage 3, per (particle, joint): torque refinement (parabolic polish, then the error bound's
/// branch and bound), torque constraint values.
pub const REFINE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/rne.wgsl"),
    include_str!("../../../shaders/peaks.wgsl"),
    include_str!("../../../shaders/refine.wgsl")
);

/// Stages, in dispatch order.
pub const STAGES: usize = 4;

/// All stages as `(name, source)`, in dispatch order.
pub const ALL: [(&str, &str); STAGES] = [
    ("spline_factor", SPLINE_FACTOR),
    ("spline_solve", SPLINE_SOLVE),
    ("sample_rne", SAMPLE_RNE),
    ("refine", REFINE),
];

/// Invocations per workgroup of every stage (WGSL `LANES`).
pub const LANES: u32 = 32;
