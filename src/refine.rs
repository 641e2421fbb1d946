//! Refinement onto the front: a batch, derivative-free ε-constraint pattern search.
//!
//! A swarm spreads its archive over the front quickly but converges it slowly: at a given
//! travel time and mean acceleration, its members are often some per cent jerkier than they need
//! to be (BENCHMARKS.md). The refinement takes members and moves each towards the true front:
//! member `p` minimises one objective `f_t` (the last one: S3 for a trajectory) with its other
//! objectives as caps, `f_j <= p_j`, and every constraint kept (the ε-constraint method).
//!
//! ## One round
//! Each active member polls a pattern of directions around its position with its own step
//! `s` (a fraction of each variable's range; generalised pattern search, Torczon 1997):
//! * the coordinate directions `±e_d`, step `s · (x_max,d − x_min,d)`, clamped to the box;
//! * the exchange directions `e_i − e_j` (`i ≠ j`), step `s · min(range_i, range_j)`, which move
//!   value from one variable to another and keep their sum: for a trajectory, time moves from one
//!   interval to another and the travel time S1 stays. Without them the search stalls, since
//!   every coordinate step changes S1. A candidate outside the box is skipped;
//! * first, the pattern move (Hooke & Jeeves 1961): the sum of the steps of every acceptable
//!   candidate of the member's last round, clamped to the box. It combines the improving
//!   directions, which a high-dimensional problem needs (ZDT's 29 distance variables).
//!
//! * first of all, up to [`FULL_PATTERN_MAX_VARS`] variables, the model step ([`model_step`]):
//!   the member's last poll determines quadratic models of every objective, and the step of
//!   sequential quadratic programming on them follows the caps' curved surfaces, which no
//!   straight pattern direction does (a member with active caps would otherwise shrink its
//!   step short of the constrained minimum);
//! * last, the difference move (the mutation of differential evolution, Storn & Price 1997):
//!   `x + F (x_a − x_b)` for two other members `a ≠ b` drawn at random, `F` uniform in
//!   `[0.5, 1)`, clamped to the box. Its steps follow the spread of the members over the front,
//!   so they reach parts of a disconnected front that no local step reaches (ZDT3's segments
//!   beyond the swarm's archive); such a candidate seldom suits its member's caps, but it joins
//!   the archive and so the members of later rounds.
//!
//! Above [`FULL_PATTERN_MAX_VARS`] variables a round draws that many coordinates and twice as
//! many exchange pairs per member, so a round costs at most `2 + 4 · 8` candidates a member.
//!
//! Every candidate of every member goes into **one** [`Evaluator::evaluate`] call, so a round
//! runs on the GPU as well. A candidate is acceptable for `p` when it is feasible, no worse than
//! `p` in every objective and strictly better in `f_t`; so an accepted move always dominates
//! the member it replaces. The member moves to its acceptable candidate of least `f_t` (the
//! first in poll order on a tie) and doubles its step (up to [`PollConfig::max_step`]), or halves
//! the step if none was acceptable. A member whose step falls below [`PollConfig::min_step`] has
//! converged and stops.
//!
//! ## The polish
//! In [`Mode::Polish`] the members searching the front are a front to report, and their
//! goal is its hypervolume, in a normalised space ([`FrontSpace`]). A candidate is acceptable
//! for such a member `p` when it is feasible and adds more hypervolume to the front of the
//! other members than `p` adds (its exclusive contribution); the member moves to the candidate
//! that adds the most. The members are judged one after the other, each against the others'
//! positions after their moves, so every move raises the front's hypervolume. A move that
//! dominates `p` always adds more, so the members still converge onto the true front; a move
//! along it is accepted too, so they spread towards the hypervolume-optimal spacing (the
//! ε-constraint search alone leaves them where the swarm placed them). A candidate that `p`
//! dominates never adds more, so a member never moves to a point its start dominates. Each
//! objective's least member, and the first member beating each point of
//! [`FrontSpace::keep_beating`], keeps the ε-constraint rule. No difference moves are made.
//!
//! A member may instead search for a solution that beats a given point ([`Goal::Beat`]: a
//! trajectory the user runs today, or a published one): it lowers the achievement function to
//! that point, so it ends below it in every objective if the point can be beaten at all.
//!
//! Every candidate evaluated is also offered to the run's archive by the caller: the search
//! fills the front between the members too.
//!
//! ## References
//! R. Hooke, T. A. Jeeves, "\"Direct search\" solution of numerical and statistical problems",
//! *J. ACM* 8 (1961) 212–229, doi:10.1145/321062.321069. V. Torczon, "On the convergence of pattern search algorithms", *SIAM J. Optim.* 7 (1997)
//! 1–25, doi:10.1137/S1052623493250780. Y. Y. Haimes, L. S. Lasdon, D. A. Wismer, "On a bicriterion
//! formulation of the problems of integrated system identification and system optimization",
//! *IEEE Trans. Syst. Man Cybern.* 1 (1971) 296–297 (the ε-constraint method). R. Storn,
//! K. Price, "Differential evolution – a simple and efficient heuristic for global optimization
//! over continuous spaces", *J. Global Optim.* 11 (1997) 341–359, doi:10.1023/A:1008202821328.
//! A. P. Wierzbicki, "The use of reference objectives in multiobjective optimization", in *Multiple Criteria
//! Decision Making Theory and Application*, Springer (1980) 468–486 (the achievement function).

use crate::error::{Error, Result};
use crate::eval::{Evaluations, Evaluator};
use crate::mopso::{Solution, SwarmRng};
use crate::pareto::contribution::contribution_to;
use crate::pareto::{Normalisation, violation};

pub mod model_step;
use model_step::QuadraticModels;

/// Up to this many decision variables every coordinate direction and every exchange pair is
/// polled (`2n + n(n−1)` candidates, plus the pattern and difference moves and the model
/// step's proposals); above it, this many coordinates (both signs) and twice as many exchange
/// pairs are drawn per member and round.
pub const FULL_PATTERN_MAX_VARS: usize = 8;

/// Step sizes of the pattern search, as fractions of each variable's range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PollConfig {
    /// Step of a member's first poll.
    pub initial_step: f64,
    /// Largest step after successes.
    pub max_step: f64,
    /// A member whose step falls below this has converged.
    pub min_step: f64,
}

impl Default for PollConfig {
    /// Measured on the paper scenario (BENCHMARKS.md, "Refinement").
    fn default() -> Self {
        Self {
            initial_step: 0.02,
            max_step: 0.1,
            min_step: 1e-5,
        }
    }
}

impl PollConfig {
    /// Checks `0 < min_step <= initial_step <= max_step <= 1`; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let ok = |v: f64| v.is_finite() && v > 0.0 && v <= 1.0;
        for (name, v) in [
            ("min_step", self.min_step),
            ("initial_step", self.initial_step),
            ("max_step", self.max_step),
        ] {
            if !ok(v) {
                return Err(Error::invalid(name, format!("{v} (must be in (0, 1])")));
            }
        }
        if !(self.min_step <= self.initial_step && self.initial_step <= self.max_step) {
            return Err(Error::invalid(
                "initial_step",
                format!(
                    "{} must lie between min_step {} and max_step {}",
                    self.initial_step, self.min_step, self.max_step
                ),
            ));
        }
        Ok(())
    }
}

/// What a member searches for.
#[derive(Clone, Debug, PartialEq)]
pub enum Goal {
    /// The front below the member: minimise the last objective with the others capped at the
    /// member's own values.
    Front,
    /// A solution at least as good as the point `t` in every objective: minimise the
    /// achievement function [`achievement`] to `t` (Wierzbicki 1980); below 0 the member
    /// dominates `t`.
    Beat(Vec<f64>),
}

impl Goal {
    /// The value the member lowers: the last objective, or the achievement to the target.
    pub fn score(&self, f: &[f64]) -> f64 {
        match self {
            Goal::Front => f[f.len() - 1],
            Goal::Beat(t) => achievement(f, t),
        }
    }

    /// Whether a candidate `(f, g)` may replace a member with objectives `p`: feasible, finite,
    /// and for [`Goal::Front`] no worse in any objective and strictly better in the last, for
    /// [`Goal::Beat`] a strictly lower achievement. Either way a move never goes to a point that
    /// the member's position dominates.
    fn acceptable(&self, f: &[f64], g: &[f64], p: &[f64]) -> bool {
        if !admissible(f, g) {
            return false;
        }
        match self {
            Goal::Front => f.iter().zip(p).all(|(a, b)| a <= b) && self.score(f) < self.score(p),
            Goal::Beat(_) => self.score(f) < self.score(p),
        }
    }
}

/// Whether a candidate `(f, g)` may be moved to at all: feasible, with finite objectives.
fn admissible(f: &[f64], g: &[f64]) -> bool {
    violation(g) == 0.0 && f.iter().all(|v| v.is_finite())
}

/// The achievement function `max_i (f_i − t_i) / |t_i|` (`|t_i|` replaced by 1 where it is 0):
/// negative exactly when `f` is below `t` in every objective. It never decreases when `f` gets
/// worse in any objective, so a point that dominates another has an achievement no higher.
pub fn achievement(f: &[f64], t: &[f64]) -> f64 {
    f.iter()
        .zip(t)
        .map(|(a, b)| {
            let scale = if *b == 0.0 { 1.0 } else { b.abs() };
            (a - b) / scale
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// One member of the search: a feasible point, its objectives and constraints, and its step.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// Decision vector.
    pub x: Vec<f64>,
    /// Objectives.
    pub f: Vec<f64>,
    /// Constraint values (`g <= 0` satisfied).
    pub g: Vec<f64>,
    /// Current step (fraction of each range).
    pub step: f64,
    /// Accepted moves so far.
    pub moves: usize,
    /// What the member searches for.
    pub goal: Goal,
    /// The pattern move of the next round: the sum of the steps of every acceptable candidate
    /// of the last round (zeros when none was).
    pub momentum: Vec<f64>,
    /// The model step's candidates for the next round ([`model_step`], flattened; empty when
    /// the last round's poll gave no model).
    pub proposals: Vec<f64>,
}

impl Member {
    /// The member's position as a solution (a member is always feasible).
    pub fn solution(&self) -> Solution {
        Solution {
            x: self.x.clone(),
            objectives: self.f.clone(),
            constraints: self.g.clone(),
            violation: 0.0,
        }
    }

    /// Whether the member still searches.
    pub fn active(&self, config: &PollConfig) -> bool {
        self.step >= config.min_step
    }
}

/// What a round's members do besides their pattern (see the module docs).
#[derive(Clone, Copy, Debug)]
pub enum Mode<'a> {
    /// Each member also makes a difference move.
    Explore,
    /// The members searching the front ([`Goal::Front`]) are the front to report: each moves to
    /// its candidate that adds the most hypervolume, in `space`, to the front of the others.
    Polish(&'a FrontSpace),
}

/// The objective space of a polished front, and the points it keeps beating.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontSpace {
    /// The map of objective vectors into the space.
    pub normalisation: Normalisation,
    /// The hypervolume's reference point in the space.
    pub reference: Vec<f64>,
    /// Points that some member beats (dominates) and keeps beating: the first member beating
    /// each keeps its [`Goal::Front`] search, as each objective's least member does, so that a
    /// target beaten and each objective's extreme stay in the front.
    pub keep_beating: Vec<Vec<f64>>,
}

/// The front a polishing round's [`Goal::Front`] members form, in its [`FrontSpace`]: member
/// `m`'s objectives are row `rows[m]` of `points`, kept current as the members move; `held`
/// marks the members that keep their [`Goal::Front`] search (see [`FrontSpace::keep_beating`]).
struct PolishedFront<'a> {
    space: &'a FrontSpace,
    points: Vec<f64>,
    rows: Vec<Option<usize>>,
    held: Vec<bool>,
    image: Vec<f64>,
}

impl<'a> PolishedFront<'a> {
    fn new(space: &'a FrontSpace, members: &[Member]) -> Self {
        let mut points = Vec::new();
        let mut count = 0;
        let rows = members
            .iter()
            .map(|m| {
                (m.goal == Goal::Front).then(|| {
                    space.normalisation.push(&m.f, &mut points);
                    count += 1;
                    count - 1
                })
            })
            .collect();
        let held = held(members, &space.keep_beating);
        Self {
            space,
            points,
            rows,
            held,
            image: Vec::new(),
        }
    }

    /// The rows of every member but `m`.
    fn others(&self, m: usize) -> Vec<f64> {
        let k = self.space.reference.len();
        let skip = self.rows[m];
        self.points
            .chunks(k)
            .enumerate()
            .filter(|&(r, _)| Some(r) != skip)
            .flat_map(|(_, p)| p.iter().copied())
            .collect()
    }

    /// The hypervolume that objectives `f` add to the front `others`.
    fn contribution(&mut self, others: &[f64], f: &[f64]) -> Result<f64> {
        self.image.clear();
        self.space.normalisation.push(f, &mut self.image);
        contribution_to(&self.image, others, &self.space.reference)
    }

    /// Member `m` moved to objectives `f`.
    fn set(&mut self, m: usize, f: &[f64]) {
        if let Some(r) = self.rows[m] {
            let k = self.space.reference.len();
            self.image.clear();
            self.space.normalisation.push(f, &mut self.image);
            self.points[r * k..(r + 1) * k].copy_from_slice(&self.image);
        }
    }
}

/// The members of a polished front (its [`Goal::Front`] members) that keep the ε-constraint
/// search: each objective's least member (the first on a tie) and the first member beating
/// each point of `keep_beating` (see [`FrontSpace::keep_beating`]).
fn held(members: &[Member], keep_beating: &[Vec<f64>]) -> Vec<bool> {
    let front: Vec<usize> = (0..members.len())
        .filter(|&m| members[m].goal == Goal::Front)
        .collect();
    let mut held = vec![false; members.len()];
    let k = front.first().map_or(0, |&m| members[m].f.len());
    for j in 0..k {
        if let Some(&m) = front
            .iter()
            .min_by(|&&a, &&b| members[a].f[j].total_cmp(&members[b].f[j]))
        {
            held[m] = true;
        }
    }
    for t in keep_beating {
        if let Some(&m) = front.iter().find(|&&m| achievement(&members[m].f, t) < 0.0) {
            held[m] = true;
        }
    }
    held
}

/// How a round judges one member's candidates: by its goal, or, a member of a polished front
/// that is not held, by the hypervolume a candidate adds to the front of the others (more than
/// its own position adds). [`Judge::score`] is lower for a better candidate.
enum Judge<'f, 'a> {
    Goal,
    Front {
        front: &'f mut PolishedFront<'a>,
        others: Vec<f64>,
        own: f64,
    },
}

impl<'f, 'a> Judge<'f, 'a> {
    fn new(front: Option<&'f mut PolishedFront<'a>>, m: usize, member: &Member) -> Result<Self> {
        Ok(match front.filter(|f| f.rows[m].is_some() && !f.held[m]) {
            None => Judge::Goal,
            Some(front) => {
                let others = front.others(m);
                let own = front.contribution(&others, &member.f)?;
                Judge::Front { front, others, own }
            }
        })
    }

    /// The score of candidate `(f, g)` for `member`, `None` when it is not acceptable.
    fn score(&mut self, f: &[f64], g: &[f64], member: &Member) -> Result<Option<f64>> {
        Ok(match self {
            Judge::Goal => member
                .goal
                .acceptable(f, g, &member.f)
                .then(|| member.goal.score(f)),
            Judge::Front { front, others, own } => {
                if !admissible(f, g) {
                    return Ok(None);
                }
                let c = front.contribution(others, f)?;
                (c > *own).then_some(-c)
            }
        })
    }
}

/// The ε-constraint pattern search over a box (see the module docs).
#[derive(Clone, Debug)]
pub struct Poll {
    config: PollConfig,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Members' candidates of the last round: `(member, x)`, in poll order.
    owners: Vec<usize>,
    /// Whether each candidate is a point of its member's stencil (a coordinate or exchange
    /// step), which the quadratic models are fitted to.
    stencil: Vec<bool>,
    /// Whether a member moved to each candidate of the last round.
    accepted: Vec<bool>,
    /// The members polled in the last round, in order.
    polled: Vec<usize>,
    candidates: Vec<f64>,
    evals: Evaluations,
}

impl Poll {
    /// A search over `[lower, upper]` with validated steps.
    pub fn new(config: PollConfig, lower: &[f64], upper: &[f64]) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            owners: Vec::new(),
            stencil: Vec::new(),
            accepted: Vec::new(),
            polled: Vec::new(),
            candidates: Vec::new(),
            evals: Evaluations::default(),
        })
    }

    /// The candidates of the last [`Poll::ask`] (`count × n_vars`, row-major).
    pub fn candidates(&self) -> &[f64] {
        &self.candidates
    }

    /// The step configuration.
    pub fn config(&self) -> &PollConfig {
        &self.config
    }

    /// A new member at a feasible point searching for `goal`, with the initial step.
    pub fn member(&self, x: &[f64], f: &[f64], g: &[f64], goal: Goal) -> Member {
        Member {
            goal,
            x: x.to_vec(),
            f: f.to_vec(),
            g: g.to_vec(),
            step: self.config.initial_step,
            moves: 0,
            momentum: vec![0.0; x.len()],
            proposals: Vec::new(),
        }
    }

    /// Candidates one round would evaluate for `member` (an upper bound: candidates outside the
    /// box are skipped).
    pub fn candidates_per_member(&self) -> usize {
        let n = self.lower.len();
        if n <= FULL_PATTERN_MAX_VARS {
            2 + 2 * n + n * n.saturating_sub(1) + model_step::STEP_FRACTIONS.len()
        } else {
            2 + 4 * FULL_PATTERN_MAX_VARS
        }
    }

    /// One round over the active members, at most `budget` evaluations (members are polled in
    /// order until the next one's candidates would not fit): builds every candidate, evaluates
    /// them all in one `evaluator` call, and moves each member to its best acceptable
    /// candidate or halves its step, and fits each member's models for its next round's model
    /// step. In [`Mode::Polish`] no difference moves are made, and the members searching the
    /// front raise its hypervolume (the planner's polish; see the module docs). Returns the
    /// candidates, their evaluations (for the archive) and whether a member moved to each;
    /// empty when no member is active or none fits the budget. It is [`Poll::ask`], one
    /// evaluator call and [`Poll::tell`].
    pub fn round<E: Evaluator + ?Sized>(
        &mut self,
        members: &mut [Member],
        evaluator: &mut E,
        budget: usize,
        mode: Mode,
        rng: &mut SwarmRng,
    ) -> Result<(&[f64], &Evaluations, &[bool])> {
        self.ask(members, budget, matches!(mode, Mode::Explore), rng);
        if self.owners.is_empty() {
            self.evals.resize(0, evaluator.dims());
            return Ok((&self.candidates, &self.evals, &self.accepted));
        }
        evaluator.evaluate(&self.candidates, &mut self.evals)?;
        self.settle(members, mode)
    }

    /// The ask half of [`Poll::round`]: the candidates of the active members that fit in
    /// `budget` evaluations (`count × n_vars`, row-major; empty when no member is active or
    /// none fits), with the difference moves when `explore`. Its draws come from `rng`.
    pub fn ask(
        &mut self,
        members: &[Member],
        budget: usize,
        explore: bool,
        rng: &mut SwarmRng,
    ) -> &[f64] {
        self.owners.clear();
        self.stencil.clear();
        self.accepted.clear();
        self.candidates.clear();
        self.polled.clear();
        let per_member = self.candidates_per_member();
        for (m, member) in members.iter().enumerate() {
            if !member.active(&self.config) {
                continue;
            }
            if self.owners.len() + per_member > budget {
                break;
            }
            self.polled.push(m);
            self.push_pattern(m, members, explore, rng);
        }
        &self.candidates
    }

    /// The tell half of [`Poll::round`]: `evals`, the evaluations of the candidates
    /// [`Poll::ask`] returned for the same `members`, move them (see [`Poll::round`]). Returns
    /// the candidates, their evaluations and whether a member moved to each.
    pub fn tell(
        &mut self,
        members: &mut [Member],
        evals: &Evaluations,
        mode: Mode,
    ) -> Result<(&[f64], &Evaluations, &[bool])> {
        self.evals.clone_from(evals);
        self.settle(members, mode)
    }

    /// Moves the polled members by the evaluations in `self.evals` of their candidates.
    fn settle(
        &mut self,
        members: &mut [Member],
        mode: Mode,
    ) -> Result<(&[f64], &Evaluations, &[bool])> {
        let n = self.lower.len();
        if self.evals.n != self.owners.len() {
            return Err(Error::invalid(
                "evaluator",
                format!(
                    "returned {} rows for {} candidates",
                    self.evals.n,
                    self.owners.len()
                ),
            ));
        }
        let Some(&first_member) = self.polled.first() else {
            return Ok((&self.candidates, &self.evals, &self.accepted));
        };
        let (k, nc) = (members[first_member].f.len(), members[first_member].g.len());
        if self.evals.objectives.len() != self.evals.n * k
            || self.evals.constraints.len() != self.evals.n * nc
        {
            return Err(Error::invalid(
                "evaluator",
                format!(
                    "returned {} objective and {} constraint values for {} candidates of {k} \
                     and {nc}",
                    self.evals.objectives.len(),
                    self.evals.constraints.len(),
                    self.evals.n
                ),
            ));
        }
        let polled = std::mem::take(&mut self.polled);
        let mut front = match mode {
            Mode::Explore => None,
            Mode::Polish(space) => Some(PolishedFront::new(space, members)),
        };
        self.accepted.resize(self.owners.len(), false);
        // the members one after the other (a polished member sees the moves of those before it):
        // its best acceptable candidate, the sum of its acceptable steps, its models
        let mut first = 0;
        for &m in &polled {
            let end = first + self.owners[first..].iter().take_while(|&&o| o == m).count();
            let model = self.fit(m, &members[m], k);
            let member = &mut members[m];
            let mut judge = Judge::new(front.as_mut(), m, member)?;
            member.momentum.fill(0.0);
            let mut best: Option<(usize, f64)> = None;
            for c in first..end {
                let f = &self.evals.objectives[c * k..(c + 1) * k];
                let g = &self.evals.constraints[c * nc..(c + 1) * nc];
                let Some(score) = judge.score(f, g, member)? else {
                    continue;
                };
                for d in 0..n {
                    member.momentum[d] += self.candidates[c * n + d] - member.x[d];
                }
                if best.is_none_or(|(_, b)| score < b) {
                    best = Some((c, score));
                }
            }
            match best {
                Some((c, _)) => {
                    self.accepted[c] = true;
                    member
                        .x
                        .copy_from_slice(&self.candidates[c * n..(c + 1) * n]);
                    member
                        .f
                        .copy_from_slice(&self.evals.objectives[c * k..(c + 1) * k]);
                    member
                        .g
                        .copy_from_slice(&self.evals.constraints[c * nc..(c + 1) * nc]);
                    member.step = (2.0 * member.step).min(self.config.max_step);
                    member.moves += 1;
                    if let Some(front) = front.as_mut() {
                        front.set(m, &member.f);
                    }
                }
                None => member.step *= 0.5,
            }
            member.proposals = model.map_or_else(Vec::new, |model| {
                model_step::sqp_proposals(&model, &member.x, &self.lower, &self.upper)
            });
            first = end;
        }
        self.polled = polled;
        Ok((&self.candidates, &self.evals, &self.accepted))
    }

    /// The quadratic models of member `m` (at its position before the round's move) fitted to
    /// its stencil's evaluations, when it searches the front with the full pattern
    /// ([`model_step`]).
    fn fit(&self, m: usize, member: &Member, k: usize) -> Option<QuadraticModels> {
        let n = self.lower.len();
        if member.goal != Goal::Front || n > FULL_PATTERN_MAX_VARS {
            return None;
        }
        let (mut points, mut values) = (Vec::new(), Vec::new());
        for (c, _) in self
            .owners
            .iter()
            .enumerate()
            .filter(|&(c, &o)| o == m && self.stencil[c])
        {
            points.extend((0..n).map(|d| self.candidates[c * n + d] - member.x[d]));
            values.extend_from_slice(&self.evals.objectives[c * k..(c + 1) * k]);
        }
        QuadraticModels::fit(&member.x, &member.f, &points, &values)
    }

    /// Appends member `m`'s pattern to the candidates: the model step's proposals, the pattern
    /// move, then the coordinate, the exchange and (when `explore`) the difference directions
    /// (see the module docs).
    fn push_pattern(&mut self, m: usize, members: &[Member], explore: bool, rng: &mut SwarmRng) {
        let member = &members[m];
        let n = self.lower.len();
        let (lower, upper) = (&self.lower, &self.upper);
        let mut push = |x: &[f64], at: &[(usize, f64)], clamp: bool, stencil: bool| {
            let base = self.candidates.len();
            self.candidates.extend_from_slice(x);
            for &(d, v) in at {
                let v = if clamp {
                    v.clamp(lower[d], upper[d])
                } else {
                    v
                };
                if !(lower[d] <= v && v <= upper[d]) {
                    self.candidates.truncate(base);
                    return;
                }
                self.candidates[base + d] = v;
            }
            if self.candidates[base..] == *x {
                self.candidates.truncate(base);
                return;
            }
            self.owners.push(m);
            self.stencil.push(stencil);
        };
        for y in member.proposals.chunks(n) {
            let at: Vec<(usize, f64)> = y.iter().copied().enumerate().collect();
            push(&member.x, &at, true, false);
        }
        if member.momentum.iter().any(|&v| v != 0.0) {
            let at: Vec<(usize, f64)> = (0..n)
                .map(|d| (d, member.x[d] + member.momentum[d]))
                .collect();
            push(&member.x, &at, true, false);
        }
        let range = |d: usize| upper[d] - lower[d];
        let full = n <= FULL_PATTERN_MAX_VARS;
        let coordinates = if full { n } else { FULL_PATTERN_MAX_VARS };
        for c in 0..coordinates {
            let d = if full { c } else { rng.index(n) };
            for sign in [1.0, -1.0] {
                push(
                    &member.x,
                    &[(d, member.x[d] + sign * member.step * range(d))],
                    true,
                    true,
                );
            }
        }
        let mut exchange = |i: usize, j: usize| {
            let h = member.step * range(i).min(range(j));
            push(
                &member.x,
                &[(i, member.x[i] + h), (j, member.x[j] - h)],
                false,
                true,
            );
        };
        if full {
            for i in 0..n {
                for j in (0..n).filter(|&j| j != i) {
                    exchange(i, j);
                }
            }
        } else {
            for _ in 0..2 * FULL_PATTERN_MAX_VARS {
                let i = rng.index(n);
                let j = (i + 1 + rng.index(n - 1)) % n;
                exchange(i, j);
            }
        }
        if !explore {
            return;
        }
        if let Some((a, b, scale)) = difference_draw(m, members.len(), rng) {
            let at: Vec<(usize, f64)> = (0..n)
                .map(|d| (d, member.x[d] + scale * (members[a].x[d] - members[b].x[d])))
                .collect();
            push(&member.x, &at, true, false);
        }
    }
}

/// The draws of member `m`'s difference move `x_m + F (x_a − x_b)`: two other members
/// `a ≠ b` of `count`, uniformly, and `F` uniform in `[0.5, 1)` (the mutation of differential
/// evolution, Storn & Price 1997); `None` with fewer than three members.
fn difference_draw(m: usize, count: usize, rng: &mut SwarmRng) -> Option<(usize, usize, f64)> {
    if count < 3 {
        return None;
    }
    let a = (m + 1 + rng.index(count - 1)) % count;
    // the `b`-th of the members other than `m` and `a`
    let (lo, hi) = (m.min(a), m.max(a));
    let mut b = rng.index(count - 2);
    if b >= lo {
        b += 1;
    }
    if b >= hi {
        b += 1;
    }
    Some((a, b, 0.5 + 0.5 * rng.unit()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::CpuEvaluator;
    use crate::pareto::dominates;
    use crate::problem::Problem;
    use crate::problem::zdt::{Zdt, ZdtKind};

    #[test]
    fn moves_dominate_their_start_and_reach_the_front() {
        // ZDT1 from points well above its front (g > 1): every accepted move dominates its
        // start, and the last objective comes down towards the true front f2 = 1 - sqrt(f1)
        let p = Zdt::new(ZdtKind::Zdt1);
        let mut e = CpuEvaluator::new(&p);
        let mut poll =
            Poll::new(PollConfig::default(), p.lower_bounds(), p.upper_bounds()).unwrap();
        let mut rng = SwarmRng::new(3);
        let n = p.n_vars();
        let mut members: Vec<Member> = [0.1, 0.4, 0.8]
            .iter()
            .map(|&x1| {
                let mut x = vec![0.3; n];
                x[0] = x1;
                let mut out = Evaluations::default();
                e.evaluate(&x, &mut out).unwrap();
                poll.member(&x, &out.objectives, &out.constraints, Goal::Front)
            })
            .collect();
        let starts: Vec<Vec<f64>> = members.iter().map(|m| m.f.clone()).collect();
        let mut evaluations = 0;
        for _ in 0..60 {
            let before: Vec<Vec<f64>> = members.iter().map(|m| m.f.clone()).collect();
            let (x, ev, accepted) = poll
                .round(&mut members, &mut e, usize::MAX, Mode::Explore, &mut rng)
                .unwrap();
            evaluations += ev.n;
            assert_eq!(x.len(), ev.n * n);
            for (m, b) in members.iter().zip(&before) {
                assert!(m.f == *b || dominates(&m.f, b), "{:?} vs {b:?}", m.f);
            }
            // one accepted candidate per member that moved, each at that member's position
            let moved = members.iter().zip(&before).filter(|(m, b)| m.f != **b);
            assert_eq!(accepted.iter().filter(|&&a| a).count(), moved.count());
            for c in (0..ev.n).filter(|&c| accepted[c]) {
                assert!(members.iter().any(|m| m.x == x[c * n..(c + 1) * n]));
            }
        }
        assert!(evaluations > 0);
        for (m, s) in members.iter().zip(&starts) {
            assert!(dominates(&m.f, s));
            assert_eq!(
                m.f[0], s[0],
                "f1 = x1 is a cap, and x1 moves only to lower f1"
            );
            let front = 1.0 - m.f[0].sqrt();
            let start_gap = s[1] - (1.0 - s[0].sqrt());
            // the distance to the true front shrinks by more than half
            assert!(
                m.f[1] - front < 0.5 * start_gap,
                "{:?} gap {start_gap}",
                m.f
            );
        }
    }

    #[test]
    fn a_polish_spreads_a_clumped_front_and_raises_its_hypervolume() {
        // five members on the true front of the 2-objective DTLZ2 with 3 variables (a quarter
        // circle, x_2 = x_3 = 0.5): the two extremes and three clumped at x_1 = 0.30-0.36.
        // Each polishing round raises the front's hypervolume, no member moves to a point its
        // position dominates, the extremes stay, and the clump spreads out
        use crate::indicators::hypervolume;
        use crate::problem::dtlz::Dtlz2;
        let p = Dtlz2::new(2, 3).unwrap();
        let mut e = CpuEvaluator::new(&p);
        let mut poll =
            Poll::new(PollConfig::default(), p.lower_bounds(), p.upper_bounds()).unwrap();
        let mut rng = SwarmRng::new(2);
        let mut members: Vec<Member> = [0.0, 0.30, 0.33, 0.36, 1.0]
            .iter()
            .map(|&x1| {
                let x = [x1, 0.5, 0.5];
                let mut out = Evaluations::default();
                e.evaluate(&x, &mut out).unwrap();
                poll.member(&x, &out.objectives, &out.constraints, Goal::Front)
            })
            .collect();
        let mut space = FrontSpace {
            normalisation: Normalisation::of(members.iter().map(|m| m.f.as_slice()), 2),
            reference: vec![1.1, 1.1],
            keep_beating: Vec::new(),
        };
        // a point just above the middle member, to keep beating: that member stays, the
        // others move
        let mut held_members = members.clone();
        space.keep_beating = vec![members[2].f.iter().map(|v| v * 1.001).collect()];
        for _ in 0..10 {
            poll.round(
                &mut held_members,
                &mut e,
                usize::MAX,
                Mode::Polish(&space),
                &mut rng,
            )
            .unwrap();
        }
        assert_eq!(held_members[2].f, members[2].f);
        assert!(held_members[1].f != members[1].f && held_members[3].f != members[3].f);
        space.keep_beating.clear();
        let hv = |members: &[Member]| {
            let mut rows = Vec::new();
            for m in members {
                space.normalisation.push(&m.f, &mut rows);
            }
            hypervolume(&rows, &space.reference).unwrap()
        };
        let (start, ends) = (hv(&members), [members[0].f.clone(), members[4].f.clone()]);
        let mut last = start;
        for _ in 0..40 {
            let before: Vec<Vec<f64>> = members.iter().map(|m| m.f.clone()).collect();
            poll.round(
                &mut members,
                &mut e,
                usize::MAX,
                Mode::Polish(&space),
                &mut rng,
            )
            .unwrap();
            for (m, b) in members.iter().zip(&before) {
                assert!(!dominates(b, &m.f), "{b:?} dominates its move {:?}", m.f);
            }
            let now = hv(&members);
            assert!(now >= last, "{now} < {last}");
            last = now;
        }
        assert_eq!([members[0].f.clone(), members[4].f.clone()], ends);
        // the members stay on the circle, and the clump's outer members move well apart
        for m in &members {
            assert!((m.f[0].hypot(m.f[1]) - 1.0).abs() < 1e-3, "{:?}", m.f);
        }
        // (measured: HV 0.2921 -> 0.3515, angles 0, 0.503, 0.786, 1.072, pi/2: the optimal
        // spacing is symmetric about pi/4)
        let angle = |m: &Member| m.f[1].atan2(m.f[0]);
        assert!(last > start + 0.05, "{start} -> {last}");
        let quarter = std::f64::consts::FRAC_PI_4;
        assert!((angle(&members[2]) - quarter).abs() < 0.01);
        assert!((angle(&members[1]) + angle(&members[3]) - 2.0 * quarter).abs() < 0.01);
        assert!(angle(&members[3]) - angle(&members[1]) > 0.5);
    }

    #[test]
    fn budget_and_box_are_kept() {
        let p = Zdt::new(ZdtKind::Zdt1);
        let mut e = CpuEvaluator::new(&p);
        let mut poll =
            Poll::new(PollConfig::default(), p.lower_bounds(), p.upper_bounds()).unwrap();
        let mut rng = SwarmRng::new(1);
        let x = vec![0.0; p.n_vars()];
        let mut out = Evaluations::default();
        e.evaluate(&x, &mut out).unwrap();
        let mut members = vec![poll.member(&x, &out.objectives, &out.constraints, Goal::Front); 3];
        let per = poll.candidates_per_member();
        // room for two members' worst-case patterns: at x = 0 most steps leave the box, so the
        // third fits too; the budget is kept and every candidate is inside the box
        let budget = 2 * per + 1;
        let (cands, ev, _) = poll
            .round(&mut members, &mut e, budget, Mode::Explore, &mut rng)
            .unwrap();
        assert!(ev.n <= budget && ev.n > 0);
        assert!(cands.iter().all(|v| (0.0..=1.0).contains(v)));
        // exactly one member's worst case: only the first is polled
        let mut fresh = vec![members[0].clone(); 3];
        fresh
            .iter_mut()
            .for_each(|m| m.step = PollConfig::default().initial_step);
        let (_, ev, _) = poll
            .round(&mut fresh, &mut e, per, Mode::Explore, &mut rng)
            .unwrap();
        assert!(ev.n <= per);
        assert_eq!(fresh[1].step, PollConfig::default().initial_step);
        let (_, ev, _) = poll
            .round(&mut members, &mut e, per - 1, Mode::Explore, &mut rng)
            .unwrap();
        assert_eq!(ev.n, 0);
    }

    #[test]
    fn config_errors_name_the_field() {
        let bad = PollConfig {
            min_step: 0.0,
            ..PollConfig::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("min_step"));
        let bad = PollConfig {
            initial_step: 0.5,
            ..PollConfig::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("initial_step")
        );
    }
}
