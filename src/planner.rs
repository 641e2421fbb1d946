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
//!    polished ([`Mode::Polish`](crate::refine::Mode::Polish)): each member moves to the candidate that adds the most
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
use crate::mopso::{HistoryRecord, MopsoConfig, RunResult, SwarmState};
use crate::refine::{Member, PollConfig};

mod ask_tell;
mod front;
mod many;
mod phases;
mod snapshot;
pub use ask_tell::{Batch, Planner};
pub use front::front_of;
pub use many::{Job, ManyProgress, plan_many};
pub use snapshot::PlanSnapshot;

/// Default budget of a refined run: the paper's 40,000 evaluations (200 × 200).
pub const DEFAULT_BUDGET: usize = 40_000;

/// Default [`PlanConfig::polish_share`]: measured on the paper scenario (BENCHMARKS.md,
/// "2026-12-17, evening").
pub const DEFAULT_POLISH_SHARE: f64 = 0.5;

/// The reported front's swap search ([`crate::pareto::improve_by_swaps`]): the unselected archive members
/// tried in place of each member (its nearest), and the most passes.
pub const SWAP_NEIGHBOURS: usize = 10;
/// See [`SWAP_NEIGHBOURS`].
pub const SWAP_PASSES: usize = 5;

/// The reference point of the reported front's hypervolume, in each objective of the archive's
/// normalised space ([`crate::pareto::Normalisation`]).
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
    /// solution that dominates it ([`crate::refine::Goal::Beat`]), and the best one found
    /// joins the reported front when it does.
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

/// Settings given over a [`PlanConfig`] (`trajswarm plan`'s options, the Python binding's
/// keyword arguments): each `Some` replaces the configuration's value; `paper` selects the
/// paper's method ([`PlanConfig::overridden`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Improved (the paper's) or traditional MOPSO.
    pub algorithm: Option<crate::mopso::Variant>,
    /// Seed of the random stream.
    pub seed: Option<u64>,
    /// Number of particles.
    pub population: Option<usize>,
    /// Swarm iterations after the initial swarm.
    pub iterations: Option<usize>,
    /// Size of the reported front.
    pub archive: Option<usize>,
    /// Cap of the large archive.
    pub archive_cap: Option<usize>,
    /// Total evaluations (refined).
    pub budget: Option<usize>,
    /// Share of the budget for the swarm.
    pub swarm_share: Option<f64>,
    /// Share of the refinement's evaluations that polish the front.
    pub polish_share: Option<f64>,
    /// The paper's algorithm exactly: [`Method::Paper`], no budget, no `improve_on`.
    pub paper: bool,
}

impl PlanConfig {
    /// This configuration with `overrides` over it; `paper` sets the paper's method and drops
    /// what only the refined method uses (a budget, points to improve on). The swarm's sizes are
    /// checked first (a clear maximum beats a budget that cannot cover them); the rest is
    /// checked when the run starts ([`PlanConfig::resolved_swarm`]).
    pub fn overridden(&self, overrides: &Overrides) -> Result<Self> {
        let mut p = self.clone();
        let o = overrides;
        let c = &mut p.swarm;
        if let Some(a) = o.algorithm {
            c.algorithm = a;
        }
        if let Some(s) = o.seed {
            c.seed = s;
        }
        if let Some(n) = o.population {
            c.population = n;
        }
        if let Some(a) = o.archive {
            c.archive = a;
        }
        if let Some(a) = o.archive_cap {
            c.archive_cap = Some(a);
        }
        if o.iterations.is_some() {
            p.iterations = o.iterations;
        }
        if o.budget.is_some() {
            p.budget = o.budget;
        }
        if let Some(share) = o.swarm_share {
            p.swarm_share = share;
        }
        if let Some(share) = o.polish_share {
            p.polish_share = Some(share);
        }
        if o.paper {
            p.method = Method::Paper;
            p.budget = None;
            p.improve_on.clear();
        }
        p.swarm.check_sizes()?;
        Ok(p)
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

/// Runs `config` with `evaluator` over its box ([`Evaluator::lower_bounds`],
/// [`Evaluator::upper_bounds`]); `on_iteration` sees every history record (swarm iterations,
/// then refinement rounds). [`plan_with`] from a fresh random swarm, never stopped.
///
/// ```
/// use trajswarm::eval::CpuEvaluator;
/// use trajswarm::mopso::MopsoConfig;
/// use trajswarm::planner::{PlanConfig, plan};
/// use trajswarm::problem::zdt::{Zdt, ZdtKind};
///
/// let problem = Zdt::new(ZdtKind::Zdt1);
/// let config = PlanConfig {
///     swarm: MopsoConfig { population: 40, archive: 20, seed: 7, ..MopsoConfig::default() },
///     budget: Some(2_000),
///     ..PlanConfig::default()
/// };
/// let planned = plan(&config, &mut CpuEvaluator::new(&problem), |_| {})?;
/// assert!(planned.result.evaluations <= 2_000);
/// assert_eq!(planned.result.front.len(), 20);
/// assert!(planned.result.front.iter().all(|s| s.feasible()));
/// # Ok::<(), trajswarm::Error>(())
/// ```
pub fn plan<E: Evaluator + ?Sized>(
    config: &PlanConfig,
    evaluator: &mut E,
    mut on_iteration: impl FnMut(&HistoryRecord),
) -> Result<Planned> {
    plan_with(config, evaluator, Start::Fresh(Vec::new()), |state| {
        on_iteration(state.last_record());
        ControlFlow::Continue(())
    })
}

/// Where a planned run starts.
#[derive(Clone, Debug)]
pub enum Start {
    /// A new swarm: these decision vectors first (a warm start from an earlier front, see
    /// [`crate::mopso::Mopso::init_from`]), the other particles uniform in the box.
    Fresh(Vec<Vec<f64>>),
    /// Where a checkpoint left off ([`PlanState::snapshot`]). The configuration must be the
    /// one that ran; every size is checked against it.
    Resume(Box<PlanSnapshot>),
}

/// Runs `config` with `evaluator` over its box from `start`, one generation at a time (the
/// initial swarm, each swarm iteration, each refinement round): a [`Planner`] asks for each
/// generation's batch, `evaluator` evaluates it in one call, and the planner is told the
/// evaluations. After each generation `observe` sees the state (its
/// [`PlanState::last_record`] for progress, its [`PlanState::snapshot`] for a checkpoint) and
/// may stop the run ([`ControlFlow::Break`]): the result is then that of the generations so
/// far, marked [`Planned::interrupted`]. A resumed run that is not stopped ends exactly as the
/// run it continues would have: every draw and every evaluation is a function of the saved
/// state. `observe` decides between generations only; it does not see the state a resume
/// starts from.
pub fn plan_with<E: Evaluator + ?Sized>(
    config: &PlanConfig,
    evaluator: &mut E,
    start: Start,
    mut observe: impl FnMut(&PlanState) -> ControlFlow<()>,
) -> Result<Planned> {
    let mut planner = Planner::for_evaluator(config, evaluator, start)?;
    let mut evals = crate::eval::Evaluations::default();
    let mut interrupted = false;
    while planner.step(evaluator, &mut evals)?.is_some() {
        let state = planner.state().expect("a generation was told");
        if observe(state).is_break() {
            interrupted = true;
            break;
        }
    }
    let mut planned = planner.finish(evaluator.backend())?;
    planned.interrupted = interrupted;
    Ok(planned)
}

/// The refinement's progress: the members being polled (those beating `improve_on` first),
/// what it did so far, the positions of the members that have converged, the members not
/// chosen in some round, by position (chosen again, they resume their step), and whether the
/// members are the polished front.
#[derive(Clone, Debug, Default)]
struct Refinement {
    pub members: Vec<Member>,
    pub stats: RefineStats,
    pub converged: HashSet<Vec<u64>>,
    pub resting: HashMap<Vec<u64>, Member>,
    pub polished: bool,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Each override replaces its setting and leaves the others; `paper` drops what only the
    /// refined method uses; a size past its maximum is refused before anything else.
    #[test]
    fn overrides_replace_only_what_they_give() {
        let base = PlanConfig {
            budget: Some(9_000),
            improve_on: vec![vec![1.0, 2.0, 3.0]],
            ..PlanConfig::default()
        };
        assert_eq!(base.overridden(&Overrides::default()).unwrap(), base);
        let o = Overrides {
            seed: Some(7),
            archive: Some(30),
            budget: Some(5_000),
            polish_share: Some(0.25),
            ..Overrides::default()
        };
        let c = base.overridden(&o).unwrap();
        assert_eq!((c.swarm.seed, c.swarm.archive), (7, 30));
        assert_eq!((c.budget, c.polish_share), (Some(5_000), Some(0.25)));
        assert_eq!(c.swarm.population, base.swarm.population);
        assert_eq!(c.improve_on, base.improve_on);
        let paper = base
            .overridden(&Overrides {
                paper: true,
                ..Overrides::default()
            })
            .unwrap();
        assert_eq!(paper.method, Method::Paper);
        assert_eq!(paper.budget, None);
        assert!(paper.improve_on.is_empty());
        let huge = Overrides {
            population: Some(usize::MAX),
            ..Overrides::default()
        };
        assert!(base.overridden(&huge).is_err());
    }
}
