//! [`TrajectoryProblem`]: the paper's multi-objective trajectory problem (Section 3.2).
//!
//! Decision vector: the `m` time intervals `Δt_j = t_j - t_{j-1}` \[s\] between the `m + 1` via
//! points (`t_0 = 0`), bounded (paper Section 4: `[0.75, 7]` s). Objectives `[S1, S2, S3]`
//! (eq. 45-47, [`crate::trajectory::objectives()`]). Constraints (eq. 48, with a jerk limit
//! added), `5 n` values `g = ratio - 1 <= 0`, ordered `[angle j1..jn, velocity j1..jn,
//! acceleration j1..jn, jerk j1..jn, torque j1..jn]`, where
//! `ratio_j = max_{t ∈ [0, T]} |x_j(t)| / limit_j` for the velocity, acceleration, jerk
//! (`0` where the jerk is unlimited) and torque, and for the angle
//! `max_t |q_j(t) - centre_j| / half_range_j` of the range `[angle_lower, angle_upper]`
//! (`<= 1` iff the angle stays within it; `max |q_j| / limit_j` for symmetric limits)
//! ([`crate::trajectory::kinematic_maxima`]: exact kinematic maxima;
//! [`crate::trajectory::torque_maxima`]: sampled and refined torque
//! maxima from [`crate::robot::rne`]).
//!
//! ## What a GPU backend mirrors
//! The per-particle computation is: times from the intervals; the spline fit of
//! [`QuinticBSpline`] through [`TrajectoryProblem::via`] with
//! [`TrajectoryProblem::boundary_conditions`]; objectives by 4-point Gauss–Legendre per span;
//! kinematic maxima from the span polynomials; torques at the samples of
//! [`TrajectoryProblem::torque_sampling`] (span-major, `per_span` per span plus the end point);
//! ratios against [`TrajectoryProblem::limits`].

use crate::error::{Error, Result};
use crate::maxima::{MAX_DT, MAX_TORQUE_SAMPLES, MAX_VIA_ANGLE, MAX_VIA_POINTS, MIN_DT, check_max};
use crate::problem::Problem;
use crate::robot::{DynamicsModel, JointLimits, LaneDynamics, RneWorkspace, RobotModel, rne};
use crate::trajectory::lanes::{
    LANES, LaneScratch, Lanes, fit_lanes, objectives_and_maxima_of_lanes, sample_torques_lanes,
};
pub use crate::trajectory::torque_bound::{
    DEFAULT_TORQUE_TOLERANCE, MAX_TORQUE_TOLERANCE, MIN_TORQUE_TOLERANCE,
};
use crate::trajectory::{
    BoundaryConditions, JointMaxima, KinematicMaxima, KinematicScratch, LaneFit, Objectives,
    QuinticBSpline, TorqueSampling, TorqueScratch, check_finite, check_times,
    kinematic_maxima_into, objectives_into, torque_maxima_into,
};

/// The paper's bounds on each time interval \[s\] (Section 4).
pub const PAPER_DT_BOUNDS: (f64, f64) = (0.75, 7.0);
/// Default number of torque samples per trajectory (spread over the spans).
pub const DEFAULT_TORQUE_SAMPLES: usize = 200;

/// The five constraint categories (eq. 48 and the jerk), in constraint order.
pub const CATEGORIES: [&str; 5] = ["angle", "velocity", "acceleration", "jerk", "torque"];

/// The trajectory planning problem: robot, via points, limits, bounds, boundary conditions.
#[derive(Clone, Debug)]
pub struct TrajectoryProblem {
    robot: RobotModel,
    /// The robot's Newton–Euler constants for the lane path, built once (shared by threads).
    dynamics: DynamicsModel,
    n: usize,
    m: usize,
    via: Vec<f64>,
    limits: JointLimits,
    /// The centre of each joint's angle range \[rad\].
    angle_centre: Vec<f64>,
    /// `1 / limit`, `5 × n` in constraint order (the angle's: `1 / half-range`; an unlimited
    /// jerk's: 0).
    inv_limits: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    boundary: BoundaryConditions,
    torque_samples: usize,
    sampling: TorqueSampling,
}

/// Builder for [`TrajectoryProblem`] (validated by [`TrajectoryBuilder::build`]).
#[derive(Clone, Debug)]
pub struct TrajectoryBuilder {
    robot: RobotModel,
    via: Vec<Vec<f64>>,
    limits: Option<JointLimits>,
    dt_bounds: (f64, f64),
    boundary: Option<BoundaryConditions>,
    torque_samples: usize,
    torque_tolerance: f64,
}

impl TrajectoryBuilder {
    /// Joint limits (default: the robot's, e.g. paper Table 2 for the Puma560).
    pub fn limits(mut self, limits: JointLimits) -> Self {
        self.limits = Some(limits);
        self
    }

    /// Bounds `[min, max]` on every time interval \[s\] (default [`PAPER_DT_BOUNDS`]).
    pub fn dt_bounds(mut self, min: f64, max: f64) -> Self {
        self.dt_bounds = (min, max);
        self
    }

    /// Start/end velocities and accelerations (default: zero, the paper's).
    pub fn boundary_conditions(mut self, bc: BoundaryConditions) -> Self {
        self.boundary = Some(bc);
        self
    }

    /// About how many torque samples per trajectory (default [`DEFAULT_TORQUE_SAMPLES`]);
    /// `ceil(total / m)` per span are used.
    pub fn torque_samples(mut self, total: usize) -> Self {
        self.torque_samples = total;
        self
    }

    /// Relative error bound `tol` of each joint's torque maximum (default
    /// [`DEFAULT_TORQUE_TOLERANCE`], from [`MIN_TORQUE_TOLERANCE`] to [`MAX_TORQUE_TOLERANCE`]):
    /// every torque ratio is within `tol` below the continuous one
    /// ([`crate::trajectory::torque_bound`] says what is certified).
    pub fn torque_tolerance(mut self, tol: f64) -> Self {
        self.torque_tolerance = tol;
        self
    }

    /// Validates and builds. Errors name the field: `via`, `via[i]`, `via[i][j]`,
    /// `dt_min`/`dt_max`, `limits.<category>[j]`, `boundary.<name>`, `torque_samples`,
    /// `torque_tolerance`.
    pub fn build(self) -> Result<TrajectoryProblem> {
        self.robot.validate()?;
        let n = self.robot.dof();
        if self.via.len() < 2 {
            return Err(Error::invalid(
                "via",
                format!("at least 2 via points are needed, got {}", self.via.len()),
            ));
        }
        check_max("via", self.via.len(), MAX_VIA_POINTS)?;
        let m = self.via.len() - 1;
        let mut via = Vec::with_capacity((m + 1) * n);
        for (i, row) in self.via.iter().enumerate() {
            check_finite(&format!("via[{i}]"), row, n)?;
            if let Some(j) = row.iter().position(|q| q.abs() > MAX_VIA_ANGLE) {
                return Err(Error::invalid(
                    format!("via[{i}][{j}]"),
                    format!(
                        "{:?} rad is beyond the maximum of ±{MAX_VIA_ANGLE:?} rad",
                        row[j]
                    ),
                ));
            }
            via.extend_from_slice(row);
        }
        let (lo, hi) = self.dt_bounds;
        if !(lo.is_finite() && lo >= MIN_DT) {
            return Err(Error::invalid(
                "dt_min",
                format!("must be a finite time >= {MIN_DT:?} s, got {lo:?}"),
            ));
        }
        if !(hi.is_finite() && hi >= lo && hi <= MAX_DT) {
            return Err(Error::invalid(
                "dt_max",
                format!("must be finite, >= dt_min = {lo:?} s and <= {MAX_DT:?} s, got {hi:?}"),
            ));
        }
        let limits = self.limits.unwrap_or_else(|| self.robot.limits.clone());
        limits.validate(n)?;
        limits.require_finite()?;
        let inv_limits = [
            &limits.angle_half_range(),
            &limits.velocity,
            &limits.acceleration,
            &limits.jerk,
            &limits.torque,
        ]
        .iter()
        .flat_map(|v| v.iter().map(|x| 1.0 / x))
        .collect();
        let boundary = self.boundary.unwrap_or_else(|| BoundaryConditions::zero(n));
        boundary.validate(n).map_err(|e| match e {
            Error::Invalid { field, reason } => Error::invalid(format!("boundary.{field}"), reason),
            e => e,
        })?;
        if self.torque_samples == 0 {
            return Err(Error::invalid("torque_samples", "must be at least 1"));
        }
        check_max("torque_samples", self.torque_samples, MAX_TORQUE_SAMPLES)?;
        let tol = self.torque_tolerance;
        if !(MIN_TORQUE_TOLERANCE..=MAX_TORQUE_TOLERANCE).contains(&tol) {
            return Err(Error::invalid(
                "torque_tolerance",
                format!(
                    "must be a finite relative error from {MIN_TORQUE_TOLERANCE:e} to \
                     {MAX_TORQUE_TOLERANCE:?}, got {tol:?}"
                ),
            ));
        }
        fits_at_the_bounds(&via, n, m, lo, hi, &boundary)?;
        Ok(TrajectoryProblem {
            dynamics: DynamicsModel::new(&self.robot),
            robot: self.robot,
            n,
            m,
            via,
            angle_centre: limits.angle_centre(),
            limits,
            inv_limits,
            lower: vec![lo; m],
            upper: vec![hi; m],
            boundary,
            torque_samples: self.torque_samples,
            sampling: TorqueSampling {
                tolerance: tol,
                ..TorqueSampling::from_total(self.torque_samples, m)
            },
        })
    }
}

/// Checks that the spline through `via` (`(m + 1) × n`) can be fitted, with finite
/// coefficients, when every interval is at its lower bound, at its upper bound, and when they
/// alternate between the two (the worst-scaled collocation matrix the bounds allow). The error
/// names `dt_min` (or `dt_max`) and the intervals tried.
fn fits_at_the_bounds(
    via: &[f64],
    n: usize,
    m: usize,
    lo: f64,
    hi: f64,
    boundary: &BoundaryConditions,
) -> Result<()> {
    // (field to blame, interval j is `lo` when j % 2 is in the set, else `hi`)
    let patterns = [
        ("dt_min", [true, true]),
        ("dt_max", [false, false]),
        ("dt_min", [true, false]),
    ];
    let mut spline = QuinticBSpline::with_joints(n);
    let mut times = Vec::with_capacity(m + 1);
    for (field, low) in patterns {
        let dt: Vec<f64> = (0..m).map(|j| if low[j % 2] { lo } else { hi }).collect();
        fill_times(&dt, &mut times);
        let fitted = spline.refit(&times, via, boundary);
        let finite = fitted.is_ok()
            && spline.control_points().iter().all(|c| c.is_finite())
            && (0..m).all(|span| {
                (0..n).all(|j| {
                    spline
                        .span_coefficients(span, j)
                        .iter()
                        .all(|c| c.is_finite())
                })
            });
        if !finite {
            let why = match fitted {
                Err(e) => e.to_string(),
                Ok(()) => "its coefficients are not finite".into(),
            };
            return Err(Error::invalid(
                field,
                format!(
                    "with intervals of {} s ({lo:?} to {hi:?} s) the spline through the via \
                     points cannot be fitted ({why}): widen the bounds",
                    dt.iter()
                        .map(|d| format!("{d:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// Per-thread scratch for [`TrajectoryProblem`]: everything an evaluation writes, so that
/// [`Problem::evaluate`] does not allocate.
#[derive(Clone, Debug)]
pub struct TrajectoryWorkspace {
    times: Vec<f64>,
    spline: QuinticBSpline,
    objectives: Objectives,
    kinematic: KinematicMaxima,
    /// Scratch of the kinematic maxima (the scalar and the batched path).
    kinematic_scratch: KinematicScratch,
    torque: JointMaxima,
    scratch: TorqueScratch,
    rne: RneWorkspace,
    batch: BatchWorkspace,
}

/// The part of [`TrajectoryWorkspace`] for [`Problem::evaluate_batch`]: one spline and torque
/// maxima per lane, and the lane dynamics and scratch.
#[derive(Clone, Debug)]
struct BatchWorkspace {
    times: Vec<f64>,
    /// Via times per lane, `m + 1` rows.
    lane_times: Vec<Lanes>,
    fit: LaneFit<LANES>,
    splines: Vec<QuinticBSpline>,
    valid: [bool; LANES],
    dynamics: LaneDynamics,
    lanes: LaneScratch,
    torque: Vec<JointMaxima>,
    kinematic: Vec<KinematicMaxima>,
    objectives: Vec<Objectives>,
}

/// Everything about one evaluated trajectory (see [`TrajectoryProblem::evaluate_details`]).
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryDetails {
    /// Via times `t_0 = 0, …, t_m` \[s\].
    pub times: Vec<f64>,
    /// Objectives with per-joint terms.
    pub objectives: Objectives,
    /// Maxima of `|q - centre|` \[rad\] (about the centre of each joint's angle range),
    /// `|q̇|` [rad/s], `|q̈|` [rad/s²], `|q⃛|` [rad/s³] and where they occur.
    pub kinematic: KinematicMaxima,
    /// Maxima of `|τ|` [N·m] and where they occur.
    pub torque: JointMaxima,
    /// `max |x_j| / limit_j` per category ([`CATEGORIES`] order; the angle's about the centre
    /// over the half-range, see the module docs), each of length `n`.
    pub ratios: [Vec<f64>; 5],
    /// Constraint values `g = ratio - 1`, `5 n`, in the [`Problem`] order.
    pub constraints: Vec<f64>,
    /// Per-constraint violations `max(g, 0)`, `5 n`.
    pub violations: Vec<f64>,
    /// Whether every constraint holds (`g <= 0`).
    pub feasible: bool,
}

impl TrajectoryProblem {
    /// A builder for the problem of moving `robot` through `via` (rows of joint angles \[rad\],
    /// one row per via point, at least 2), with the paper's defaults for everything else.
    ///
    /// ```
    /// use trajswarm::problem::trajectory::TrajectoryProblem;
    /// use trajswarm::robot::RobotModel;
    ///
    /// // the Puma560 through three via points [rad], each interval in [0.5, 10] s
    /// let via = vec![
    ///     vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ///     vec![0.5, -0.3, 0.2, 0.1, 0.4, 0.0],
    ///     vec![1.0, -0.6, 0.4, 0.2, 0.8, 0.0],
    /// ];
    /// let problem = TrajectoryProblem::builder(RobotModel::puma560(), via)
    ///     .dt_bounds(0.5, 10.0)
    ///     .build()?;
    /// assert_eq!(problem.n_intervals(), 2);
    /// let d = problem.evaluate_details(&[3.0, 3.0])?; // the intervals [s]
    /// assert_eq!(d.times, [0.0, 3.0, 6.0]);
    /// assert_eq!(d.objectives.s1, 6.0); // S1, the total time [s]
    /// // a slow, short move: within every limit (ratios below 1)
    /// assert!(d.feasible && d.ratios.iter().flatten().all(|&r| r < 1.0));
    /// // a non-positive interval is an error, not a silent wrong answer
    /// assert!(problem.evaluate_details(&[0.0, 3.0]).is_err());
    /// # Ok::<(), trajswarm::Error>(())
    /// ```
    pub fn builder(robot: RobotModel, via: Vec<Vec<f64>>) -> TrajectoryBuilder {
        TrajectoryBuilder {
            robot,
            via,
            limits: None,
            dt_bounds: PAPER_DT_BOUNDS,
            boundary: None,
            torque_samples: DEFAULT_TORQUE_SAMPLES,
            torque_tolerance: DEFAULT_TORQUE_TOLERANCE,
        }
    }

    /// The same problem with other via points (same count rules; limits, bounds and boundary
    /// conditions kept, the interval count follows the via count).
    pub fn with_via(&self, via: Vec<Vec<f64>>) -> Result<Self> {
        Self::builder(self.robot.clone(), via)
            .limits(self.limits.clone())
            .dt_bounds(self.lower[0], self.upper[0])
            .boundary_conditions(self.boundary.clone())
            .torque_samples(self.torque_samples)
            .torque_tolerance(self.sampling.tolerance)
            .build()
    }

    /// The robot.
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }
    /// Number of joints `n`.
    pub fn n_joints(&self) -> usize {
        self.n
    }
    /// Number of intervals `m` (decision variables).
    pub fn n_intervals(&self) -> usize {
        self.m
    }
    /// Via points, `(m + 1) × n` row-major \[rad\].
    pub fn via(&self) -> &[f64] {
        &self.via
    }
    /// The joint limits the ratios use.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }
    /// Start/end velocities and accelerations.
    pub fn boundary_conditions(&self) -> &BoundaryConditions {
        &self.boundary
    }
    /// Requested torque samples per trajectory.
    pub fn torque_samples(&self) -> usize {
        self.torque_samples
    }
    /// The torque sample layout and refinement actually used.
    pub fn torque_sampling(&self) -> TorqueSampling {
        self.sampling
    }

    /// Via times `[0, Δt_1, Δt_1 + Δt_2, …]` \[s\] from the intervals `dt` (length `m`, each
    /// positive and finite; the decision bounds are not enforced here).
    pub fn times_from_dt(&self, dt: &[f64]) -> Result<Vec<f64>> {
        check_finite("dt", dt, self.m)?;
        if let Some(j) = dt.iter().position(|&d| d <= 0.0) {
            return Err(Error::invalid(
                format!("dt[{j}]"),
                format!("time intervals must be positive, got {}", dt[j]),
            ));
        }
        let mut times = Vec::with_capacity(self.m + 1);
        fill_times(dt, &mut times);
        Ok(times)
    }

    /// Evaluates the trajectory with intervals `dt` \[s\] in full: objectives, maxima and where
    /// they occur, ratios, constraint values, violations and feasibility.
    pub fn evaluate_details(&self, dt: &[f64]) -> Result<TrajectoryDetails> {
        let times = self.times_from_dt(dt)?;
        self.evaluate_times(&times)
    }

    /// As [`TrajectoryProblem::evaluate_details`] for via times `times` (`m + 1`, strictly
    /// increasing; `t_0` need not be 0).
    pub fn evaluate_times(&self, times: &[f64]) -> Result<TrajectoryDetails> {
        self.evaluate_times_in(&mut self.workspace(), times)
    }

    /// As [`TrajectoryProblem::evaluate_times`] with a reusable workspace (from
    /// [`Problem::workspace`] of this problem), for evaluating many trajectories in detail.
    pub fn evaluate_times_in(
        &self,
        ws: &mut TrajectoryWorkspace,
        times: &[f64],
    ) -> Result<TrajectoryDetails> {
        if times.len() != self.m + 1 {
            return Err(Error::invalid(
                "times",
                format!(
                    "expected {} times (one per via point), got {}",
                    self.m + 1,
                    times.len()
                ),
            ));
        }
        ws.spline.refit(times, &self.via, &self.boundary)?;
        self.evaluate_fitted(ws);
        let mut ratios: [Vec<f64>; 5] = Default::default();
        let maxima = [
            &ws.kinematic.angle,
            &ws.kinematic.velocity,
            &ws.kinematic.acceleration,
            &ws.kinematic.jerk,
            &ws.torque,
        ];
        let mut constraints = Vec::with_capacity(5 * self.n);
        for (c, mx) in maxima.iter().enumerate() {
            ratios[c] = (0..self.n)
                .map(|j| mx.max_abs[j] * self.inv_limits[c * self.n + j])
                .collect();
            constraints.extend(ratios[c].iter().map(|r| r - 1.0));
        }
        check_finite_result(&ws.objectives.as_array(), &ratios)?;
        let violations: Vec<f64> = constraints.iter().map(|g| g.max(0.0)).collect();
        Ok(TrajectoryDetails {
            times: times.to_vec(),
            feasible: constraints.iter().all(|&g| g <= 0.0),
            objectives: ws.objectives.clone(),
            kinematic: ws.kinematic.clone(),
            torque: ws.torque.clone(),
            ratios,
            constraints,
            violations,
        })
    }

    /// The fitted spline for intervals `dt` (for sampling and export).
    pub fn spline(&self, dt: &[f64]) -> Result<QuinticBSpline> {
        let times = self.times_from_dt(dt)?;
        QuinticBSpline::new(&times, &self.via, self.n, &self.boundary)
    }

    /// Objectives and maxima of the spline already fitted in `ws`.
    fn evaluate_fitted(&self, ws: &mut TrajectoryWorkspace) {
        objectives_into(&ws.spline, &mut ws.objectives);
        kinematic_maxima_into(
            &ws.spline,
            &self.angle_centre,
            &mut ws.kinematic_scratch,
            &mut ws.kinematic,
        );
        let (robot, rne_ws) = (&self.robot, &mut ws.rne);
        torque_maxima_into(
            &ws.spline,
            self.sampling,
            &mut ws.scratch,
            |q, qd, qdd, tau| rne(robot, rne_ws, q, qd, qdd, tau),
            &mut ws.torque,
        );
    }
}

/// An evaluation whose objectives or ratios are not finite (an overflow: via points, boundary
/// conditions or a robot too large for float64, or times too close together) is an error that
/// names what overflowed; no non-finite number is ever reported as a result.
fn check_finite_result(objectives: &[f64; 3], ratios: &[Vec<f64>; 5]) -> Result<()> {
    let mut bad: Vec<String> = ["S1", "S2", "S3"]
        .iter()
        .zip(objectives)
        .filter(|(_, v)| !v.is_finite())
        .map(|(name, v)| format!("{name} = {v}"))
        .collect();
    for (cat, r) in CATEGORIES.iter().zip(ratios) {
        if let Some(j) = r.iter().position(|v| !v.is_finite()) {
            bad.push(format!("{cat} ratio of joint {} = {}", j + 1, r[j]));
        }
    }
    if bad.is_empty() {
        return Ok(());
    }
    Err(Error::invalid(
        "trajectory",
        format!(
            "{} not finite (float64 overflow): the via points, boundary conditions, robot or \
             times are out of range",
            bad.join(", ")
        ),
    ))
}

/// Replaces a result with a non-finite objective or constraint by `+inf` everywhere (an
/// infeasible trajectory that everything dominates), as for invalid intervals.
fn poison_non_finite(objectives: &mut [f64], constraints: &mut [f64]) {
    if !objectives
        .iter()
        .chain(constraints.iter())
        .all(|v| v.is_finite())
    {
        objectives.fill(f64::INFINITY);
        constraints.fill(f64::INFINITY);
    }
}

/// `times = [0, cumulative sums of dt]`, reusing the allocation.
fn fill_times(dt: &[f64], times: &mut Vec<f64>) {
    times.clear();
    times.push(0.0);
    let mut t = 0.0;
    for d in dt {
        t += d;
        times.push(t);
    }
}

impl Problem for TrajectoryProblem {
    type Workspace = TrajectoryWorkspace;

    fn name(&self) -> &str {
        "trajectory"
    }
    fn n_vars(&self) -> usize {
        self.m
    }
    fn n_objectives(&self) -> usize {
        3
    }
    fn n_constraints(&self) -> usize {
        5 * self.n
    }
    fn lower_bounds(&self) -> &[f64] {
        &self.lower
    }
    fn upper_bounds(&self) -> &[f64] {
        &self.upper
    }

    fn workspace(&self) -> TrajectoryWorkspace {
        let mut times = Vec::with_capacity(self.m + 1);
        fill_times(&self.lower, &mut times);
        let mut spline = QuinticBSpline::with_joints(self.n);
        // Fitting once sizes every buffer; the lower bounds are valid intervals.
        spline
            .refit(&times, &self.via, &self.boundary)
            .expect("the problem was validated when built");
        TrajectoryWorkspace {
            times,
            objectives: Objectives::default(),
            kinematic: KinematicMaxima::default(),
            kinematic_scratch: KinematicScratch::default(),
            torque: JointMaxima::default(),
            scratch: TorqueScratch::new(self.n),
            rne: RneWorkspace::new(&self.robot),
            batch: BatchWorkspace {
                times: Vec::with_capacity(self.m + 1),
                lane_times: vec![[0.0; LANES]; self.m + 1],
                fit: LaneFit::default(),
                splines: vec![spline.clone(); LANES],
                valid: [false; LANES],
                dynamics: LaneDynamics::default(),
                lanes: LaneScratch::default(),
                torque: vec![JointMaxima::default(); LANES],
                kinematic: vec![KinematicMaxima::default(); LANES],
                objectives: vec![Objectives::default(); LANES],
            },
            spline,
        }
    }

    /// Evaluates the intervals `x` (length `m`, \[s\]). Intervals that are not positive and
    /// finite cannot be a trajectory: all objectives and constraints are then `+inf`
    /// (infeasible, dominated by everything), and so they are when any of them overflows.
    fn evaluate(
        &self,
        x: &[f64],
        ws: &mut TrajectoryWorkspace,
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) {
        fill_times(x, &mut ws.times);
        let ok = x.len() == self.m
            && x.iter().all(|d| d.is_finite() && *d > 0.0)
            && ws
                .spline
                .refit(&ws.times, &self.via, &self.boundary)
                .is_ok();
        if !ok {
            objectives.fill(f64::INFINITY);
            constraints.fill(f64::INFINITY);
            return;
        }
        self.evaluate_fitted(ws);
        objectives.copy_from_slice(&ws.objectives.as_array());
        self.write_constraints(&ws.kinematic, &ws.torque, constraints);
        poison_non_finite(objectives, constraints);
    }

    /// The batched path: groups of [`LANES`] trajectories share the structure-of-arrays spline
    /// fit (bit-identical to [`QuinticBSpline::refit`]), the objectives and the exact
    /// kinematic maxima (also bit-identical), and the torque sampling and refinement
    /// ([`crate::trajectory::lanes`]). Each row's result is independent of the batch (the
    /// lanes never mix), and agrees with [`Problem::evaluate`] to rounding (the lane `sin/cos`
    /// and Newton–Euler are tested against the scalar ones at 1e-12).
    fn evaluate_batch(
        &self,
        xs: &[f64],
        ws: &mut TrajectoryWorkspace,
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) {
        let (m, c) = (self.m, 5 * self.n);
        for (g, group) in xs.chunks(LANES * m).enumerate() {
            let rows = group.len() / m;
            let b = &mut ws.batch;
            for lane in 0..LANES {
                // Lanes past the last row repeat it (results discarded).
                let x = &group[lane.min(rows - 1) * m..][..m];
                fill_times(x, &mut b.times);
                b.valid[lane] =
                    x.iter().all(|d| d.is_finite() && *d > 0.0) && check_times(&b.times).is_ok();
                if !b.valid[lane] {
                    // Any valid trajectory keeps the lane busy; its result is discarded.
                    fill_times(&self.lower, &mut b.times);
                }
                for (row, t) in b.lane_times.iter_mut().zip(&b.times) {
                    row[lane] = *t;
                }
            }
            // The via points and boundary conditions were checked when the problem was built.
            let regular = fit_lanes(&mut b.fit, &b.lane_times, &self.via, self.n, &self.boundary);
            for lane in 0..LANES {
                b.times.clear();
                b.times.extend(b.lane_times.iter().map(|row| row[lane]));
                if regular[lane] {
                    b.splines[lane].set_from_lanes(&b.fit, lane, &b.times);
                } else {
                    // A singular fit (as QuinticBSpline::refit reports it): no trajectory.
                    b.valid[lane] = false;
                    fill_times(&self.lower, &mut b.times);
                    b.splines[lane]
                        .refit(&b.times, &self.via, &self.boundary)
                        .expect("the lower bounds are valid intervals");
                }
            }
            let splines: [&QuinticBSpline; LANES] = std::array::from_fn(|l| &b.splines[l]);
            sample_torques_lanes(
                splines,
                &self.angle_centre,
                self.sampling,
                &self.dynamics,
                &mut b.dynamics,
                &mut b.lanes,
                &mut b.torque,
            );
            objectives_and_maxima_of_lanes(
                self.n,
                &b.lanes,
                &mut ws.kinematic_scratch,
                &mut b.objectives[..rows],
                &mut b.kinematic[..rows],
            );
            for lane in 0..rows {
                let row = g * LANES + lane;
                let (obj, con) = (
                    &mut objectives[row * 3..(row + 1) * 3],
                    &mut constraints[row * c..(row + 1) * c],
                );
                if !b.valid[lane] {
                    obj.fill(f64::INFINITY);
                    con.fill(f64::INFINITY);
                    continue;
                }
                obj.copy_from_slice(&b.objectives[lane].as_array());
                self.write_constraints(&b.kinematic[lane], &b.torque[lane], con);
                poison_non_finite(obj, con);
            }
        }
    }
}

impl TrajectoryProblem {
    /// The hypervolume reference point `[S1, S2, S3]` of a run whose settings give none, fixed
    /// by the problem alone (so runs of any seed or variant compare): the longest possible
    /// travel time `m · dt_max` \[s\], and 1.1 times `S2` \[rad/s²\] and `S3` \[rad/s³\] of
    /// the fastest trajectory (every `dt = dt_min`), which bound the accelerations and jerks of
    /// a front. `trajswarm plan` uses it when the scenario sets no `[optimizer] hv_reference`.
    ///
    /// Errors: when the fastest trajectory cannot be evaluated or a component is not finite,
    /// naming the inputs it comes from (`bounds.dt`, the via points, the boundary conditions).
    pub fn default_hv_reference(&self) -> Result<Vec<f64>> {
        let derived = |reason: String| {
            Error::invalid(
                "the default hv_reference",
                format!(
                    "{reason}; it is derived from bounds.dt (every interval at its minimum {} s, \
                     total at most {} s), the via points and the boundary conditions: change \
                     them or set [optimizer] hv_reference",
                    self.lower_bounds()[0],
                    self.upper_bounds()[0]
                ),
            )
        };
        let fastest = self
            .evaluate_details(self.lower_bounds())
            .map_err(|e| derived(format!("the fastest trajectory cannot be evaluated ({e})")))?
            .objectives;
        let t_max: f64 = self.upper_bounds().iter().sum();
        let reference = vec![t_max, 1.1 * fastest.s2, 1.1 * fastest.s3];
        if let Some(i) = reference.iter().position(|v| !v.is_finite()) {
            return Err(derived(format!("component {i} is {}", reference[i])));
        }
        Ok(reference)
    }

    /// `g = max |x| / limit - 1` in the constraint order.
    fn write_constraints(&self, kin: &KinematicMaxima, torque: &JointMaxima, out: &mut [f64]) {
        let n = self.n;
        let maxima = [
            &kin.angle.max_abs,
            &kin.velocity.max_abs,
            &kin.acceleration.max_abs,
            &kin.jerk.max_abs,
            &torque.max_abs,
        ];
        for (c, mx) in maxima.iter().enumerate() {
            for j in 0..n {
                out[c * n + j] = mx[j] * self.inv_limits[c * n + j] - 1.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_via() -> Vec<Vec<f64>> {
        vec![
            vec![0.5821, -0.3805, -0.8168, 0.6283, -0.9390, 0.2531],
            vec![0.4829, -0.3735, -0.7981, 0.6299, -0.9245, 0.2621],
            vec![0.0383, -0.1212, 0.0608, 0.4289, -0.4005, 0.6502],
        ]
    }

    #[test]
    fn validation_names_the_field() {
        let r = RobotModel::puma560();
        let err = |b: TrajectoryBuilder| match b.build() {
            Err(Error::Invalid { field, .. }) => field,
            other => panic!("expected an error, got {other:?}"),
        };
        assert_eq!(
            err(TrajectoryProblem::builder(
                r.clone(),
                paper_via()[..1].to_vec()
            )),
            "via"
        );
        let mut v = paper_via();
        v[1].pop();
        assert_eq!(err(TrajectoryProblem::builder(r.clone(), v)), "via[1]");
        let mut v = paper_via();
        v[2][3] = f64::NAN;
        assert_eq!(err(TrajectoryProblem::builder(r.clone(), v)), "via[2][3]");
        let b = || TrajectoryProblem::builder(r.clone(), paper_via());
        assert_eq!(err(b().dt_bounds(2.0, 1.0)), "dt_max");
        assert_eq!(err(b().dt_bounds(f64::NAN, 1.0)), "dt_min");
        assert_eq!(err(b().dt_bounds(0.0, 1.0)), "dt_min");
        assert_eq!(err(b().torque_samples(0)), "torque_samples");
        for bad in [0.0, -1e-3, 1e-10, 0.2, f64::NAN, f64::INFINITY] {
            assert_eq!(err(b().torque_tolerance(bad)), "torque_tolerance", "{bad}");
        }
        let p = b().torque_tolerance(1e-5).build().unwrap();
        assert_eq!(p.torque_sampling().tolerance, 1e-5);
        assert_eq!(
            p.with_via(paper_via()).unwrap().torque_sampling().tolerance,
            1e-5
        );
        let mut l = r.limits.clone();
        l.torque[4] = -1.0;
        assert_eq!(err(b().limits(l)), "limits.torque[4]");
        let mut bc = BoundaryConditions::zero(6);
        bc.end_velocity.pop();
        assert_eq!(err(b().boundary_conditions(bc)), "boundary.end_velocity");
    }

    #[test]
    fn bad_intervals_give_infinite_values_not_a_panic() {
        let p = TrajectoryProblem::builder(RobotModel::puma560(), paper_via())
            .build()
            .unwrap();
        let mut ws = p.workspace();
        let (mut o, mut c) = ([0.0; 3], [0.0; 30]);
        for x in [[1.0, f64::NAN], [1.0, -1.0], [0.0, 1.0]] {
            p.evaluate(&x, &mut ws, &mut o, &mut c);
            assert!(o.iter().chain(&c).all(|v| *v == f64::INFINITY));
        }
        assert!(p.evaluate_details(&[1.0, 0.0]).is_err());
        assert!(p.evaluate_details(&[1.0]).is_err());
        // A valid evaluation afterwards is unaffected.
        p.evaluate(&[1.0, 2.0], &mut ws, &mut o, &mut c);
        let d = p.evaluate_details(&[1.0, 2.0]).unwrap();
        assert_eq!(o, d.objectives.as_array());
        assert_eq!(c.to_vec(), d.constraints);
    }

    /// An overflow (here a link of 1e308 kg, whose weight is not a float64) is an error naming
    /// what overflowed in the details, and `+inf` everywhere (infeasible) for the optimiser, on
    /// the scalar and the lane path alike. The robot's own checks refuse such a mass (at most
    /// [`crate::maxima`]'s), so the model is changed after the problem is built: this is the
    /// evaluation's own defence, behind the loader's.
    #[test]
    fn overflowing_results_are_errors_or_infinite() {
        let mut robot = RobotModel::puma560();
        robot.links[1].mass = 1e308;
        assert!(robot.validate().is_err(), "the loader's check comes first");
        let mut p = TrajectoryProblem::builder(RobotModel::puma560(), paper_via())
            .build()
            .unwrap();
        p.robot = robot;
        p.dynamics = DynamicsModel::new(&p.robot);
        let e = p.evaluate_details(&[1.0, 2.0]).unwrap_err().to_string();
        assert!(
            e.contains("torque ratio of joint") && e.contains("not finite"),
            "{e}"
        );
        let mut ws = p.workspace();
        let (mut o, mut c) = ([0.0; 3], [0.0; 30]);
        p.evaluate(&[1.0, 2.0], &mut ws, &mut o, &mut c);
        assert!(o.iter().chain(&c).all(|v| *v == f64::INFINITY));
        let (mut ob, mut cb) = (vec![0.0; 9], vec![0.0; 90]);
        p.evaluate_batch(&[1.0, 2.0, 1.5, 1.5, 3.0, 3.0], &mut ws, &mut ob, &mut cb);
        assert!(ob.iter().chain(&cb).all(|v| *v == f64::INFINITY));
        // Bounds whose collocation cannot be fitted are refused when the problem is built.
        let far = vec![vec![1e6; 6], vec![-1e6; 6], vec![1e6; 6]];
        let b = TrajectoryProblem::builder(RobotModel::puma560(), far);
        assert!(b.clone().dt_bounds(1e-6, 1e-6).build().is_ok());
        let e = TrajectoryProblem::builder(RobotModel::puma560(), paper_via())
            .dt_bounds(1e-7, 1.0)
            .build()
            .unwrap_err();
        assert!(e.to_string().contains("dt_min"), "{e}");
        let mut v = paper_via();
        v[1][2] = 2e6;
        let e = TrajectoryProblem::builder(RobotModel::puma560(), v)
            .build()
            .unwrap_err();
        assert!(e.to_string().contains("via[1][2]"), "{e}");
    }

    /// The batched (lane) path agrees with the scalar one row by row, gives +inf for invalid
    /// rows, and a row's result does not depend on its batch or position.
    #[test]
    fn batch_path_matches_scalar_and_is_batch_independent() {
        use rand::{RngExt, SeedableRng};
        let via = vec![
            vec![0.5821, -0.3805, -0.8168, 0.6283, -0.9390, 0.2531],
            vec![0.4829, -0.3735, -0.7981, 0.6299, -0.9245, 0.2621],
            vec![0.0383, -0.1212, 0.0608, 0.4289, -0.4005, 0.6502],
            vec![-0.5872, 0.1770, 1.0702, 0.1995, 0.2189, 1.1091],
        ];
        let p = TrajectoryProblem::builder(RobotModel::puma560(), via)
            .build()
            .unwrap();
        let (m, c) = (p.n_vars(), p.n_constraints());
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let rows = 37;
        let mut xs: Vec<f64> = (0..rows * m).map(|_| rng.random_range(0.75..7.0)).collect();
        xs[5 * m + 1] = f64::NAN;
        xs[20 * m] = -1.0;
        let mut ws = p.workspace();
        let (mut ob, mut cb) = (vec![0.0; rows * 3], vec![0.0; rows * c]);
        p.evaluate_batch(&xs, &mut ws, &mut ob, &mut cb);
        let (mut o, mut g) = (vec![0.0; 3], vec![0.0; c]);
        for r in 0..rows {
            p.evaluate(&xs[r * m..(r + 1) * m], &mut ws, &mut o, &mut g);
            assert_eq!(&ob[r * 3..(r + 1) * 3], &o[..], "row {r} objectives");
            // The kinematic constraints bit for bit, the torque ones to rounding.
            let n = p.n_joints();
            assert_eq!(&cb[r * c..r * c + 4 * n], &g[..4 * n], "row {r} kinematic");
            for (a, b) in cb[r * c..(r + 1) * c].iter().zip(&g) {
                assert!(a == b || (a - b).abs() < 1e-10, "row {r}: {a} vs {b}");
            }
        }
        assert!(ob[5 * 3..6 * 3].iter().all(|v| *v == f64::INFINITY));
        assert!(cb[20 * c..21 * c].iter().all(|v| *v == f64::INFINITY));
        // Rows 3.. evaluated as a batch of their own: bit-identical.
        let (mut ob2, mut cb2) = (vec![0.0; (rows - 3) * 3], vec![0.0; (rows - 3) * c]);
        p.evaluate_batch(&xs[3 * m..], &mut ws, &mut ob2, &mut cb2);
        assert_eq!(&ob[3 * 3..], &ob2[..]);
        assert_eq!(&cb[3 * c..], &cb2[..]);
    }

    /// A serial chain of `n` joints: the Puma560's links in turn, the copies past the sixth
    /// with a twist of their own (so chains of any length have general `α` as well as
    /// `0, ±π/2`), and the limits repeated likewise.
    fn chain(n: usize) -> RobotModel {
        let puma = RobotModel::puma560();
        let mut robot = puma.clone();
        robot.links = (0..n)
            .map(|i| {
                let mut l = puma.links[i % 6].clone();
                l.joint_name = crate::robot::default_joint_name(i);
                if i >= 6 {
                    let (_, d) = l.frame.mdh_lengths(1e-12).expect("the Puma560 is MDH");
                    let alpha = 0.3 + 0.4 * i as f64;
                    l.frame = crate::robot::JointFrame::mdh(alpha, 0.1, d, l.frame.theta_offset);
                }
                l
            })
            .collect();
        let lim = &puma.limits;
        let rep = |v: &[f64]| (0..n).map(|i| v[i % 6]).collect::<Vec<f64>>();
        robot.limits = JointLimits {
            angle_lower: rep(&lim.angle_lower),
            angle_upper: rep(&lim.angle_upper),
            velocity: rep(&lim.velocity),
            acceleration: rep(&lim.acceleration),
            jerk: rep(&lim.jerk),
            torque: rep(&lim.torque),
        };
        robot.validate().expect("a valid chain");
        robot
    }

    /// Each lane path forced in turn (AVX-512, AVX2, portable: whichever this CPU runs) gives
    /// bit-identical batches, and every row equals the scalar path within 1e-12 relative (its
    /// kinematic constraints bit for bit):
    /// ragged batches (1, 7, 9, 1,001 rows), robots of 1, 3, 6 and 8 joints, 2 to 32 via
    /// points, intervals at both bounds, monotone via points, whose angle maxima lie
    /// exactly at the last via point (a span end), and symmetric limits or asymmetric angle
    /// ranges with jerk limits (the jerk ratios near 1, so that they bind in some rows).
    #[test]
    fn lane_paths_are_bit_identical_and_match_the_scalar_path() {
        use crate::trajectory::lanes::{SimdPath, with_simd_path};
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(16);
        let paths: Vec<SimdPath> = SimdPath::ALL
            .into_iter()
            .filter(|p| p.runs_here())
            .collect();
        let cases = [
            (1, 2, 1, false, false),
            (1, 9, 7, true, false),
            (3, 5, 9, false, true),
            (6, 6, 1001, false, false),
            (6, 6, 1001, false, true),
            (6, 32, 9, false, true),
            (8, 17, 7, true, true),
            (8, 3, 9, false, false),
        ];
        let (mut asymmetric_rows, mut jerk_bound) = (0, 0);
        for (n, vias, rows, monotone, asymmetric) in cases {
            let via: Vec<Vec<f64>> = (0..vias)
                .map(|k| {
                    (0..n)
                        .map(|_| {
                            if monotone {
                                0.1 + 0.2 * k as f64
                            } else {
                                rng.random_range(-2.0..2.0)
                            }
                        })
                        .collect()
                })
                .collect();
            let mut p = TrajectoryProblem::builder(chain(n), via.clone())
                .build()
                .unwrap();
            let (m, c) = (p.n_vars(), p.n_constraints());
            let (lo, hi) = PAPER_DT_BOUNDS;
            if asymmetric {
                // Ranges shifted off 0 (still holding the via points), and jerk limits at the
                // jerk of the trajectory with every interval at the middle of its bounds.
                let mut limits = p.limits().clone();
                for j in 0..n {
                    let shift = rng.random_range(-0.5..0.5);
                    limits.angle_lower[j] += shift;
                    limits.angle_upper[j] += shift;
                }
                let mid = p.evaluate_details(&vec![0.5 * (lo + hi); m]).unwrap();
                limits.jerk = mid.kinematic.jerk.max_abs.clone();
                p = TrajectoryProblem::builder(chain(n), via)
                    .limits(limits)
                    .build()
                    .unwrap();
                assert!(p.limits().angle_centre().iter().all(|x| *x != 0.0));
            }
            let xs: Vec<f64> = (0..rows * m)
                .map(|i| match (i / m) % 4 {
                    0 => lo,
                    1 => hi,
                    2 => [lo, hi][i % 2],
                    _ => rng.random_range(lo..hi),
                })
                .collect();
            let mut ws = p.workspace();
            let run = |path, ws: &mut TrajectoryWorkspace| {
                let (mut o, mut g) = (vec![0.0; rows * 3], vec![0.0; rows * c]);
                with_simd_path(path, || p.evaluate_batch(&xs, ws, &mut o, &mut g));
                (o, g)
            };
            let (ob, cb) = run(paths[0], &mut ws);
            for &path in &paths[1..] {
                let (o, g) = run(path, &mut ws);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                assert_eq!(
                    bits(&o),
                    bits(&ob),
                    "{path:?} objectives, n {n}, {vias} vias"
                );
                assert_eq!(
                    bits(&g),
                    bits(&cb),
                    "{path:?} constraints, n {n}, {vias} vias"
                );
            }
            let (mut o, mut g) = (vec![0.0; 3], vec![0.0; c]);
            for r in 0..rows {
                p.evaluate(&xs[r * m..(r + 1) * m], &mut ws, &mut o, &mut g);
                if asymmetric {
                    asymmetric_rows += 1;
                    jerk_bound += usize::from(g[3 * n..4 * n].iter().any(|g| *g > 0.0));
                }
                // The kinematic maxima search the same spans in the same order in lanes.
                let kinematic = &cb[r * c..r * c + 4 * n];
                assert_eq!(
                    kinematic,
                    &g[..4 * n],
                    "row {r}, n {n}, {vias} vias: kinematic"
                );
                let batch = ob[r * 3..].iter().zip(&o);
                for (a, b) in batch.chain(cb[r * c..].iter().zip(&g)) {
                    // Objectives, and constraints as ratios g + 1.
                    let scale = a.abs().max(1.0);
                    assert!(
                        (a - b).abs() <= 1e-12 * scale,
                        "row {r}, n {n}, {vias} vias: {a} vs {b}"
                    );
                }
            }
            if monotone && !asymmetric {
                // The angle maximum of every joint is the last via point (a span end).
                let d = p.evaluate_details(&xs[..m]).unwrap();
                let t_end = d.times[m];
                assert!(d.kinematic.angle.t_at.iter().all(|t| *t == t_end));
                let last = 0.1 + 0.2 * (vias - 1) as f64;
                let at_end = |a: &f64| (a - last).abs() <= 1e-12 * last;
                assert!(d.kinematic.angle.max_abs.iter().all(at_end));
            }
        }
        // The jerk limits bind in some rows and not in others.
        assert!(
            jerk_bound > 0 && jerk_bound < asymmetric_rows,
            "{jerk_bound} of {asymmetric_rows} rows over a jerk limit"
        );
    }
}
