//! Problem data as the shaders see them: `#[repr(C)]` + [`bytemuck::Pod`] twins of the WGSL
//! structs, and [`GpuProblemData`], which builds them from a robot, its via points and the
//! sample density.
//!
//! Keep in sync with `shaders/prelude.wgsl` (`Params`, `Link`, `Limits`, `MAX_JOINTS`,
//! `MAX_VIA`):
//! `tests/gpu_shaders.rs` checks the WGSL sizes against [`size_of`] by naga reflection.

use bytemuck::{Pod, Zeroable};

use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::problem::trajectory::{PAPER_DT_BOUNDS, TrajectoryProblem};
use crate::robot::{JointLimits, RobotModel};
use crate::trajectory::torque_bound::{
    CURVATURE_SAFETY, DEFAULT_TORQUE_TOLERANCE, MAX_RESOLVED_PER_SPAN, RESOLVED_SWEEP,
};

/// Most joints a robot may have on the GPU backend (WGSL `MAX_JOINTS`).
pub const MAX_JOINTS: usize = 8;
/// Most via points (`m + 1`, so at most 31 time intervals) on the GPU backend (WGSL `MAX_VIA`).
pub const MAX_VIA: usize = 32;
/// Fewest and most torque sample intervals per knot span.
pub const SAMPLES_PER_SPAN_RANGE: std::ops::RangeInclusive<u32> = 1..=4096;
/// Most parabolic refinement steps per joint.
pub const MAX_REFINE_STEPS: u32 = 16;
/// Most candidate intervals of the torque error bound (`crate::trajectory::torque_bound`) that
/// stage 2 keeps per (particle, joint) (WGSL `MAX_CANDIDATES`). When more intervals could
/// hold a larger `|τ_j|` than the running maximum, the ones with the smallest bounds are
/// dropped and the largest bound dropped is reported instead where it stays unresolved: an
/// over-estimate, the safe side of the limit check.
pub const MAX_CANDIDATES: usize = 16;
/// Most open pieces of one candidate's branch and bound in stage 3, per invocation in
/// workgroup memory (WGSL `STACK_DEPTH`): a split that would overflow it reports its pieces'
/// bounds as unresolved. Depth first, a stack of `d` pieces is `d - 1` splits deep, and each
/// split shrinks the width to at most 3/4: 11 splits narrow a sample interval by 24.
pub const STACK_DEPTH: usize = 12;
/// Newton–Euler calls the branch and bound of one (particle, joint) may make in stage 3 before
/// it reports the largest unresolved bound (WGSL `EVALUATION_BUDGET`).
pub const GPU_EVALUATION_BUDGET: u32 = 256;
/// `vec4`s per (particle, joint) in the peak buffer: 4 of header and bracket, then 2 per
/// candidate (WGSL `peak_vecs()`).
pub const PEAK_VECS: usize = 4 + 2 * MAX_CANDIDATES;

/// Gravity and the torque error bound's settings (WGSL `Params`, a uniform). Keep in sync
/// with shaders/prelude.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuParams {
    /// Gravity in the base frame [m/s²]; `w` unused.
    pub gravity: [f32; 4],
    /// The torque error bound (`crate::trajectory::torque_bound`): relative tolerance `tol`,
    /// curvature safety factor `S`, `1 / RESOLVED_SWEEP` \[1/rad\], `MAX_RESOLVED_PER_SPAN`.
    pub torque: [f32; 4],
}

/// The problem's shape: the values of the shaders' `override` constants (`N_JOINTS`,
/// `N_SPANS`, `SAMPLES_PER_SPAN`, `REFINE_STEPS`). Pipelines are made, and cached, per shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shape {
    /// Joints `n`.
    pub n_joints: u32,
    /// Time intervals `m` (via points − 1).
    pub n_spans: u32,
    /// Torque sample intervals `K` per knot span (samples at `τ = i/K`, `i = 0..K`, then `t_m`),
    /// at least: stage 2 adds samples where the joints sweep fast (`torque_bound`'s
    /// resolution rule).
    pub samples_per_span: u32,
    /// Parabolic refinement steps on each joint's best sampled torque peak.
    pub refine_steps: u32,
}

impl Shape {
    /// Floats per particle in the coefficient buffer (`shaders/spline_solve.wgsl`): per (span,
    /// joint) two `vec4`s, `(a0, a1, a2, h)` and `(a3, a4, a5, 0)`, the Taylor coefficients
    /// of `q` \[rad\] in `τ = (t − t_s)/h` and the span's length `h` \[s\] (WGSL
    /// `coeff_vecs()`).
    pub fn coeff_floats(&self) -> usize {
        8 * self.n_spans as usize * self.n_joints as usize
    }

    /// Floats per particle in the fit buffer (`shaders/spline_factor.wgsl`): the `m + 1` knot
    /// times \[s\], 5 per collocation row (`m − 1` rows) and 36 per span's derivative table
    /// (WGSL `fit_stride()`).
    pub fn fit_floats(&self) -> usize {
        let m = self.n_spans as usize;
        (m + 1) + 5 * (m - 1) + 36 * m
    }

    /// `(name, value)` of every override constant, for `PipelineCompilationOptions::constants`.
    pub fn constants(&self) -> [(&'static str, f64); 4] {
        [
            ("N_JOINTS", f64::from(self.n_joints)),
            ("N_SPANS", f64::from(self.n_spans)),
            ("SAMPLES_PER_SPAN", f64::from(self.samples_per_span)),
            ("REFINE_STEPS", f64::from(self.refine_steps)),
        ]
    }
}

/// One link (WGSL `Link`): its joint frame (`crate::robot::JointFrame`) and inertial
/// parameters in frame {i}. Keep in sync with shaders/prelude.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuLink {
    /// `cos α`, `sin α`, and the x, y of the origin of {i} in {i−1} \[m\].
    pub dh: [f32; 4],
    /// θ offset \[rad\], mass \[kg\], armature `G² Jm` [kg·m²] (0 unless the model includes motor
    /// inertia), and the z of the origin \[m\].
    pub offset_mass: [f32; 4],
    /// Centre of mass \[m\]; `w` unused.
    pub com: [f32; 4],
    /// `Ixx, Iyy, Izz` about the centre of mass [kg·m²]; `w` unused.
    pub inertia_diag: [f32; 4],
    /// `Ixy, Iyz, Ixz` [kg·m²]; `w` unused.
    pub inertia_off: [f32; 4],
}

/// One joint's limits (WGSL `Limits`), as the constraint values `g = ratio − 1` use them
/// (`crate::problem::trajectory`). Keep in sync with shaders/prelude.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuLimits {
    /// Centre `(lower + upper) / 2` \[rad\] and half-range `(upper − lower) / 2` \[rad\] of the
    /// angle range (the angle ratio is `max |q − centre| / half-range`), velocity [rad/s] and
    /// acceleration [rad/s²] limits.
    pub kinematic: [f32; 4],
    /// `1 / jerk limit` [s³/rad] (0 where the jerk is unlimited, so that its ratio is 0),
    /// torque limit [N·m], unused, unused.
    pub jerk_torque: [f32; 4],
}

/// Everything the shaders need about one trajectory problem, in the layout they read it.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuProblemData {
    /// Sizes, the pipelines' override constants.
    pub shape: Shape,
    /// Gravity.
    pub params: GpuParams,
    /// Links `1..=n`, then zeros up to [`MAX_JOINTS`] (the WGSL uniform array's length).
    pub links: Vec<GpuLink>,
    /// Per joint its limits.
    pub limits: Vec<GpuLimits>,
    /// Via points, `(m + 1) × n` row-major \[rad\], then per joint the boundary conditions
    /// `[q̇(0) [rad/s], q̈(0) [rad/s²], q̇(T), q̈(T)]`.
    pub via: Vec<f32>,
    /// Lower bound of each time interval \[s\] (the box the optimiser searches; the
    /// problem's in [`GpuProblemData::from_problem`], else the paper's [`PAPER_DT_BOUNDS`]).
    pub lower: Vec<f64>,
    /// Upper bound of each time interval \[s\], see [`GpuProblemData::lower`].
    pub upper: Vec<f64>,
}

/// Start and end velocity [rad/s] and acceleration [rad/s²] per joint, in the order
/// `[start velocity, start acceleration, end velocity, end acceleration]` (each of length `n`).
pub type Boundary<'a> = [&'a [f64]; 4];

impl GpuProblemData {
    /// The data of `problem`: its robot, via points, limits and boundary conditions, and its
    /// torque sample layout and refinement steps: the CPU's rules on the same samples, in
    /// float32.
    pub fn from_problem(problem: &TrajectoryProblem) -> Result<Self> {
        let bc = problem.boundary_conditions();
        let sampling = problem.torque_sampling();
        let narrow = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
        let mut data = Self::from_parts(
            problem.robot(),
            problem.limits(),
            problem.via(),
            [
                &bc.start_velocity,
                &bc.start_acceleration,
                &bc.end_velocity,
                &bc.end_acceleration,
            ],
            narrow(sampling.per_span),
        )?;
        data.set_refine_steps(narrow(sampling.refine_steps))?;
        data.set_torque_tolerance(sampling.tolerance)?;
        data.lower = problem.lower_bounds().to_vec();
        data.upper = problem.upper_bounds().to_vec();
        Ok(data)
    }

    /// Sets the relative tolerance of the torque maxima's error bound (the CPU's default is
    /// [`DEFAULT_TORQUE_TOLERANCE`]; `inf` turns the bound off). In float32 the bound holds to
    /// `tol` plus the float32 rounding of Newton–Euler (`tests/gpu_torque_bound.rs`).
    pub fn set_torque_tolerance(&mut self, tol: f64) -> Result<()> {
        if tol.is_nan() || tol < 0.0 {
            return Err(Error::invalid(
                "torque tolerance",
                format!("{tol}; must be at least 0"),
            ));
        }
        self.params.torque[0] = tol as f32;
        Ok(())
    }

    /// Sets the parabolic refinement steps per joint (the CPU's default is 2).
    pub fn set_refine_steps(&mut self, steps: u32) -> Result<()> {
        if steps > MAX_REFINE_STEPS {
            return Err(Error::invalid(
                "refinement steps",
                format!("{steps}; the GPU backend supports at most {MAX_REFINE_STEPS}"),
            ));
        }
        self.shape.refine_steps = steps;
        Ok(())
    }

    /// The paper's setting for `robot` through `via` (`m + 1` rows of `n` joint angles \[rad\],
    /// interpolated at the knots `t_0 = 0, t_k = t_{k−1} + dt_k`, eq. 36-38): the robot's own
    /// limits, zero velocity and acceleration at both ends, `samples_per_span` torque sample
    /// intervals per knot span, 2 refinement steps.
    pub fn new(robot: &RobotModel, via: &[Vec<f64>], samples_per_span: u32) -> Result<Self> {
        let n = robot.dof();
        let zero = vec![0.0; n];
        let flat: Vec<f64> = via.iter().flatten().copied().collect();
        for (k, row) in via.iter().enumerate() {
            if row.len() != n {
                return Err(Error::invalid(
                    format!("via point {k}"),
                    format!("{} values for a {n}-joint robot", row.len()),
                ));
            }
        }
        Self::from_parts(
            robot,
            &robot.limits,
            &flat,
            [&zero, &zero, &zero, &zero],
            samples_per_span,
        )
    }

    /// General form: `via` flat, `(m + 1) × n` row-major \[rad\]; `limits` replace the robot's;
    /// `boundary` as in `Boundary` (start velocity, start acceleration, end velocity, end acceleration).
    pub fn from_parts(
        robot: &RobotModel,
        limits: &JointLimits,
        via: &[f64],
        boundary: Boundary<'_>,
        samples_per_span: u32,
    ) -> Result<Self> {
        let n = robot.dof();
        if n == 0 || n > MAX_JOINTS {
            return Err(Error::invalid(
                "robot",
                format!("{n} joints; the GPU backend supports 1 to {MAX_JOINTS}"),
            ));
        }
        let rows = via.len() / n;
        if via.len() % n != 0 || !(2..=MAX_VIA).contains(&rows) {
            return Err(Error::invalid(
                "via points",
                format!(
                    "{} values for {n} joints; the GPU backend supports 2 to {MAX_VIA} via points",
                    via.len()
                ),
            ));
        }
        if !SAMPLES_PER_SPAN_RANGE.contains(&samples_per_span) {
            return Err(Error::invalid(
                "samples per span",
                format!("{samples_per_span}; must lie in {SAMPLES_PER_SPAN_RANGE:?}"),
            ));
        }
        if let Some(v) = via.iter().find(|v| !v.is_finite()) {
            return Err(Error::invalid("via points", format!("{v} is not finite")));
        }
        let mut via_f32: Vec<f32> = via.iter().map(|&v| v as f32).collect();
        for (name, values) in [
            "start velocity",
            "start acceleration",
            "end velocity",
            "end acceleration",
        ]
        .iter()
        .zip(boundary)
        {
            if values.len() != n || values.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    format!("boundary condition {name}"),
                    format!("need {n} finite values, got {values:?}"),
                ));
            }
        }
        for j in 0..n {
            via_f32.extend(boundary.iter().map(|b| b[j] as f32));
        }
        limits.validate(n)?;
        limits.require_finite()?;
        let (centre, half) = (limits.angle_centre(), limits.angle_half_range());
        let limits = (0..n)
            .map(|j| GpuLimits {
                kinematic: [
                    centre[j] as f32,
                    half[j] as f32,
                    limits.velocity[j] as f32,
                    limits.acceleration[j] as f32,
                ],
                jerk_torque: [
                    (1.0 / limits.jerk[j]) as f32,
                    limits.torque[j] as f32,
                    0.0,
                    0.0,
                ],
            })
            .collect();
        let mut links = Vec::with_capacity(n);
        for (i, l) in robot.links.iter().enumerate() {
            let values = [
                l.frame.alpha,
                l.frame.theta_offset,
                l.mass,
                l.motor_inertia,
                l.gear_ratio,
            ]
            .into_iter()
            .chain(l.frame.origin)
            .chain(l.com)
            .chain(l.inertia);
            if values.clone().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    format!("link {}", i + 1),
                    "a parameter is not finite",
                ));
            }
            let armature = if robot.include_motor_inertia {
                l.gear_ratio * l.gear_ratio * l.motor_inertia
            } else {
                0.0
            };
            let [ixx, iyy, izz, ixy, iyz, ixz] = l.inertia.map(|v| v as f32);
            links.push(GpuLink {
                dh: [
                    l.frame.alpha.cos() as f32,
                    l.frame.alpha.sin() as f32,
                    l.frame.origin[0] as f32,
                    l.frame.origin[1] as f32,
                ],
                offset_mass: [
                    l.frame.theta_offset as f32,
                    l.mass as f32,
                    armature as f32,
                    l.frame.origin[2] as f32,
                ],
                com: [l.com[0] as f32, l.com[1] as f32, l.com[2] as f32, 0.0],
                inertia_diag: [ixx, iyy, izz, 0.0],
                inertia_off: [ixy, iyz, ixz, 0.0],
            });
        }
        let g = robot.gravity_in_chain_base();
        if g.iter().any(|g| !g.is_finite()) {
            return Err(Error::invalid("gravity", "not finite"));
        }
        links.resize(MAX_JOINTS, GpuLink::zeroed());
        Ok(Self {
            shape: Shape {
                n_joints: n as u32,
                n_spans: (rows - 1) as u32,
                samples_per_span,
                refine_steps: 2,
            },
            params: GpuParams {
                gravity: [g[0] as f32, g[1] as f32, g[2] as f32, 0.0],
                torque: [
                    DEFAULT_TORQUE_TOLERANCE as f32,
                    CURVATURE_SAFETY as f32,
                    (1.0 / RESOLVED_SWEEP) as f32,
                    MAX_RESOLVED_PER_SPAN as f32,
                ],
            },
            links,
            limits,
            via: via_f32,
            lower: vec![PAPER_DT_BOUNDS.0; rows - 1],
            upper: vec![PAPER_DT_BOUNDS.1; rows - 1],
        })
    }

    /// Joints `n`.
    pub fn n_joints(&self) -> usize {
        self.shape.n_joints as usize
    }

    /// Time intervals `m` (the decision variables per particle).
    pub fn n_spans(&self) -> usize {
        self.shape.n_spans as usize
    }

    /// Floats per particle in the output: 3 objectives, then `5n` constraint values (angle,
    /// velocity, acceleration, jerk, torque).
    pub fn out_stride(&self) -> usize {
        3 + 5 * self.n_joints()
    }

    /// Floats per particle in the coefficient buffer ([`Shape::coeff_floats`]).
    pub fn coeff_floats(&self) -> usize {
        self.shape.coeff_floats()
    }

    /// Floats per particle in the fit buffer ([`Shape::fit_floats`]).
    pub fn fit_floats(&self) -> usize {
        self.shape.fit_floats()
    }

    /// Floats per particle in the peak buffer: [`PEAK_VECS`] `vec4` per joint.
    pub fn peak_floats(&self) -> usize {
        4 * PEAK_VECS * self.n_joints()
    }
}
