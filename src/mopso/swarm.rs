//! [`Mopso`]: the particle swarm as a stepping solver (in the manner of argmin's
//! `Solver::next_iter`): [`Mopso::init`] evaluates the initial swarm, [`Mopso::step`] runs one
//! iteration and returns its [`HistoryRecord`], [`Mopso::finish`] turns the state into a
//! [`RunResult`]. [`Mopso::run`] chains them. Each evaluator call has an ask and a tell half
//! for a caller who evaluates elsewhere: [`Mopso::initial_swarm`] and [`Mopso::init_with`],
//! [`Mopso::ask`] and [`Mopso::tell`].

use std::borrow::Cow;

use super::archive::{Archive, Truncation};
use super::config::{MopsoConfig, Variant};
use super::leader::Leaders;
use super::mutation::mutate;
use super::rng::SwarmRng;
use super::schedules::{inertia, learning_factor, mutation_rate};
use crate::error::{Error, Result};
use crate::eval::{CpuEvaluator, Dims, Evaluations, Evaluator};
use crate::indicators::hypervolume;
use crate::pareto::{constrained_dominates, violation};
use crate::problem::Problem;

mod snapshot;
pub use snapshot::SwarmSnapshot;

/// One solution of the reported front.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Decision vector (length `n_vars`).
    pub x: Vec<f64>,
    /// Objective values (length `k`).
    pub objectives: Vec<f64>,
    /// Constraint values (`g <= 0` satisfied).
    pub constraints: Vec<f64>,
    /// Total violation `Σ max(0, g)` (0 = feasible).
    pub violation: f64,
}

impl Solution {
    /// All constraints satisfied.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

/// Convergence record of one iteration (iteration 0 = the initial swarm). It serialises its
/// floats as their bit patterns ([`crate::f64_bits`]), for checkpoints that restore it exactly.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistoryRecord {
    /// Iteration `k` (0 = initial swarm; refinement rounds continue the count).
    pub iteration: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Archive members.
    pub archive_size: usize,
    /// Feasible particles (candidates) evaluated in this iteration.
    pub swarm_feasible: usize,
    /// Whether the archive holds feasible solutions.
    pub archive_feasible: bool,
    /// Hypervolume of the archive's feasible members against the run's fixed reference point
    /// ([`RunResult::hv_reference`]); `None` for more than 3 objectives.
    #[serde(with = "crate::f64_bits::option")]
    pub hypervolume: Option<f64>,
    /// Smallest value of each objective over the archive.
    #[serde(with = "crate::f64_bits::vec")]
    pub best: Vec<f64>,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The reported front, sorted by the objectives (lexicographically). Only feasible
    /// solutions when any feasible one was found; otherwise the least-violating ones.
    pub front: Vec<Solution>,
    /// The whole archive at the end (the reported front is a subset), in the same order.
    pub archive: Vec<Solution>,
    /// One record per iteration.
    pub history: Vec<HistoryRecord>,
    /// Evaluations made.
    pub evaluations: usize,
    /// Reference point of the hypervolume history.
    pub hv_reference: Vec<f64>,
    /// The evaluator's backend description.
    pub backend: String,
}

/// The multi-objective particle swarm optimiser (improved or traditional, see
/// [`crate::mopso`]).
#[derive(Clone, Debug)]
pub struct Mopso {
    config: MopsoConfig,
}

/// Everything a run carries from one iteration to the next: the swarm, its personal bests,
/// the archive, the random stream and the history. Made by [`Mopso::init`].
#[derive(Clone, Debug)]
pub struct SwarmState {
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Velocity limit per dimension, `velocity_clamp · (x_max,d - x_min,d)`.
    vmax: Vec<f64>,
    x: Vec<f64>,
    vel: Vec<f64>,
    pbest_x: Vec<f64>,
    pbest_f: Vec<f64>,
    pbest_v: Vec<f64>,
    evals: Evaluations,
    viol: Vec<f64>,
    archive: Archive,
    truncation: Truncation,
    rng: SwarmRng,
    leaders: Leaders,
    iteration: usize,
    evaluations: usize,
    hv_reference: Vec<f64>,
    history: Vec<HistoryRecord>,
    feasible_f: Vec<f64>,
    /// Whether [`Mopso::ask`] moved the swarm to positions not yet told (evaluated).
    moved: bool,
}

/// The initial swarm's positions, drawn and waiting for their evaluations
/// ([`Mopso::initial_swarm`], then [`Mopso::init_with`]).
#[derive(Clone, Debug)]
pub struct InitialSwarm {
    dims: Dims,
    lower: Vec<f64>,
    upper: Vec<f64>,
    x: Vec<f64>,
    rng: SwarmRng,
}

impl InitialSwarm {
    /// The positions to evaluate, `population × n_vars`, row-major.
    pub fn positions(&self) -> &[f64] {
        &self.x
    }
}

impl SwarmState {
    /// The archive.
    pub fn archive(&self) -> &Archive {
        &self.archive
    }

    /// Iterations run after the initial swarm.
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// Evaluations made so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The swarm's positions (`population × n_vars`, row-major): after [`Mopso::ask`], those
    /// to evaluate.
    pub fn positions(&self) -> &[f64] {
        &self.x
    }

    /// The box `(lower, upper)` of the decision variables.
    pub fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }

    /// The history so far.
    pub fn history(&self) -> &[HistoryRecord] {
        &self.history
    }

    /// The run's random stream (for stages after the swarm that must stay reproducible).
    pub fn rng_mut(&mut self) -> &mut SwarmRng {
        &mut self.rng
    }

    /// Offers evaluated points from outside the swarm (`x`: `n × n_vars`, with their
    /// evaluations) to the archive, counts them as evaluations and records a history entry
    /// (the next iteration number). Returns the record.
    pub fn offer(&mut self, x: &[f64], evals: &Evaluations) -> Result<&HistoryRecord> {
        self.offer_some(x, evals, &vec![true; evals.n])
    }

    /// [`SwarmState::offer`] for the points with `keep[i]` only; every point of `evals` counts
    /// as evaluated (and in the record's feasible count).
    pub fn offer_some(
        &mut self,
        x: &[f64],
        evals: &Evaluations,
        keep: &[bool],
    ) -> Result<&HistoryRecord> {
        let mut viol = vec![0.0; evals.n];
        let k = self.hv_reference.len();
        let nc = evals.constraints.len().checked_div(evals.n).unwrap_or(0);
        check_evaluations(evals, evals.n, k, nc)?;
        if keep.len() != evals.n {
            return Err(Error::invalid(
                "keep",
                format!("{} flags for {} points", keep.len(), evals.n),
            ));
        }
        violations(evals, k, nc, &mut viol);
        let nv = x.len().checked_div(evals.n).unwrap_or(0);
        // the kept rows of a `w`-wide table (no copy when every row is kept)
        fn rows<'a>(v: &'a [f64], w: usize, keep: &[bool]) -> Cow<'a, [f64]> {
            if keep.iter().all(|&k| k) {
                return Cow::Borrowed(v);
            }
            v.chunks(w.max(1))
                .zip(keep)
                .filter(|(_, k)| **k)
                .flat_map(|(r, _)| r.iter().copied())
                .collect()
        }
        self.archive.update(
            &rows(x, nv, keep),
            &rows(&evals.objectives, k, keep),
            &rows(&evals.constraints, nc, keep),
            &rows(&viol, 1, keep),
            self.truncation,
            &mut self.rng,
        );
        self.iteration += 1;
        self.evaluations += evals.n;
        let swarm_feasible = viol.iter().filter(|&&v| v == 0.0).count();
        self.record(swarm_feasible);
        Ok(self.history.last().expect("just recorded"))
    }

    fn record(&mut self, swarm_feasible: usize) {
        let r = history_record(
            self.iteration,
            self.evaluations,
            swarm_feasible,
            &self.archive,
            &self.hv_reference,
            &mut self.feasible_f,
        );
        self.history.push(r);
    }
}

impl Mopso {
    /// An optimiser with a validated configuration.
    pub fn new(config: MopsoConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The configuration.
    pub fn config(&self) -> &MopsoConfig {
        &self.config
    }

    /// Runs on `problem` with the CPU evaluator.
    pub fn run_problem<P: Problem>(&self, problem: &P) -> Result<RunResult> {
        self.run(&mut CpuEvaluator::new(problem), |_| {})
    }

    /// Runs over the evaluator's box ([`Evaluator::lower_bounds`], [`Evaluator::upper_bounds`]),
    /// evaluating the whole swarm with one evaluator call per iteration: [`Mopso::init`], then
    /// [`Mopso::step`] `iterations` times, then [`Mopso::finish`]. `on_iteration` sees each
    /// history record as it is made (for progress display).
    pub fn run<E: Evaluator + ?Sized>(
        &self,
        evaluator: &mut E,
        mut on_iteration: impl FnMut(&HistoryRecord),
    ) -> Result<RunResult> {
        let mut state = self.init(evaluator)?;
        on_iteration(&state.history[0]);
        for _ in 0..self.config.iterations {
            on_iteration(self.step(&mut state, evaluator)?);
        }
        Ok(self.finish(state, evaluator.backend()))
    }

    /// Validates the problem's sizes and the box, draws the initial swarm (uniform positions,
    /// zero velocities; draws particle by particle, dimension by dimension), evaluates it, and
    /// fills the archive and history record 0.
    pub fn init<E: Evaluator + ?Sized>(&self, evaluator: &mut E) -> Result<SwarmState> {
        self.init_from(evaluator, &[])
    }

    /// [`Mopso::init`] with the first particles at `start` (a warm start from an earlier front:
    /// at most `population` decision vectors inside the box); only the other particles' positions
    /// are drawn. With no `start` it is [`Mopso::init`]. It is [`Mopso::initial_swarm`], one
    /// evaluator call, and [`Mopso::init_with`].
    pub fn init_from<E: Evaluator + ?Sized>(
        &self,
        evaluator: &mut E,
        start: &[Vec<f64>],
    ) -> Result<SwarmState> {
        let initial = self.initial_swarm(
            evaluator.dims(),
            evaluator.lower_bounds(),
            evaluator.upper_bounds(),
            start,
        )?;
        let mut evals = Evaluations::default();
        evaluator.evaluate(&initial.x, &mut evals)?;
        self.init_with(initial, evals)
    }

    /// The ask half of [`Mopso::init_from`] for a problem of sizes `dims` over the box
    /// `[lower, upper]`: validates them, and draws the positions of the initial swarm that
    /// [`InitialSwarm::positions`] asks to be evaluated.
    pub fn initial_swarm(
        &self,
        dims: Dims,
        lower: &[f64],
        upper: &[f64],
        start: &[Vec<f64>],
    ) -> Result<InitialSwarm> {
        let cfg = &self.config;
        let (nv, k) = (dims.n_vars, dims.n_objectives);
        check_bounds(lower, upper, nv)?;
        if k == 0 {
            return Err(Error::invalid("problem", "has no objectives"));
        }
        if (cfg.grid_divisions as u64).checked_pow(k as u32).is_none() {
            return Err(Error::invalid(
                "grid_divisions",
                format!(
                    "{}^{k} grid cells do not fit in 64 bits",
                    cfg.grid_divisions
                ),
            ));
        }
        if let Some(r) = &cfg.hv_reference {
            if r.len() != k {
                return Err(Error::invalid(
                    "hv_reference",
                    format!("has {} values for {k} objectives", r.len()),
                ));
            }
        }
        let n = cfg.population;
        check_start(start, lower, upper, n)?;
        let mut rng = SwarmRng::new(cfg.seed);
        let mut x = vec![0.0; n * nv];
        for (i, xi) in x.chunks_exact_mut(nv).enumerate() {
            match start.get(i) {
                Some(s) => xi.copy_from_slice(s),
                None => {
                    for (d, xd) in xi.iter_mut().enumerate() {
                        *xd = rng.uniform(lower[d], upper[d]);
                    }
                }
            }
        }
        Ok(InitialSwarm {
            dims,
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            x,
            rng,
        })
    }

    /// The tell half of [`Mopso::init_from`]: the initial swarm with `evals`, the evaluations
    /// of its [`InitialSwarm::positions`], fills the archive and history record 0.
    pub fn init_with(&self, initial: InitialSwarm, evals: Evaluations) -> Result<SwarmState> {
        let cfg = &self.config;
        let InitialSwarm {
            dims,
            lower,
            upper,
            x,
            mut rng,
        } = initial;
        let (nv, k, nc) = (dims.n_vars, dims.n_objectives, dims.n_constraints);
        let n = cfg.population;
        let mut viol = vec![0.0; n];
        check_evaluations(&evals, n, k, nc)?;
        violations(&evals, k, nc, &mut viol);
        let truncation = cfg.truncation();
        let mut archive = Archive::new(nv, k, nc, cfg.archive_capacity());
        archive.update(
            &x,
            &evals.objectives,
            &evals.constraints,
            &viol,
            truncation,
            &mut rng,
        );
        if archive.is_empty() {
            return Err(Error::invalid(
                "problem",
                "no particle of the initial swarm has finite objectives and constraints",
            ));
        }
        let hv_reference = match &cfg.hv_reference {
            Some(r) => r.clone(),
            None => swarm_maximum(&evals.objectives, k),
        };
        let mut state = SwarmState {
            vmax: lower
                .iter()
                .zip(&upper)
                .map(|(l, u)| cfg.velocity_clamp * (u - l))
                .collect(),
            lower,
            upper,
            vel: vec![0.0; n * nv],
            pbest_x: x.clone(),
            pbest_f: evals.objectives.clone(),
            pbest_v: viol.clone(),
            x,
            evals,
            archive,
            truncation,
            rng,
            leaders: Leaders::default(),
            iteration: 0,
            evaluations: n,
            hv_reference,
            history: Vec::with_capacity(cfg.iterations + 1),
            feasible_f: Vec::new(),
            viol,
            moved: false,
        };
        let feasible = state.viol.iter().filter(|&&v| v == 0.0).count();
        state.record(feasible);
        Ok(state)
    }

    /// One iteration `k = iteration + 1 <= iterations` (see [`crate::mopso`] for its steps and
    /// the order of its draws): [`Mopso::ask`], one evaluator call, [`Mopso::tell`]. Returns
    /// the iteration's history record.
    pub fn step<'s, E: Evaluator + ?Sized>(
        &self,
        state: &'s mut SwarmState,
        evaluator: &mut E,
    ) -> Result<&'s HistoryRecord> {
        self.ask(state)?;
        evaluator.evaluate(&state.x, &mut state.evals)?;
        self.settle(state)
    }

    /// The ask half of iteration `k = iteration + 1 <= iterations`: leaders, the swarm update
    /// (eq. 49-50) and mutation (eq. 55-57). Returns the new positions (`population × n_vars`,
    /// row-major) to be evaluated and handed to [`Mopso::tell`]. Past the configured
    /// iterations it is an error (the schedules of eq. 55, 58 and 59 end there), and so is a
    /// second ask before the tell.
    pub fn ask<'s>(&self, state: &'s mut SwarmState) -> Result<&'s [f64]> {
        let cfg = &self.config;
        let (m, it) = (cfg.iterations, state.iteration + 1);
        if it > m {
            return Err(Error::invalid(
                "iterations",
                format!("the run has done its {m} iterations"),
            ));
        }
        if state.moved {
            return Err(Error::invalid(
                "ask",
                format!("iteration {it}'s positions are asked already; tell their evaluations"),
            ));
        }
        let nv = state.lower.len();
        let k = state.hv_reference.len();
        let coefficients = match cfg.algorithm {
            Variant::Improved => Coefficients {
                w: inertia(it, m, cfg.w_max, cfg.w_min),
                c1: learning_factor(it, m, cfg.c1_start, cfg.c1_end),
                c2: learning_factor(it, m, cfg.c2_start, cfg.c2_end),
                pm: mutation_rate(it, m, cfg.h),
            },
            Variant::Traditional => Coefficients {
                w: cfg.w,
                c1: cfg.c1,
                c2: cfg.c2,
                pm: 0.0,
            },
        };
        let s = &mut *state;
        if cfg.algorithm == Variant::Improved {
            s.leaders.prepare(
                s.archive.all_objectives(),
                k,
                cfg.grid_divisions,
                cfg.alpha,
                cfg.beta,
            );
        }
        // draws per particle, in order: leader, (r1, r2) per dimension, mutation
        for i in 0..cfg.population {
            let leader = match cfg.algorithm {
                Variant::Improved => s.leaders.pick(&mut s.rng),
                Variant::Traditional => s.rng.index(s.archive.len()),
            };
            let rows = i * nv..(i + 1) * nv;
            move_particle(
                &mut s.x[rows.clone()],
                &mut s.vel[rows.clone()],
                &s.pbest_x[rows],
                s.archive.position(leader),
                Bounds {
                    lower: &s.lower,
                    upper: &s.upper,
                    vmax: &s.vmax,
                },
                coefficients,
                &mut s.rng,
            );
        }
        s.moved = true;
        Ok(&s.x)
    }

    /// The tell half of an iteration: `evals`, the evaluations of the positions
    /// [`Mopso::ask`] returned, update the personal bests and the archive. Returns the
    /// iteration's history record. Without an ask before it, it is an error.
    pub fn tell<'s>(
        &self,
        state: &'s mut SwarmState,
        evals: &Evaluations,
    ) -> Result<&'s HistoryRecord> {
        if !state.moved {
            return Err(Error::invalid(
                "tell",
                "no positions were asked since the last tell",
            ));
        }
        state.evals.clone_from(evals);
        self.settle(state)
    }

    /// Personal bests and the archive from the evaluations in `state.evals` of the positions
    /// [`Mopso::ask`] moved the swarm to; ends the iteration.
    fn settle<'s>(&self, state: &'s mut SwarmState) -> Result<&'s HistoryRecord> {
        let cfg = &self.config;
        let s = &mut *state;
        let nv = s.lower.len();
        let k = s.hv_reference.len();
        let nc = s.archive.n_constraints();
        check_evaluations(&s.evals, cfg.population, k, nc)?;
        s.moved = false;
        violations(&s.evals, k, nc, &mut s.viol);
        for i in 0..cfg.population {
            let fi = &s.evals.objectives[i * k..(i + 1) * k];
            let pf = &mut s.pbest_f[i * k..(i + 1) * k];
            if replaces_personal_best(fi, s.viol[i], pf, s.pbest_v[i], &mut s.rng) {
                pf.copy_from_slice(fi);
                s.pbest_v[i] = s.viol[i];
                s.pbest_x[i * nv..(i + 1) * nv].copy_from_slice(&s.x[i * nv..(i + 1) * nv]);
            }
        }
        s.archive.update(
            &s.x,
            &s.evals.objectives,
            &s.evals.constraints,
            &s.viol,
            s.truncation,
            &mut s.rng,
        );
        s.iteration += 1;
        s.evaluations += cfg.population;
        let feasible = s.viol.iter().filter(|&&v| v == 0.0).count();
        s.record(feasible);
        Ok(s.history.last().expect("just recorded"))
    }

    /// The result of a run: the archive sorted by the objectives (as the front and as the
    /// archive), the history, the evaluation count and `backend`, the description of the
    /// evaluator that ran ([`Evaluator::backend`]).
    pub fn finish(&self, state: SwarmState, backend: String) -> RunResult {
        let archive = sorted_members(&state.archive);
        RunResult {
            front: archive.clone(),
            archive,
            history: state.history,
            evaluations: state.evaluations,
            hv_reference: state.hv_reference,
            backend,
        }
    }
}

/// The archive's members, sorted lexicographically by their objectives.
pub fn sorted_members(archive: &Archive) -> Vec<Solution> {
    let mut members: Vec<Solution> = (0..archive.len())
        .map(|i| Solution {
            x: archive.position(i).to_vec(),
            objectives: archive.objectives(i).to_vec(),
            constraints: archive.constraints(i).to_vec(),
            violation: archive.violation(i),
        })
        .collect();
    sort_by_objectives(&mut members);
    members
}

/// Sorts solutions lexicographically by their objectives (`total_cmp`).
pub fn sort_by_objectives(members: &mut [Solution]) {
    members.sort_by(|a, b| {
        a.objectives
            .iter()
            .zip(&b.objectives)
            .map(|(p, q)| p.total_cmp(q))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
}

/// Inertia weight, learning factors and mutation rate of one iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Coefficients {
    /// Inertia weight `w` (eq. 58 or constant).
    pub w: f64,
    /// Individual learning factor `c1` (eq. 59 or constant).
    pub c1: f64,
    /// Group learning factor `c2` (eq. 59 or constant).
    pub c2: f64,
    /// Mutation probability `pm` (eq. 55; 0 = no mutation).
    pub pm: f64,
}

/// The box and the velocity limit of the swarm update.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounds<'a> {
    pub lower: &'a [f64],
    pub upper: &'a [f64],
    /// `|v_d| <= vmax_d`.
    pub vmax: &'a [f64],
}

/// Moves one particle: per dimension `d` draws `r1, r2` (in that order) and applies eq. 49
/// with the velocity clamped to `±vmax_d`, then eq. 50; a position outside the box is clamped
/// to it and that velocity component set to 0 (an absorbing wall). Then the adaptive mutation
/// (eq. 55-57) when `pm > 0`.
pub(crate) fn move_particle(
    x: &mut [f64],
    v: &mut [f64],
    pbest: &[f64],
    leader: &[f64],
    bounds: Bounds<'_>,
    c: Coefficients,
    rng: &mut SwarmRng,
) {
    for d in 0..x.len() {
        let (r1, r2) = (rng.unit(), rng.unit());
        // eq. 49, with |v| <= vmax
        let vd = c.w * v[d] + c.c1 * r1 * (pbest[d] - x[d]) + c.c2 * r2 * (leader[d] - x[d]);
        let mut vd = vd.clamp(-bounds.vmax[d], bounds.vmax[d]);
        // eq. 50, then the box: clamp the position and stop that velocity component
        let mut xd = x[d] + vd;
        if xd < bounds.lower[d] || xd > bounds.upper[d] {
            xd = xd.clamp(bounds.lower[d], bounds.upper[d]);
            vd = 0.0;
        }
        x[d] = xd;
        v[d] = vd;
    }
    if c.pm > 0.0 {
        mutate(x, bounds.lower, bounds.upper, c.pm, rng);
    }
}

/// The personal-best rule (Coello et al. 2004): the new position `(f, v)` replaces the
/// personal best `(pf, pv)` when it constraint-dominates it; it does not when the personal
/// best constraint-dominates it or when it is unusable (infinite violation); otherwise a fair
/// coin decides (the only case that draws).
pub(crate) fn replaces_personal_best(
    f: &[f64],
    v: f64,
    pf: &[f64],
    pv: f64,
    rng: &mut SwarmRng,
) -> bool {
    if constrained_dominates(f, v, pf, pv) {
        true
    } else if constrained_dominates(pf, pv, f, v) || v == f64::INFINITY {
        false
    } else {
        rng.unit() < 0.5
    }
}

fn check_bounds(lower: &[f64], upper: &[f64], nv: usize) -> Result<()> {
    if nv == 0 {
        return Err(Error::invalid("problem", "has no decision variables"));
    }
    for (name, b) in [("lower bounds", lower), ("upper bounds", upper)] {
        if b.len() != nv {
            return Err(Error::invalid(
                name,
                format!("{} values for {nv} variables", b.len()),
            ));
        }
    }
    for d in 0..nv {
        if !(lower[d].is_finite() && upper[d].is_finite() && lower[d] <= upper[d]) {
            return Err(Error::invalid(
                format!("bounds[{d}]"),
                format!(
                    "[{}, {}] is not a finite, non-inverted interval",
                    lower[d], upper[d]
                ),
            ));
        }
    }
    Ok(())
}

/// Checks the positions of a warm start: at most `population` of them, each of the box's
/// dimension and inside it. The error names the position at fault.
fn check_start(start: &[Vec<f64>], lower: &[f64], upper: &[f64], population: usize) -> Result<()> {
    if start.len() > population {
        return Err(Error::invalid(
            "initial positions",
            format!("{} for a population of {population}", start.len()),
        ));
    }
    for (i, s) in start.iter().enumerate() {
        if s.len() != lower.len() {
            return Err(Error::invalid(
                format!("initial position {i}"),
                format!("has {} values for {} variables", s.len(), lower.len()),
            ));
        }
        if let Some(d) = (0..s.len()).find(|&d| !(lower[d] <= s[d] && s[d] <= upper[d])) {
            return Err(Error::invalid(
                format!("initial position {i}"),
                format!(
                    "value {d} = {} is outside [{}, {}]",
                    s[d], lower[d], upper[d]
                ),
            ));
        }
    }
    Ok(())
}

/// Checks that an evaluator answered `n` rows of `k` objectives and `nc` constraints.
fn check_evaluations(evals: &Evaluations, n: usize, k: usize, nc: usize) -> Result<()> {
    if evals.n != n || evals.objectives.len() != n * k || evals.constraints.len() != n * nc {
        return Err(Error::invalid(
            "evaluator",
            format!(
                "returned {} particles ({} objectives, {} constraints) for {n}",
                evals.n,
                evals.objectives.len(),
                evals.constraints.len()
            ),
        ));
    }
    Ok(())
}

/// Each row's total violation: infinite for a non-finite objective, so such a particle never
/// leads or enters the archive.
fn violations(evals: &Evaluations, k: usize, nc: usize, viol: &mut [f64]) {
    for (i, v) in viol.iter_mut().enumerate() {
        let finite = evals.objectives[i * k..(i + 1) * k]
            .iter()
            .all(|f| f.is_finite());
        *v = if finite {
            violation(&evals.constraints[i * nc..(i + 1) * nc])
        } else {
            f64::INFINITY
        };
    }
}

/// Componentwise maximum of the finite objective values of a swarm (the default hypervolume
/// reference point).
fn swarm_maximum(objectives: &[f64], k: usize) -> Vec<f64> {
    let mut r = vec![f64::NEG_INFINITY; k];
    for f in objectives.chunks_exact(k) {
        if f.iter().all(|v| v.is_finite()) {
            for (ri, fi) in r.iter_mut().zip(f) {
                *ri = ri.max(*fi);
            }
        }
    }
    r.iter_mut()
        .filter(|v| !v.is_finite())
        .for_each(|v| *v = 0.0);
    r
}

fn history_record(
    iteration: usize,
    evaluations: usize,
    swarm_feasible: usize,
    archive: &Archive,
    hv_reference: &[f64],
    feasible_f: &mut Vec<f64>,
) -> HistoryRecord {
    let k = hv_reference.len();
    feasible_f.clear();
    let mut best = vec![f64::INFINITY; k];
    for i in 0..archive.len() {
        let f = archive.objectives(i);
        for (b, fi) in best.iter_mut().zip(f) {
            *b = b.min(*fi);
        }
        if archive.violation(i) == 0.0 {
            feasible_f.extend_from_slice(f);
        }
    }
    HistoryRecord {
        iteration,
        evaluations,
        archive_size: archive.len(),
        swarm_feasible,
        archive_feasible: !feasible_f.is_empty(),
        hypervolume: if k <= 3 {
            hypervolume(feasible_f, hv_reference).ok()
        } else {
            None
        },
        best,
    }
}
