//! [`Planner`]: a planned run as ask and tell (pymoo's `ask`/`tell`; argmin's
//! `init`/`next_iter`/`terminate`), for a caller who evaluates the batches anywhere: another
//! process, a cluster, a GPU it owns. [`super::plan_with`] is this loop with an [`Evaluator`].

use super::front::refined_result;
use super::phases::{Context, InitialPhase, Next, PhaseBatch, RefinementPhase, SwarmPhase};
use super::{Method, PlanConfig, PlanState, Planned, RefineStats, Refinement, Start};
use crate::error::{Error, Result};
use crate::eval::{Dims, Evaluations, Evaluator};
use crate::mopso::Mopso;

/// The phase a [`Planner`] is in.
#[derive(Clone, Debug)]
enum Stage {
    /// The initial swarm, drawn, waiting for its evaluations.
    Initial(InitialPhase),
    /// The swarm's iterations.
    Swarm(SwarmPhase),
    /// The refinement's rounds, exploring or polishing.
    Refinement(Box<RefinementPhase>),
    /// The search is over.
    Done,
}

impl Stage {
    /// The stage after the swarm's iterations: the exploring refinement, or the end for the
    /// paper's method.
    fn after_swarm(ctx: &Context) -> Result<Self> {
        Ok(match ctx.config.method {
            Method::Refined => Stage::Refinement(Box::new(RefinementPhase::new(ctx)?)),
            Method::Paper => Stage::Done,
        })
    }
}

/// A batch of decision vectors to evaluate, from [`Planner::ask`].
#[derive(Clone, Copy, Debug)]
pub struct Batch<'a> {
    /// The batch's number (0 for the first of a fresh run); [`Planner::tell`] takes it back
    /// with the evaluations.
    pub id: u64,
    /// The decision vectors, `len × n_vars`, row-major (for the trajectory problem, the time
    /// intervals \[s\]).
    pub x: &'a [f64],
    /// Decision variables per row.
    pub n_vars: usize,
}

impl Batch<'_> {
    /// Rows (decision vectors) in the batch.
    pub fn len(&self) -> usize {
        self.x.len().checked_div(self.n_vars).unwrap_or(0)
    }

    /// Whether the batch has no rows (never, for a batch [`Planner::ask`] returns).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A planned run as ask and tell: [`Planner::ask`] gives the next batch (one generation: the
/// initial swarm, a swarm iteration or a refinement round), the caller evaluates it and hands
/// the evaluations back with [`Planner::tell`], until `ask` gives `None`; [`Planner::finish`]
/// chooses the front. Given the answers of the evaluator [`super::plan`] would use, it gives
/// the same front, bit for bit: `plan` is this loop.
///
/// ```
/// use trajswarm::eval::{CpuEvaluator, Evaluations, Evaluator};
/// use trajswarm::mopso::MopsoConfig;
/// use trajswarm::planner::{PlanConfig, Planner, Start, plan};
/// use trajswarm::problem::zdt::{Zdt, ZdtKind};
///
/// let problem = Zdt::new(ZdtKind::Zdt2);
/// let config = PlanConfig {
///     swarm: MopsoConfig { population: 20, archive: 10, ..MopsoConfig::default() },
///     budget: Some(1_000),
///     ..PlanConfig::default()
/// };
/// let mut evaluator = CpuEvaluator::new(&problem); // or a cluster, a GPU, another process
/// let mut planner = Planner::for_evaluator(&config, &evaluator, Start::Fresh(Vec::new()))?;
/// let mut evals = Evaluations::default();
/// while let Some(batch) = planner.ask()? {
///     let id = batch.id;
///     evaluator.evaluate(batch.x, &mut evals)?;
///     planner.tell(id, &evals)?;
/// }
/// let asked = planner.finish(evaluator.backend())?;
/// let planned = plan(&config, &mut evaluator, |_| {})?;
/// assert_eq!(asked.result.front, planned.result.front);
/// # Ok::<(), trajswarm::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Planner {
    ctx: Context,
    /// The run's state; `None` until the initial swarm is told.
    state: Option<PlanState>,
    stage: Stage,
    /// The number of the next batch.
    next_id: u64,
    /// Whether the batch `next_id - 1` is asked and not told yet.
    pending: bool,
}

impl Planner {
    /// A run of `config` for a problem of sizes `dims` over the box `[lower, upper]` (length
    /// `n_vars` each), from `start`. Errors (before any evaluation) name the setting at fault.
    pub fn new(
        config: &PlanConfig,
        dims: Dims,
        lower: &[f64],
        upper: &[f64],
        start: Start,
    ) -> Result<Self> {
        let swarm = config.resolved_swarm()?;
        let mopso = Mopso::new(swarm)?;
        // before any evaluation: a target must have one value per objective
        let k = dims.n_objectives;
        if let Some((i, t)) = config
            .improve_on
            .iter()
            .enumerate()
            .find(|(_, t)| t.len() != k)
        {
            return Err(Error::invalid(
                format!("improve_on[{i}]"),
                format!("has {} values for {k} objectives", t.len()),
            ));
        }
        let ctx = Context::new(config, mopso, dims, lower, upper);
        let (state, stage, next_id) = match start {
            Start::Fresh(seeds) => {
                let initial = ctx.mopso.initial_swarm(dims, lower, upper, &seeds)?;
                (None, Stage::Initial(InitialPhase(initial)), 0)
            }
            Start::Resume(snap) => {
                let state =
                    PlanState::restore(*snap, &ctx.mopso, &config.improve_on, dims, lower, upper)?;
                let swarming = state.swarm.iteration() < ctx.mopso.config().iterations;
                let stage = if swarming {
                    Stage::Swarm(SwarmPhase)
                } else {
                    Stage::after_swarm(&ctx)?
                };
                let generations = state.swarm.history().len() as u64;
                (Some(state), stage, generations)
            }
        };
        Ok(Self {
            ctx,
            state,
            stage,
            next_id,
            pending: false,
        })
    }

    /// [`Planner::new`] for the problem `evaluator` evaluates: its sizes and its box.
    pub fn for_evaluator<E: Evaluator + ?Sized>(
        config: &PlanConfig,
        evaluator: &E,
        start: Start,
    ) -> Result<Self> {
        Self::new(
            config,
            evaluator.dims(),
            evaluator.lower_bounds(),
            evaluator.upper_bounds(),
            start,
        )
    }

    /// The next batch to evaluate, or `None` when the search is over (the budget spent, or
    /// nothing left to refine). Asking again before the batch is told is an error.
    pub fn ask(&mut self) -> Result<Option<Batch<'_>>> {
        if self.pending {
            return Err(Error::invalid(
                "ask",
                format!(
                    "batch {} is out; tell its evaluations first",
                    self.next_id - 1
                ),
            ));
        }
        loop {
            let next = match (&mut self.stage, &mut self.state) {
                (Stage::Initial(_), _) => Next::Evaluate,
                (Stage::Swarm(p), Some(state)) => p.ask(state, &self.ctx)?,
                (Stage::Refinement(p), Some(state)) => p.ask(state, &self.ctx)?,
                (Stage::Done, _) => return Ok(None),
                (_, None) => unreachable!("only the initial swarm runs without a state"),
            };
            match next {
                Next::Evaluate => break,
                Next::Over => {
                    self.stage = match std::mem::replace(&mut self.stage, Stage::Done) {
                        Stage::Swarm(_) => Stage::after_swarm(&self.ctx)?,
                        Stage::Refinement(p) => Stage::Refinement(Box::new(p.polish())),
                        other => other,
                    }
                }
                Next::Stop => {
                    self.stage = Stage::Done;
                    return Ok(None);
                }
            }
        }
        let state = self.state.as_ref();
        let x = match &self.stage {
            Stage::Initial(p) => p.batch(state),
            Stage::Swarm(p) => p.batch(state),
            Stage::Refinement(p) => p.batch(state),
            Stage::Done => unreachable!("a batch was asked"),
        };
        self.pending = true;
        self.next_id += 1;
        Ok(Some(Batch {
            id: self.next_id - 1,
            x,
            n_vars: self.ctx.dims.n_vars,
        }))
    }

    /// Hands back `evals`, the evaluations of batch `id` (its rows in the batch's order, with
    /// the problem's objectives and constraints). A batch other than the one asked, a tell
    /// without an ask, or evaluations of the wrong sizes are errors.
    pub fn tell(&mut self, id: u64, evals: &Evaluations) -> Result<()> {
        if !self.pending {
            return Err(Error::invalid("tell", "no batch is out; ask for one first"));
        }
        let out = self.next_id - 1;
        if id != out {
            return Err(Error::invalid(
                "tell",
                format!("batch {id} was handed back, but batch {out} is out"),
            ));
        }
        let Dims {
            n_objectives: k,
            n_constraints: nc,
            ..
        } = self.ctx.dims;
        if evals.objectives.len() != evals.n * k || evals.constraints.len() != evals.n * nc {
            return Err(Error::invalid(
                "tell",
                format!(
                    "{} objective and {} constraint values for {} rows of {k} and {nc}",
                    evals.objectives.len(),
                    evals.constraints.len(),
                    evals.n
                ),
            ));
        }
        match (&mut self.stage, &mut self.state) {
            (Stage::Initial(InitialPhase(initial)), _) => {
                let swarm = self.ctx.mopso.init_with(initial.clone(), evals.clone())?;
                self.state = Some(PlanState {
                    swarm,
                    refinement: Refinement::default(),
                });
                self.stage = Stage::Swarm(SwarmPhase);
            }
            (Stage::Swarm(p), Some(state)) => p.tell(state, &self.ctx, evals)?,
            (Stage::Refinement(p), Some(state)) => p.tell(state, &self.ctx, evals)?,
            _ => unreachable!("a batch is out"),
        }
        self.pending = false;
        Ok(())
    }

    /// One generation with `evaluator`: the next batch asked, evaluated into `evals` in one
    /// call and told. Returns the batch's rows, or `None` when the search is over.
    pub fn step<E: Evaluator + ?Sized>(
        &mut self,
        evaluator: &mut E,
        evals: &mut Evaluations,
    ) -> Result<Option<usize>> {
        let Some(batch) = self.ask()? else {
            return Ok(None);
        };
        let (id, rows) = (batch.id, batch.len());
        evaluator.evaluate(batch.x, evals)?;
        self.tell(id, evals)?;
        Ok(Some(rows))
    }

    /// The run between two batches (its last history record, its snapshot for a checkpoint);
    /// `None` before the initial swarm is told and while a batch is out.
    pub fn state(&self) -> Option<&PlanState> {
        self.state.as_ref().filter(|_| !self.pending)
    }

    /// Whether the search is over: [`Planner::ask`] gives no more batches.
    pub fn is_done(&self) -> bool {
        matches!(self.stage, Stage::Done)
    }

    /// Evaluations told so far.
    pub fn evaluations(&self) -> usize {
        self.state.as_ref().map_or(0, |s| s.swarm.evaluations())
    }

    /// The run's result from the batches told so far (a batch still out is dropped): the
    /// reported front, the archive, the history. `backend` names the evaluator that ran
    /// ([`Evaluator::backend`]). Before the initial swarm is told it is an error.
    pub fn finish(self, backend: String) -> Result<Planned> {
        let state = self
            .state
            .ok_or_else(|| Error::invalid("finish", "the initial swarm has not been evaluated"))?;
        let swarm = self.ctx.mopso.config().clone();
        match self.ctx.config.method {
            Method::Paper => Ok(Planned {
                result: self.ctx.mopso.finish(state.swarm, backend),
                refine: RefineStats::default(),
                swarm,
                interrupted: false,
            }),
            Method::Refined => refined_result(&self.ctx.config, &self.ctx.mopso, state, backend),
        }
    }
}
