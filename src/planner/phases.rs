//! The phases of a planned run, over one shared budget of evaluations: the initial swarm, the
//! swarm's iterations ([`SwarmPhase`]), the refinement's exploring rounds and the polish
//! ([`RefinementPhase`]). Each generation of a phase is an ask ([`Next::Evaluate`]: a batch of
//! decision vectors, [`PhaseBatch::batch`]) and a tell (their evaluations); a phase also says
//! when it is over ([`Next::Over`]: the next phase begins) or when the whole search is
//! ([`Next::Stop`]). [`super::Planner`] runs them in turn.

use std::collections::HashSet;

use super::front::closest;
use super::{HV_REFERENCE, PlanConfig, PlanState, Refinement};
use crate::error::Result;
use crate::eval::{Dims, Evaluations};
use crate::mopso::{InitialSwarm, Mopso, MopsoConfig, Solution, sorted_members};
use crate::pareto::Normalisation;
use crate::refine::{FULL_PATTERN_MAX_VARS, FrontSpace, Goal, Member, Mode, Poll, achievement};

/// What a phase asks for next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Next {
    /// Evaluate the phase's batch ([`PhaseBatch::batch`]) and tell it the evaluations.
    Evaluate,
    /// The phase is over; the next one begins.
    Over,
    /// The search is over: the budget is spent, nothing feasible is left to refine, or every
    /// member has converged.
    Stop,
}

/// What every phase of a run reads: the configuration, the swarm it resolves to, the
/// problem's sizes and the evaluation count from which the refinement polishes.
#[derive(Clone, Debug)]
pub(super) struct Context {
    pub config: PlanConfig,
    pub mopso: Mopso,
    pub dims: Dims,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub polish_start: usize,
}

impl Context {
    /// The context of `config` (its swarm resolved, `mopso`) for a problem of `dims` over
    /// `[lower, upper]`.
    pub fn new(
        config: &PlanConfig,
        mopso: Mopso,
        dims: Dims,
        lower: &[f64],
        upper: &[f64],
    ) -> Self {
        let polish_start = polish_start(config, mopso.config(), dims.n_vars);
        Self {
            config: config.clone(),
            mopso,
            dims,
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            polish_start,
        }
    }
}

/// A phase's batch, between its ask and its tell.
pub(super) trait PhaseBatch {
    /// The decision vectors of the last [`Next::Evaluate`] (`count × n_vars`, row-major).
    fn batch<'a>(&'a self, state: Option<&'a PlanState>) -> &'a [f64];
}

/// The initial swarm: one batch, whose tell makes the run's state.
#[derive(Clone, Debug)]
pub(super) struct InitialPhase(pub InitialSwarm);

impl PhaseBatch for InitialPhase {
    fn batch<'a>(&'a self, _: Option<&'a PlanState>) -> &'a [f64] {
        self.0.positions()
    }
}

/// The swarm's iterations, one batch each ([`Mopso::ask`], [`Mopso::tell`]), until the
/// configured iterations are done.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct SwarmPhase;

impl SwarmPhase {
    /// The next iteration's positions, or [`Next::Over`] after the last iteration.
    pub fn ask(&mut self, state: &mut PlanState, ctx: &Context) -> Result<Next> {
        if state.swarm.iteration() >= ctx.mopso.config().iterations {
            return Ok(Next::Over);
        }
        ctx.mopso.ask(&mut state.swarm)?;
        Ok(Next::Evaluate)
    }

    /// The iteration's evaluations.
    pub fn tell(
        &mut self,
        state: &mut PlanState,
        ctx: &Context,
        evals: &Evaluations,
    ) -> Result<()> {
        ctx.mopso.tell(&mut state.swarm, evals).map(|_| ())
    }
}

impl PhaseBatch for SwarmPhase {
    fn batch<'a>(&'a self, state: Option<&'a PlanState>) -> &'a [f64] {
        state.map_or(&[], |s| s.swarm.positions())
    }
}

/// Rounds of the refinement, one batch each: exploring until the evaluation count reaches
/// [`Context::polish_start`] (then [`Next::Over`]), or, with `polish`, polishing the
/// would-be-reported front (chosen once) until the search is over (see the module docs of
/// [`super`]).
#[derive(Clone, Debug)]
pub(super) struct RefinementPhase {
    polish: bool,
    poll: Poll,
    /// The objective space of the polish round asked and not told yet.
    space: Option<FrontSpace>,
}

impl RefinementPhase {
    /// The exploring refinement of the run of `ctx`.
    pub fn new(ctx: &Context) -> Result<Self> {
        Ok(Self {
            polish: false,
            poll: Poll::new(ctx.config.poll, &ctx.lower, &ctx.upper)?,
            space: None,
        })
    }

    /// The polish that follows this exploring refinement.
    pub fn polish(self) -> Self {
        Self {
            polish: true,
            space: None,
            ..self
        }
    }

    /// The next round's candidates (see [`Poll::ask`]). Until the polish the members are
    /// chosen again before every round; the polish chooses its front once and polishes it
    /// until every member has converged.
    pub fn ask(&mut self, state: &mut PlanState, ctx: &Context) -> Result<Next> {
        let config = &ctx.config;
        let (swarm, r) = (&mut state.swarm, &mut state.refinement);
        if !self.polish && swarm.evaluations() >= ctx.polish_start {
            return Ok(Next::Over);
        }
        let poll = &mut self.poll;
        let left = config.budget().saturating_sub(swarm.evaluations());
        if left < poll.candidates_per_member() {
            return Ok(Next::Stop);
        }
        // the members beating `improve_on` first (a round that hits the budget polls them
        // first), then the front's members
        let targets = config.improve_on.len();
        let archive = sorted_members(swarm.archive());
        if archive.is_empty() || !archive[0].feasible() {
            return Ok(Next::Stop); // nothing feasible to refine
        }
        if r.members.is_empty() {
            r.members.extend(config.improve_on.iter().map(|t| {
                let s = closest(&archive, t);
                poll.member(&s.x, &s.objectives, &s.constraints, Goal::Beat(t.clone()))
            }));
        }
        // a member beating a target moves to the archive's closest point to it when that is
        // closer than its own (the front's members and their candidates pass near the targets
        // too), keeping its step
        for (m, t) in r.members[..targets].iter_mut().zip(&config.improve_on) {
            let s = closest(&archive, t);
            if achievement(&s.objectives, t) < achievement(&m.f, t) {
                *m = Member {
                    step: m.step.max(poll.config().min_step),
                    moves: m.moves,
                    ..poll.member(&s.x, &s.objectives, &s.constraints, Goal::Beat(t.clone()))
                };
            }
        }
        if !r.polished {
            let size = ctx.mopso.config().archive;
            if !choose_members(r, poll, size, &config.improve_on, &archive, self.polish)? {
                return Ok(Next::Stop); // every member of the archive has converged
            }
            r.polished = self.polish;
        }
        let k = ctx.dims.n_objectives;
        self.space = self.polish.then(|| FrontSpace {
            normalisation: Normalisation::of(
                archive
                    .iter()
                    .filter(|s| s.feasible())
                    .map(|s| s.objectives.as_slice()),
                k,
            ),
            reference: vec![HV_REFERENCE; k],
            keep_beating: config.improve_on.clone(),
        });
        let x = poll.ask(&r.members, left, !self.polish, swarm.rng_mut());
        Ok(if x.is_empty() {
            Next::Stop
        } else {
            Next::Evaluate
        })
    }

    /// The round's evaluations: the members move ([`Poll::tell`]), and the candidates join the
    /// archive (in the polish only the members' moves: an unpolished candidate would be
    /// reported).
    pub fn tell(&mut self, state: &mut PlanState, _: &Context, evals: &Evaluations) -> Result<()> {
        let (swarm, r) = (&mut state.swarm, &mut state.refinement);
        let mode = self.space.as_ref().map_or(Mode::Explore, Mode::Polish);
        let (x, evals, accepted) = self.poll.tell(&mut r.members, evals, mode)?;
        r.stats.evaluations += evals.n;
        r.stats.rounds += 1;
        if self.polish {
            swarm.offer_some(x, evals, accepted)?;
        } else {
            swarm.offer(x, evals)?;
        }
        Ok(())
    }
}

impl PhaseBatch for RefinementPhase {
    fn batch<'a>(&'a self, _: Option<&'a PlanState>) -> &'a [f64] {
        self.poll.candidates()
    }
}

/// Chooses the front's members of the next round (after the members beating `improve_on`)
/// from the sorted `archive`: `size` of them by hypervolume contribution among those not
/// refined to convergence, or, for the polish, the would-be-reported front (its converged
/// members at rest, as their neighbours' neighbours). A member chosen again, now or in a later
/// round, keeps its step and pattern move. `false` when every archive member has converged.
fn choose_members(
    r: &mut Refinement,
    poll: &Poll,
    size: usize,
    improve_on: &[Vec<f64>],
    archive: &[Solution],
    polish: bool,
) -> Result<bool> {
    let targets = improve_on.len();
    if r.members.len() > targets && !r.members[targets..].iter().any(|m| m.active(poll.config())) {
        r.stats.restarts += 1;
    }
    r.converged.extend(
        r.members[targets..]
            .iter()
            .filter(|m| !m.active(poll.config()))
            .map(|m| bits(&m.x)),
    );
    let fresh: Vec<Solution> = archive
        .iter()
        .filter(|s| !r.converged.contains(&bits(&s.x)))
        .cloned()
        .collect();
    if fresh.is_empty() {
        return Ok(false);
    }
    let front = if polish {
        let feasible: Vec<Solution> = archive.iter().filter(|s| s.feasible()).cloned().collect();
        let beaten = super::front::beaten_targets(improve_on, &r.members, archive);
        super::front::reported_front(&feasible, size, &beaten, &[])?
    } else {
        super::front::chosen_by_contribution(&fresh, size, &[], &[], 0)?
    };
    for m in r.members.drain(targets..) {
        r.stats.moves += m.moves;
        if m.active(poll.config()) {
            r.resting.insert(bits(&m.x), Member { moves: 0, ..m });
        }
    }
    // a position that left the archive (dominated or thinned) is not chosen again
    let live: HashSet<Vec<u64>> = fresh.iter().map(|s| bits(&s.x)).collect();
    r.resting.retain(|x, _| live.contains(x));
    r.members.extend(front.iter().map(|s| {
        let x = bits(&s.x);
        r.resting.remove(&x).unwrap_or_else(|| {
            let m = poll.member(&s.x, &s.objectives, &s.constraints, Goal::Front);
            if r.converged.contains(&x) {
                Member { step: 0.0, ..m }
            } else {
                m
            }
        })
    }));
    Ok(true)
}

/// The evaluation count from which a refined run over `n_vars` variables polishes: the last
/// [`PlanConfig::polish_share`] of the refinement's evaluations (the budget less the swarm's
/// `population × (iterations + 1)`).
fn polish_start(config: &PlanConfig, swarm: &MopsoConfig, n_vars: usize) -> usize {
    let share = config
        .polish_share
        .unwrap_or(if n_vars <= FULL_PATTERN_MAX_VARS {
            super::DEFAULT_POLISH_SHARE
        } else {
            0.0
        });
    let budget = config.budget();
    let refinement = budget.saturating_sub(swarm.population * (swarm.iterations + 1));
    budget - (share * refinement as f64).round() as usize
}

/// The bit patterns of a decision vector (a key for the positions already refined).
pub(super) fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}
