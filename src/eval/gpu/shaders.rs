//! The WGSL sources of the three stages, each with the shared prelude prepended (WGSL has no
//! `#include`). Each is a complete module that naga validates (`tests/gpu_shaders.rs`).

/// Stage 1, per particle: knots, collocation solve, Taylor coefficients, objectives.
pub const SPLINE_SOLVE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/spline_solve.wgsl")
);

/// Stage 2, per particle × knot span: samples, Newton–Euler torques, refined span maxima.
pub const SAMPLE_RNE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/sample_rne.wgsl")
);

/// Stage 3, per particle: maxima over spans → constraint values.
pub const REDUCE: &str = concat!(
    include_str!("../../../shaders/prelude.wgsl"),
    include_str!("../../../shaders/reduce.wgsl")
);

/// All stages as `(name, source)`, in dispatch order.
pub const ALL: [(&str, &str); 3] = [
    ("spline_solve", SPLINE_SOLVE),
    ("sample_rne", SAMPLE_RNE),
    ("reduce", REDUCE),
];

/// Threads per workgroup of every stage (WGSL `WORKGROUP`).
pub const WORKGROUP: u32 = 64;
