//! The WGSL sources of the three stages, each a complete module: the shared prelude (and, for
//! the stages that call Newton–Euler, `rne.wgsl` and `peaks.wgsl`) prepended, as WGSL has no
//! `#include`. naga validates each and reads its memory layout (`tests/gpu_shaders.rs`).

/// Stage 1, per particle: knots, collocation solve, Taylor coefficients, objectives.
pub const SPLINE_SOLVE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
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
/// branch and bound), exact kinematic maxima, constraint values.
pub const REFINE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/rne.wgsl"),
    include_str!("../../../shaders/peaks.wgsl"),
    include_str!("../../../shaders/refine.wgsl")
);

/// All stages as `(name, source)`, in dispatch order.
pub const ALL: [(&str, &str); 3] = [
    ("spline_solve", SPLINE_SOLVE),
    ("sample_rne", SAMPLE_RNE),
    ("refine", REFINE),
];

/// Invocations per workgroup of every stage (WGSL `LANES`).
pub const LANES: u32 = 32;
