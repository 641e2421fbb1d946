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
//!    afresh. So a region that a round
//!    opens (a segment of a disconnected front that a difference move found) gets members in
//!    the next. The rounds go on until the budget is spent or every archive member has
//!    converged. Every candidate is offered to the archive, so the archive converges onto the
//!    front as the budget grows.
//! 3. **The reported front**: the `archive` members chosen from the archive's feasible ones by
//!    exact hypervolume contribution (the extremes of each objective kept), in objective space
//!    normalised by the archive's ideal and nadir points with the reference point 1.1.
//!
//! [`Method::Paper`]: the paper's algorithm exactly: `population × (iterations + 1)`
//! evaluations, the archive capped at `archive` by eq. 53-54 (improved) or random deletion
//! (traditional), no refinement; the front is the archive.
//!
//! Evaluations never exceed the budget: the last refinement round polls only the members whose
//! whole pattern still fits.

use std::collections::{HashMap, HashSet};

use crate::error::{Error, Result};
use crate::eval::Evaluator;
use crate::mopso::{
    HistoryRecord, Mopso, MopsoConfig, RunResult, Solution, sort_by_objectives, sorted_members,
};
use crate::pareto::select_by_contribution;
use crate::refine::{Goal, Member, Poll, PollConfig, achievement};

/// Default budget of a refined run: the paper's 40,000 evaluations (200 × 200).
pub const DEFAULT_BUDGET: usize = 40_000;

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

    /// Reads a scenario's `[optimizer]` table: `method` (`"refined"` or `"paper"`), `budget`,
    /// `swarm_share` and `improve_on` are the planner's keys; `iterations`, when present, fixes the swarm's
    /// iterations; every other key is [`MopsoConfig`]'s ([`MopsoConfig::from_table`]).
    pub fn from_table(table: &toml::Table) -> Result<Self> {
        let mut rest = table.clone();
        let mut config = Self::default();
        if let Some(v) = rest.remove("method") {
            config.method = v
                .try_into()
                .map_err(|e: toml::de::Error| Error::invalid("method", e.message().to_string()))?;
        }
        if let Some(v) = rest.remove("budget") {
            let b: i64 = v
                .try_into()
                .map_err(|e: toml::de::Error| Error::invalid("budget", e.message().to_string()))?;
            config.budget = Some(
                usize::try_from(b)
                    .map_err(|_| Error::invalid("budget", format!("{b} (must be >= 0)")))?,
            );
        }
        if let Some(v) = rest.remove("improve_on") {
            config.improve_on = v.try_into().map_err(|e: toml::de::Error| {
                Error::invalid(
                    "improve_on",
                    format!("{} (expected a list of objective vectors)", e.message()),
                )
            })?;
        }
        if let Some(v) = rest.remove("swarm_share") {
            config.swarm_share = v.try_into().map_err(|e: toml::de::Error| {
                Error::invalid("swarm_share", e.message().to_string())
            })?;
        }
        config.swarm = MopsoConfig::from_table(&rest)?;
        if rest.contains_key("iterations") {
            config.iterations = Some(config.swarm.iterations);
        }
        Ok(config)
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
}

/// Runs `config` over the box `[lower, upper]`; `on_iteration` sees every history record (swarm
/// iterations, then refinement rounds).
pub fn plan<E: Evaluator + ?Sized>(
    config: &PlanConfig,
    evaluator: &mut E,
    lower: &[f64],
    upper: &[f64],
    mut on_iteration: impl FnMut(&HistoryRecord),
) -> Result<Planned> {
    let swarm = config.resolved_swarm()?;
    let mopso = Mopso::new(swarm.clone())?;
    if config.method == Method::Paper {
        let result = mopso.run(evaluator, lower, upper, on_iteration)?;
        return Ok(Planned {
            result,
            refine: RefineStats::default(),
            swarm,
        });
    }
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
    let budget = config.budget();
    let mut state = mopso.init(evaluator, lower, upper)?;
    on_iteration(&state.history()[0]);
    for _ in 0..swarm.iterations {
        on_iteration(mopso.step(&mut state, evaluator)?);
    }
    // the members beating `improve_on` first (a round that hits the budget polls them first),
    // then the front's members
    let mut members: Vec<Member> = Vec::new();
    let targets = config.improve_on.len();
    let mut stats = RefineStats::default();
    let mut converged: HashSet<Vec<u64>> = HashSet::new();
    // members not chosen in some round, by position: chosen again, they resume their step
    let mut resting: HashMap<Vec<u64>, Member> = HashMap::new();
    loop {
        let left = budget - state.evaluations();
        if left < poll.candidates_per_member() {
            break;
        }
        let archive = sorted_members(state.archive());
        if archive.is_empty() || !archive[0].feasible() {
            break; // nothing feasible to refine
        }
        if members.is_empty() {
            members.extend(config.improve_on.iter().map(|t| {
                let s = closest(&archive, t);
                poll.member(&s.x, &s.objectives, &s.constraints, Goal::Beat(t.clone()))
            }));
        } else if !members[targets..].iter().any(|m| m.active(poll.config())) {
            stats.restarts += 1;
        }
        // every round: the front members again, by contribution among the archive members not
        // refined to convergence; a member chosen again (now or in a later round) keeps its
        // step and pattern move
        converged.extend(
            members[targets..]
                .iter()
                .filter(|m| !m.active(poll.config()))
                .map(|m| bits(&m.x)),
        );
        let fresh: Vec<Solution> = archive
            .into_iter()
            .filter(|s| !converged.contains(&bits(&s.x)))
            .collect();
        if fresh.is_empty() {
            break; // every member of the archive has converged
        }
        let front = front_of(&fresh, swarm.archive, &[])?;
        for m in members.drain(targets..) {
            stats.moves += m.moves;
            if m.active(poll.config()) {
                resting.insert(bits(&m.x), Member { moves: 0, ..m });
            }
        }
        // a position that left the archive (dominated or thinned) is not chosen again
        let live: HashSet<Vec<u64>> = fresh.iter().map(|s| bits(&s.x)).collect();
        resting.retain(|x, _| live.contains(x));
        members.extend(front.iter().map(|s| {
            resting
                .remove(&bits(&s.x))
                .unwrap_or_else(|| poll.member(&s.x, &s.objectives, &s.constraints, Goal::Front))
        }));
        let (x, evals) = poll.round(&mut members, evaluator, left, state.rng_mut())?;
        if evals.n == 0 {
            break;
        }
        stats.evaluations += evals.n;
        stats.rounds += 1;
        on_iteration(state.offer(x, evals)?);
    }
    stats.moves += members.iter().map(|m| m.moves).sum::<usize>();
    let mut result = mopso.finish(state, evaluator);
    // the best point found for each target, when it beats it: the archive's closest, or the
    // member's own (the archive may have thinned it)
    let mut beaten: Vec<Solution> = Vec::new();
    for (t, m) in config.improve_on.iter().zip(&members) {
        let own = Solution {
            x: m.x.clone(),
            objectives: m.f.clone(),
            constraints: m.g.clone(),
            violation: 0.0,
        };
        let best = closest(&result.archive, t);
        let best = if achievement(&own.objectives, t) < achievement(&best.objectives, t) {
            own
        } else {
            best.clone()
        };
        if achievement(&best.objectives, t) < 0.0 && !beaten.contains(&best) {
            beaten.push(best);
        }
    }
    result.front = front_of(&result.archive, swarm.archive, &beaten)?;
    Ok(Planned {
        result,
        refine: stats,
        swarm,
    })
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

/// The reported front of an archive (sorted as [`sorted_members`]): the `forced` solutions,
/// then archive members cut to `size - forced.len()` by hypervolume contribution in the
/// archive's normalised objective space (reference 1.1), sorted as the archive. A forced
/// solution that is also an archive member appears once.
pub fn front_of(archive: &[Solution], size: usize, forced: &[Solution]) -> Result<Vec<Solution>> {
    let archive: Vec<Solution> = archive
        .iter()
        .filter(|s| !forced.contains(s))
        .cloned()
        .collect();
    let size = size.saturating_sub(forced.len());
    let mut front = forced.to_vec();
    if archive.len() <= size {
        front.extend(archive);
        sort_by_objectives(&mut front);
        return Ok(front);
    }
    let k = archive[0].objectives.len();
    let (mut lo, mut hi) = (vec![f64::INFINITY; k], vec![f64::NEG_INFINITY; k]);
    for s in &archive {
        for j in 0..k {
            lo[j] = lo[j].min(s.objectives[j]);
            hi[j] = hi[j].max(s.objectives[j]);
        }
    }
    let normalised: Vec<f64> = archive
        .iter()
        .flat_map(|s| {
            s.objectives
                .iter()
                .enumerate()
                .map(|(j, f)| {
                    let span = hi[j] - lo[j];
                    if span > 0.0 { (f - lo[j]) / span } else { 0.0 }
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let keep = select_by_contribution(&normalised, k, &vec![1.1; k], size)?;
    front.extend(keep.into_iter().map(|i| archive[i].clone()));
    sort_by_objectives(&mut front);
    Ok(front)
}
