//! The search `trajswarm plan` runs: a swarm, a refinement onto the front, and a reported front
//! chosen by hypervolume contribution, within a budget of evaluations.
//!
//! [`Method::Refined`] (the default):
//! 1. **Swarm.** The improved (or traditional) MOPSO of [`crate::mopso`] with a large archive
//!    ([`MopsoConfig::archive_cap`], default [`ARCHIVE_CAP_FACTOR`] × the reported front): it
//!    keeps every mutually non-dominated solution found, thinned by crowding past the cap. The
//!    leader roulette (eq. 52) and grid (eq. 51) work on it unchanged. The swarm takes
//!    [`PlanConfig::swarm_share`] of the budget (or `iterations`, when given).
//! 2. **Refinement.** Rounds of the ε-constraint pattern search of [`crate::refine`]. Before
//!    each round the members are chosen again: the reported front's size of archive members,
//!    by hypervolume contribution among those not refined to convergence yet; a member chosen
//!    again, in the next round or later, resumes its step and pattern move, a new one starts
//!    afresh. So a region that a round opens (a segment of a disconnected front that a
//!    difference move found) gets members in the next. Every candidate is offered to the
//!    archive, so the archive converges onto the front as the budget grows.
//! 3. **Polish.** The last [`PlanConfig::polish_share`] of the refinement's evaluations: the
//!    would-be-reported front (step 4) is chosen once, its converged members at rest, and
//!    polished ([`Phase::Polish`]): each member moves to the candidate that adds the most
//!    hypervolume to the front of the others, so the members converge onto the front *and*
//!    towards the hypervolume-optimal spacing along it, and more budget keeps raising the
//!    reported front's hypervolume. Each objective's least member and the first member beating
//!    each `improve_on` target only move to points that dominate them, so they stay what they
//!    are. Only the members' moves join the archive. The rounds end when the budget is spent or
//!    every member has converged (before the polish: every archive member).
//! 4. **The reported front**: `archive` solutions chosen by exact hypervolume contribution
//!    (the extremes of each objective kept) from the archive's feasible members and the
//!    polished front, starting from the latter, in objective space normalised by the archive's
//!    ideal and nadir points with the reference point [`HV_REFERENCE`]. A target of
//!    `improve_on` that some point found beats is beaten by a member.
//!
//! [`Method::Paper`]: the paper's algorithm exactly: `population × (iterations + 1)`
//! evaluations, the archive capped at `archive` by eq. 53-54 (improved) or random deletion
//! (traditional), no refinement; the front is the archive.
//!
//! Evaluations never exceed the budget: the last refinement round polls only the members whose
//! whole pattern still fits.

use std::collections::{HashMap, HashSet};
use std::ops::ControlFlow;

use crate::error::{Error, Result};
use crate::eval::Evaluator;
use crate::mopso::{
    HistoryRecord, Mopso, MopsoConfig, RunResult, Solution, SwarmState, sort_by_objectives,
    sorted_members,
};
use crate::pareto::contribution::extreme_of;
use crate::pareto::{
    Normalisation, contributions, dominates, improve_by_swaps, select_by_contribution,
};
use crate::refine::{
    FULL_PATTERN_MAX_VARS, FrontSpace, Goal, Member, Phase, Poll, PollConfig, achievement,
};

mod snapshot;
pub use snapshot::PlanSnapshot;

/// Default budget of a refined run: the paper's 40,000 evaluations (200 × 200).
pub const DEFAULT_BUDGET: usize = 40_000;

/// Default [`PlanConfig::polish_share`]: measured on the paper scenario (BENCHMARKS.md,
/// "2026-12-17, evening").
pub const DEFAULT_POLISH_SHARE: f64 = 0.5;

/// The reported front's swap search ([`improve_by_swaps`]): the unselected archive members
/// tried in place of each member (its nearest), and the most passes.
pub const SWAP_NEIGHBOURS: usize = 10;
/// See [`SWAP_NEIGHBOURS`].
pub const SWAP_PASSES: usize = 5;

/// The reference point of the reported front's hypervolume, in each objective of the archive's
/// normalised space ([`Normalisation`]).
pub const HV_REFERENCE: f64 = 1.1;

/// Default large-archive cap, as a multiple of the reported front's size.
pub const ARCHIVE_CAP_FACTOR: usize = 20;

/// Which search runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Swarm with a large archive, ε-constraint refinement, front by hypervolume contribution.
    #[default]
    Refined,
    /// The paper's algorithm exactly (capped grid archive, no refinement).
    Paper,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Method::Refined => "refined",
            Method::Paper => "paper",
        })
    }
}

/// Everything a planned run needs besides the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanConfig {
    /// The search.
    pub method: Method,
    /// The swarm's parameters; `archive` is the reported front's size.
    pub swarm: MopsoConfig,
    /// Total evaluations (refined); `None`: [`DEFAULT_BUDGET`].
    pub budget: Option<usize>,
    /// Swarm iterations; `None`: from `swarm_share` of the budget (refined) or the swarm's own
    /// `iterations` (paper).
    pub iterations: Option<usize>,
    /// Share of the budget for the swarm (refined, when `iterations` is not given).
    pub swarm_share: f64,
    /// Share of the refinement's evaluations, at its end, that polish the would-be-reported
    /// front (refined; see the module docs); `None`: [`DEFAULT_POLISH_SHARE`] when the poll is
    /// full (at most [`crate::refine::FULL_PATTERN_MAX_VARS`] variables, where its model step
    /// converges a member in a few rounds), else 0 (above, the drawn directions converge
    /// slowly, and a polish would only stop the archive's growth: ZDT3's IGD rose from 4.5e-3
    /// to 5.8e-3 at a share of 0.5).
    pub polish_share: Option<f64>,
    /// Steps of the refinement.
    pub poll: PollConfig,
    /// Objective vectors to improve on (refined): for each, a refinement member searches a
    /// solution that dominates it ([`Goal::Beat`]), and the best one found joins the reported
    /// front when it does.
    pub improve_on: Vec<Vec<f64>>,
}

impl Default for PlanConfig {
    fn default() -> Self {
        Self {
            method: Method::Refined,
            swarm: MopsoConfig::default(),
            budget: None,
            iterations: None,
            swarm_share: 0.3,
            polish_share: None,
            poll: PollConfig::default(),
            improve_on: Vec::new(),
        }
    }
}

impl PlanConfig {
    /// The paper's algorithm with `swarm`'s settings.
    pub fn paper(swarm: MopsoConfig) -> Self {
        Self {
            method: Method::Paper,
            swarm,
            ..Self::default()
        }
    }

    /// The swarm configuration that runs: for a refined run, the iterations from the budget and
    /// the large archive. Errors name the option at fault.
    pub fn resolved_swarm(&self) -> Result<MopsoConfig> {
        let mut s = self.swarm.clone();
        match self.method {
            Method::Paper => {
                if self.budget.is_some() {
                    return Err(Error::invalid(
                        "budget",
                        "the paper's method runs population × (iterations + 1) evaluations; \
                         set its iterations instead",
                    ));
                }
                if !self.improve_on.is_empty() {
                    return Err(Error::invalid(
                        "improve_on",
                        "the paper's method has no refinement to search for such points",
                    ));
                }
                if s.archive_cap.is_some() {
                    return Err(Error::invalid(
                        "archive_cap",
                        "the paper's archive is the reported front (archive); no cap applies",
                    ));
                }
                s.iterations = self.iterations.unwrap_or(s.iterations);
            }
            Method::Refined => {
                let budget = self.budget();
                if !(self.swarm_share.is_finite()
                    && self.swarm_share > 0.0
                    && self.swarm_share <= 1.0)
                {
                    return Err(Error::invalid(
                        "swarm_share",
                        format!("{} (must be in (0, 1])", self.swarm_share),
                    ));
                }
                if let Some(p) = self.polish_share.filter(|p| !(0.0..=1.0).contains(p)) {
                    return Err(Error::invalid(
                        "polish_share",
                        format!("{p} (must be in [0, 1])"),
                    ));
                }
                let n = s.population;
                s.iterations = match self.iterations {
                    Some(i) => i,
                    None => ((self.swarm_share * budget as f64 / n as f64) as usize)
                        .saturating_sub(1)
                        .max(1),
                };
                let swarm_evals = n.saturating_mul(s.iterations + 1);
                if swarm_evals > budget {
                    return Err(Error::invalid(
                        "budget",
                        format!(
                            "{budget} evaluations do not cover the swarm's {n} × ({} + 1) = \
                             {swarm_evals}; raise --budget or lower --population/--iterations",
                            s.iterations
                        ),
                    ));
                }
                s.archive_cap = Some(
                    s.archive_cap
                        .unwrap_or(ARCHIVE_CAP_FACTOR.saturating_mul(s.archive)),
                );
            }
        }
        for (i, t) in self.improve_on.iter().enumerate() {
            if let Some(v) = t.iter().find(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    format!("improve_on[{i}]"),
                    format!("{v} is not finite"),
                ));
            }
        }
        s.validate()?;
        self.poll.validate()?;
        Ok(s)
    }

    /// The total budget of a refined run.
    pub fn budget(&self) -> usize {
        self.budget.unwrap_or(DEFAULT_BUDGET)
    }
}

/// What the refinement did.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct RefineStats {
    /// Evaluations of the refinement.
    pub evaluations: usize,
    /// Rounds (one evaluator call each).
    pub rounds: usize,
    /// Accepted moves, over all members.
    pub moves: usize,
    /// Times the members were chosen afresh from the front (after all had converged).
    pub restarts: usize,
}

/// A planned run's result: the optimiser's, plus what the refinement did.
#[derive(Clone, Debug)]
pub struct Planned {
    /// Front, archive, history, evaluations.
    pub result: RunResult,
    /// The refinement's counts (zeros for the paper's method).
    pub refine: RefineStats,
    /// The swarm configuration that ran.
    pub swarm: MopsoConfig,
    /// Whether the run was stopped before its end ([`plan_with`]'s observer): the result is
    /// that of the generations it ran.
    pub interrupted: bool,
}

/// Runs `config` over the box `[lower, upper]`; `on_iteration` sees every history record (swarm
/// iterations, then refinement rounds). [`plan_with`] from a fresh random swarm, never stopped.
pub fn plan<E: Evaluator + ?Sized>(
    config: &PlanConfig,
    evaluator: &mut E,
    lower: &[f64],
    upper: &[f64],
    mut on_iteration: impl FnMut(&HistoryRecord),
) -> Result<Planned> {
    plan_with(
        config,
        evaluator,
        lower,
        upper,
        Start::Fresh(Vec::new()),
        |state| {
            on_iteration(state.last_record());
            ControlFlow::Continue(())
        },
    )
}

/// Where a planned run starts.
#[derive(Clone, Debug)]
pub enum Start {
    /// A new swarm: these decision vectors first (a warm start from an earlier front, see
    /// [`Mopso::init_from`]), the other particles uniform in the box.
    Fresh(Vec<Vec<f64>>),
    /// Where a checkpoint left off ([`PlanState::snapshot`]). The configuration must be the
    /// one that ran; every size is checked against it.
    Resume(Box<PlanSnapshot>),
}

/// Runs `config` over the box `[lower, upper]` from `start`, one generation at a time (the
/// initial swarm, each swarm iteration, each refinement round). After each generation
/// `observe` sees the state (its [`PlanState::last_record`] for progress, its
/// [`PlanState::snapshot`] for a checkpoint) and may stop the run
/// ([`ControlFlow::Break`]): the result is then that of the generations so far, marked
/// [`Planned::interrupted`]. A resumed run that is not stopped ends exactly as the run it
/// continues would have: every draw and every evaluation is a function of the saved state.
/// `observe` decides between generations only; it does not see the state a resume starts from.
pub fn plan_with<E: Evaluator + ?Sized>(
    config: &PlanConfig,
    evaluator: &mut E,
    lower: &[f64],
    upper: &[f64],
    start: Start,
    mut observe: impl FnMut(&PlanState) -> ControlFlow<()>,
) -> Result<Planned> {
    let swarm = config.resolved_swarm()?;
    let mopso = Mopso::new(swarm.clone())?;
    // before any evaluation: a target must have one value per objective
    let k = evaluator.dims().n_objectives;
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
    let mut poll = Poll::new(config.poll, lower, upper)?;
    let (mut state, mut observed) = match start {
        Start::Fresh(seeds) => (
            PlanState {
                swarm: mopso.init_from(evaluator, lower, upper, &seeds)?,
                refinement: Refinement::default(),
            },
            true,
        ),
        Start::Resume(snap) => (
            PlanState::restore(
                *snap,
                &mopso,
                &config.improve_on,
                evaluator.dims(),
                lower,
                upper,
            )?,
            false,
        ),
    };
    let mut interrupted = false;
    loop {
        if observed && observe(&state).is_break() {
            interrupted = true;
            break;
        }
        observed = if state.swarm.iteration() < swarm.iterations {
            mopso.step(&mut state.swarm, evaluator)?;
            true
        } else {
            config.method == Method::Refined
                && refinement_round(config, &mopso, &mut state, &mut poll, evaluator)?
        };
        if !observed {
            break;
        }
    }
    let mut planned = match config.method {
        Method::Paper => Planned {
            result: mopso.finish(state.swarm, evaluator),
            refine: RefineStats::default(),
            swarm,
            interrupted,
        },
        Method::Refined => refined_result(config, &mopso, state, evaluator)?,
    };
    planned.interrupted = interrupted;
    Ok(planned)
}

/// A planned run between two generations: the swarm's state and the refinement's (empty
/// during the swarm). [`PlanState::snapshot`] saves it.
#[derive(Clone, Debug)]
pub struct PlanState {
    swarm: SwarmState,
    refinement: Refinement,
}

impl PlanState {
    /// The swarm's state (positions, archive, history, random stream).
    pub fn swarm(&self) -> &SwarmState {
        &self.swarm
    }

    /// The history record of the last generation.
    pub fn last_record(&self) -> &HistoryRecord {
        self.swarm
            .history()
            .last()
            .expect("the initial swarm is recorded")
    }
}

/// The refinement's progress: the members being polled (those beating `improve_on` first),
/// what it did so far, the positions of the members that have converged, the members not
/// chosen in some round, by position (chosen again, they resume their step), and whether the
/// members are the polished front.
#[derive(Clone, Debug, Default)]
struct Refinement {
    members: Vec<Member>,
    stats: RefineStats,
    converged: HashSet<Vec<u64>>,
    resting: HashMap<Vec<u64>, Member>,
    polished: bool,
}

/// One round of the refinement, or `false` when it is over (the budget spent, nothing
/// feasible to refine, every member converged). Until the polish the members are chosen again
/// before every round; the polish chooses its front once and polishes it until every member
/// has converged (see the module docs).
fn refinement_round<E: Evaluator + ?Sized>(
    config: &PlanConfig,
    mopso: &Mopso,
    state: &mut PlanState,
    poll: &mut Poll,
    evaluator: &mut E,
) -> Result<bool> {
    let (swarm, r) = (&mut state.swarm, &mut state.refinement);
    let left = config.budget().saturating_sub(swarm.evaluations());
    if left < poll.candidates_per_member() {
        return Ok(false);
    }
    // the members beating `improve_on` first (a round that hits the budget polls them first),
    // then the front's members
    let targets = config.improve_on.len();
    let archive = sorted_members(swarm.archive());
    if archive.is_empty() || !archive[0].feasible() {
        return Ok(false); // nothing feasible to refine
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
    let n_vars = evaluator.dims().n_vars;
    let polishing = swarm.evaluations() >= polish_start(config, mopso.config(), n_vars);
    if !r.polished {
        if !choose_members(
            r,
            poll,
            mopso.config().archive,
            &config.improve_on,
            &archive,
            polishing,
        )? {
            return Ok(false); // every member of the archive has converged
        }
        r.polished = polishing;
    }
    let space = polishing.then(|| FrontSpace {
        normalisation: Normalisation::of(
            archive
                .iter()
                .filter(|s| s.feasible())
                .map(|s| s.objectives.as_slice()),
            evaluator.dims().n_objectives,
        ),
        reference: vec![HV_REFERENCE; evaluator.dims().n_objectives],
        keep_beating: config.improve_on.clone(),
    });
    let phase = space.as_ref().map_or(Phase::Explore, Phase::Polish);
    let (x, evals, accepted) =
        poll.round(&mut r.members, evaluator, left, phase, swarm.rng_mut())?;
    if evals.n == 0 {
        return Ok(false);
    }
    r.stats.evaluations += evals.n;
    r.stats.rounds += 1;
    if polishing {
        // only the members' moves join the archive: an unpolished candidate would be reported
        swarm.offer_some(x, evals, accepted)?;
    } else {
        swarm.offer(x, evals)?;
    }
    Ok(true)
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
        let beaten = beaten_targets(improve_on, &r.members, archive);
        reported_front(&feasible, size, &beaten, &[])?
    } else {
        chosen_by_contribution(&fresh, size, &[], &[], 0)?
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
            DEFAULT_POLISH_SHARE
        } else {
            0.0
        });
    let budget = config.budget();
    let refinement = budget.saturating_sub(swarm.population * (swarm.iterations + 1));
    budget - (share * refinement as f64).round() as usize
}

/// The result of a refined run: the archive, the best point found for each `improve_on`
/// target when it beats it, and the front chosen from the archive.
fn refined_result<E: Evaluator + ?Sized>(
    config: &PlanConfig,
    mopso: &Mopso,
    state: PlanState,
    evaluator: &E,
) -> Result<Planned> {
    let Refinement {
        members,
        mut stats,
        polished,
        ..
    } = state.refinement;
    stats.moves += members.iter().map(|m| m.moves).sum::<usize>();
    let targets = config.improve_on.len();
    let start: Vec<Solution> = if polished {
        members[targets..].iter().map(Member::solution).collect()
    } else {
        Vec::new()
    };
    let mut result = mopso.finish(state.swarm, evaluator);
    let swarm = mopso.config().clone();
    let beaten = beaten_targets(&config.improve_on, &members, &result.archive);
    result.front = reported_front(&result.archive, swarm.archive, &beaten, &start)?;
    // a polished member that the archive thinned (by crowding, past its cap) is still
    // reported: the archive returned holds the whole front
    let missing: Vec<Solution> = result
        .front
        .iter()
        .filter(|s| !result.archive.contains(s))
        .cloned()
        .collect();
    if !missing.is_empty() {
        result.archive.retain(|a| {
            !missing
                .iter()
                .any(|s| dominates(&s.objectives, &a.objectives))
        });
        result.archive.extend(missing);
        sort_by_objectives(&mut result.archive);
    }
    Ok(Planned {
        result,
        refine: stats,
        swarm,
        interrupted: false,
    })
}

/// The best point found for each target of `improve_on` that it beats, with the target: the
/// `archive`'s closest, or the target's member's own position (`members` begin with the
/// targets'; the archive may have thinned it).
fn beaten_targets<'t>(
    improve_on: &'t [Vec<f64>],
    members: &[Member],
    archive: &[Solution],
) -> Vec<(&'t [f64], Solution)> {
    let mut beaten = Vec::new();
    for (t, m) in improve_on.iter().zip(members) {
        let own = m.solution();
        let best = closest(archive, t);
        let best = if achievement(&own.objectives, t) < achievement(&best.objectives, t) {
            own
        } else {
            best.clone()
        };
        if achievement(&best.objectives, t) < 0.0 {
            beaten.push((t.as_slice(), best));
        }
    }
    beaten
}

/// The front to report from `archive` ([`front_of`] from `start`), with a member beating each
/// target of `beaten`: when the front chosen without them misses one, the front is chosen
/// again with the best point of each missed target and the first member beating each other
/// target forced into it.
fn reported_front(
    archive: &[Solution],
    size: usize,
    beaten: &[(&[f64], Solution)],
    start: &[Solution],
) -> Result<Vec<Solution>> {
    let front = front_of(archive, size, &[], start)?;
    let mut forced: Vec<Solution> = Vec::new();
    let mut missed = false;
    for (t, best) in beaten {
        let own = front.iter().find(|s| achievement(&s.objectives, t) < 0.0);
        missed |= own.is_none();
        let s = own.unwrap_or(best);
        if !forced.contains(s) {
            forced.push(s.clone());
        }
    }
    if missed {
        front_of(archive, size, &forced, start)
    } else {
        Ok(front)
    }
}

/// The bit patterns of a decision vector (a key for the positions already refined).
fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// The archive member of least achievement to `t` (the first on a tie); the archive is not
/// empty.
fn closest<'a>(archive: &'a [Solution], t: &[f64]) -> &'a Solution {
    archive
        .iter()
        .min_by(|a, b| achievement(&a.objectives, t).total_cmp(&achievement(&b.objectives, t)))
        .expect("the archive is not empty")
}

/// The reported front of an archive (sorted as [`sorted_members`]): `size` of the archive's
/// members and the `forced` solutions, all of these, chosen by hypervolume contribution in
/// their normalised objective space (reference [`HV_REFERENCE`]): the greedy cut, or the
/// `start` solutions when given (a polished front, candidates too), then each forced solution
/// and each objective's extreme left out in place of the least contributor, then single swaps
/// with nearby candidates ([`improve_by_swaps`]); the forced solutions and the extremes of
/// each objective stay. A solution given twice appears once.
pub fn front_of(
    archive: &[Solution],
    size: usize,
    forced: &[Solution],
    start: &[Solution],
) -> Result<Vec<Solution>> {
    chosen_by_contribution(archive, size, forced, start, SWAP_PASSES)
}

/// [`front_of`] with at most `passes` passes of swaps (0: the greedy cut alone, as each
/// exploring refinement round chooses its members).
fn chosen_by_contribution(
    archive: &[Solution],
    size: usize,
    forced: &[Solution],
    start: &[Solution],
    passes: usize,
) -> Result<Vec<Solution>> {
    // the candidates: the forced solutions first, then the start's others, then the archive's
    // (its members are distinct: only the few given before them are compared)
    let mut all: Vec<Solution> = forced.to_vec();
    for s in start {
        if !all.contains(s) {
            all.push(s.clone());
        }
    }
    let others: Vec<Solution> = archive
        .iter()
        .filter(|s| !all.contains(s))
        .cloned()
        .collect();
    all.extend(others);
    if all.len() <= size.max(forced.len()) {
        sort_by_objectives(&mut all);
        return Ok(all);
    }
    let k = all[0].objectives.len();
    let space = Normalisation::of(all.iter().map(|s| s.objectives.as_slice()), k);
    let mut normalised = Vec::with_capacity(all.len() * k);
    for s in &all {
        space.push(&s.objectives, &mut normalised);
    }
    let reference = vec![HV_REFERENCE; k];
    let mut extremes: Vec<usize> = (0..k).map(|j| extreme_of(&normalised, k, j)).collect();
    extremes.sort_unstable();
    extremes.dedup();
    let mut fixed = vec![false; all.len()];
    for &e in &extremes {
        fixed[e] = true;
    }
    fixed[..forced.len()].fill(true);
    let mut chosen = if start.is_empty() {
        select_by_contribution(&normalised, k, &reference, size.max(forced.len()))?
    } else {
        let mut chosen: Vec<usize> = start
            .iter()
            .filter_map(|s| all.iter().position(|a| a == s))
            .collect();
        chosen.sort_unstable();
        chosen.dedup();
        chosen
    };
    // each forced solution the cut left out (and, from a start, each extreme) replaces the
    // least contributor that is not fixed, with the fixed ones present
    let extremes = if start.is_empty() { &[][..] } else { &extremes };
    for f in (0..forced.len()).chain(extremes.iter().copied()) {
        if chosen.contains(&f) {
            continue;
        }
        chosen.push(f);
        let rows: Vec<f64> = chosen
            .iter()
            .flat_map(|&i| normalised[i * k..(i + 1) * k].iter().copied())
            .collect();
        let c = contributions(&rows, k, &reference)?;
        if let Some(slot) = (0..chosen.len())
            .filter(|&slot| !fixed[chosen[slot]])
            .min_by(|&a, &b| c[a].total_cmp(&c[b]).then(chosen[a].cmp(&chosen[b])))
        {
            chosen.swap_remove(slot);
        }
    }
    chosen.sort_unstable();
    let keep = improve_by_swaps(
        &normalised,
        k,
        &reference,
        &chosen,
        &fixed,
        SWAP_NEIGHBOURS,
        passes,
    )?;
    let mut front: Vec<Solution> = keep.into_iter().map(|i| all[i].clone()).collect();
    sort_by_objectives(&mut front);
    Ok(front)
}
