//! [`PlanSnapshot`]: a planned run between two generations as plain data, for checkpoints: the
//! swarm's [`SwarmSnapshot`] and the refinement's members, counts and converged positions, every
//! `f64` as its bit pattern. And [`PlanConfig::identity`], what a checkpoint records of the
//! configuration so that it continues only the run it was taken from.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{PlanConfig, PlanState, RefineStats, Refinement};
use crate::error::{Error, Result};
use crate::eval::Dims;
use crate::f64_bits;
use crate::mopso::{Mopso, SwarmSnapshot};
use crate::refine::{Goal, Member, PollConfig};

/// A planned run's state between two generations ([`PlanState::snapshot`]; resumed by
/// [`super::Start::Resume`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSnapshot {
    swarm: SwarmSnapshot,
    /// Generations done after the initial swarm (swarm iterations, then refinement rounds).
    generation: usize,
    /// Evaluations made.
    evaluations: usize,
    members: Vec<MemberSnapshot>,
    stats: RefineStats,
    /// The converged positions' bit patterns, sorted.
    converged: Vec<Vec<u64>>,
    /// The members resting until chosen again, sorted by position (bit patterns).
    resting: Vec<MemberSnapshot>,
    /// Whether the members are the polished front (chosen once for the polish).
    #[serde(default)]
    polished: bool,
}

/// A refinement [`Member`], `f64` as bit patterns; `target` is the point of a
/// [`Goal::Beat`] member (`None`: [`Goal::Front`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MemberSnapshot {
    #[serde(with = "f64_bits::vec")]
    x: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    f: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    g: Vec<f64>,
    #[serde(with = "f64_bits")]
    step: f64,
    moves: usize,
    target: Option<Target>,
    #[serde(with = "f64_bits::vec")]
    momentum: Vec<f64>,
    #[serde(with = "f64_bits::vec", default)]
    proposals: Vec<f64>,
}

/// The point a [`Goal::Beat`] member searches to beat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
struct Target(#[serde(with = "f64_bits::vec")] Vec<f64>);

impl From<&Member> for MemberSnapshot {
    fn from(m: &Member) -> Self {
        Self {
            x: m.x.clone(),
            f: m.f.clone(),
            g: m.g.clone(),
            step: m.step,
            moves: m.moves,
            target: match &m.goal {
                Goal::Front => None,
                Goal::Beat(t) => Some(Target(t.clone())),
            },
            momentum: m.momentum.clone(),
            proposals: m.proposals.clone(),
        }
    }
}

impl From<MemberSnapshot> for Member {
    fn from(m: MemberSnapshot) -> Self {
        Self {
            x: m.x,
            f: m.f,
            g: m.g,
            step: m.step,
            moves: m.moves,
            goal: m.target.map_or(Goal::Front, |Target(t)| Goal::Beat(t)),
            momentum: m.momentum,
            proposals: m.proposals,
        }
    }
}

impl PlanSnapshot {
    /// Generations done after the initial swarm.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Evaluations made.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Whether the refinement had begun.
    pub fn refining(&self) -> bool {
        !self.members.is_empty()
    }
}

impl PlanState {
    /// The state as plain data (for a checkpoint).
    pub fn snapshot(&self) -> PlanSnapshot {
        let r = &self.refinement;
        let mut converged: Vec<Vec<u64>> = r.converged.iter().cloned().collect();
        converged.sort_unstable();
        let mut resting: Vec<(&Vec<u64>, &Member)> = r.resting.iter().collect();
        resting.sort_unstable_by_key(|(x, _)| *x);
        PlanSnapshot {
            swarm: self.swarm.snapshot(),
            generation: self.swarm.iteration(),
            evaluations: self.swarm.evaluations(),
            members: r.members.iter().map(MemberSnapshot::from).collect(),
            stats: r.stats.clone(),
            converged,
            resting: resting.into_iter().map(|(_, m)| m.into()).collect(),
            polished: r.polished,
        }
    }

    /// The state saved in `snap`, for a run of `mopso` with the targets `improve_on` over
    /// `[lower, upper]` with an evaluator of `dims`; the error says what does not fit.
    pub(super) fn restore(
        snap: PlanSnapshot,
        mopso: &Mopso,
        improve_on: &[Vec<f64>],
        dims: Dims,
        lower: &[f64],
        upper: &[f64],
    ) -> Result<Self> {
        let swarm = mopso.restore(snap.swarm, dims, lower, upper)?;
        let bad =
            |what: String| Error::invalid("checkpoint", format!("does not fit this run: {what}"));
        if swarm.iteration() != snap.generation || swarm.evaluations() != snap.evaluations {
            return Err(bad("its counts disagree with its swarm".into()));
        }
        let (nv, k, nc) = (dims.n_vars, dims.n_objectives, dims.n_constraints);
        for (i, m) in snap.members.iter().chain(&snap.resting).enumerate() {
            let target_ok = m.target.as_ref().is_none_or(|Target(t)| t.len() == k);
            if m.x.len() != nv
                || m.momentum.len() != nv
                || m.proposals.len() % nv.max(1) != 0
                || m.f.len() != k
                || m.g.len() != nc
                || !target_ok
            {
                return Err(bad(format!("refinement member {i} has the wrong sizes")));
            }
        }
        if snap.converged.iter().any(|x| x.len() != nv) {
            return Err(bad("a converged position has the wrong size".into()));
        }
        let members: Vec<Member> = snap.members.into_iter().map(Member::from).collect();
        // no members yet, or those beating the targets first and then the front's
        let goals_fit = members.is_empty()
            || (members.len() >= improve_on.len()
                && members
                    .iter()
                    .enumerate()
                    .all(|(i, m)| match improve_on.get(i) {
                        Some(t) => m.goal == Goal::Beat(t.clone()),
                        None => m.goal == Goal::Front,
                    }));
        if !goals_fit {
            return Err(bad(
                "its refinement members do not search the targets of improve_on".into(),
            ));
        }
        if snap.resting.iter().any(|m| m.target.is_some()) {
            return Err(bad(
                "a resting member searches a target of improve_on".into()
            ));
        }
        let resting = snap
            .resting
            .into_iter()
            .map(|m| (m.x.iter().map(|v| v.to_bits()).collect(), Member::from(m)))
            .collect();
        Ok(Self {
            swarm,
            refinement: Refinement {
                members,
                stats: snap.stats,
                converged: snap.converged.into_iter().collect(),
                resting,
                polished: snap.polished,
            },
        })
    }
}

impl PlanConfig {
    /// Everything of the configuration that a run's result depends on, as JSON (the method,
    /// every swarm setting, the budget, the swarm's iterations and share, the refinement's steps
    /// and targets): a checkpoint records it, and continues only a run with the same.
    pub fn identity(&self) -> Value {
        // destructured, so that a new setting cannot be left out
        let PlanConfig {
            method,
            swarm,
            budget,
            iterations,
            swarm_share,
            polish_share,
            poll,
            improve_on,
        } = self;
        let PollConfig {
            initial_step,
            max_step,
            min_step,
        } = poll;
        json!({
            "method": method,
            "swarm": swarm,
            "budget": budget,
            "iterations": iterations,
            "swarm_share": swarm_share,
            "polish_share": polish_share,
            "poll": {"initial_step": initial_step, "max_step": max_step, "min_step": min_step},
            "improve_on": improve_on,
        })
    }
}

#[cfg(test)]
mod tests {
    use std::ops::ControlFlow;

    use super::super::{Method, PlanConfig, Planned, Start, plan, plan_with};
    use super::*;
    use crate::eval::CpuEvaluator;
    use crate::mopso::MopsoConfig;
    use crate::problem::zdt::{Zdt, ZdtKind};

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The run stopped after generation `stop` and written to JSON, then resumed from it; and
    /// how many members rested in the snapshot.
    fn stopped_and_resumed(config: &PlanConfig, p: &Zdt, stop: usize) -> (Planned, Planned, usize) {
        let mut e = CpuEvaluator::new(p);
        let mut saved = None;
        let first = plan_with(config, &mut e, Start::Fresh(Vec::new()), |s| {
            if s.swarm().iteration() == stop {
                saved = Some(serde_json::to_string(&s.snapshot()).unwrap());
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
        let snap: PlanSnapshot = serde_json::from_str(&saved.expect("stopped")).unwrap();
        let resting = snap.resting.len();
        let resumed = plan_with(config, &mut e, Start::Resume(Box::new(snap)), |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        (first, resumed, resting)
    }

    fn assert_same(a: &Planned, b: &Planned) {
        assert_eq!(a.result.evaluations, b.result.evaluations);
        assert_eq!(a.result.history, b.result.history);
        assert_eq!(a.refine, b.refine);
        for (fa, fb) in [
            (&a.result.front, &b.result.front),
            (&a.result.archive, &b.result.archive),
        ] {
            assert_eq!(fa.len(), fb.len());
            for (x, y) in fa.iter().zip(fb) {
                assert_eq!(bits(&x.x), bits(&y.x));
                assert_eq!(bits(&x.objectives), bits(&y.objectives));
            }
        }
    }

    /// Stopped after the initial swarm, during the swarm, at its last iteration, and in the
    /// refinement (first round, later rounds, after restarts), and resumed from the JSON of
    /// its state: the same front, archive, history and counts as the run never stopped, for the
    /// refined method (with a target to improve on) and the paper's. A stopped run is marked.
    #[test]
    fn a_run_resumed_anywhere_ends_as_the_uninterrupted_one() {
        let p = Zdt::new(ZdtKind::Zdt1);
        let swarm = MopsoConfig {
            population: 20,
            archive: 8,
            ..MopsoConfig::default()
        };
        // enough rounds that members rest and are chosen again (a snapshot without them
        // fails here)
        let refined = PlanConfig {
            budget: Some(6_000),
            swarm_share: 0.2,
            improve_on: vec![vec![0.5, 0.6]],
            swarm: swarm.clone(),
            ..PlanConfig::default()
        };
        let paper = PlanConfig {
            iterations: Some(12),
            ..PlanConfig::paper(swarm)
        };
        for config in [&refined, &paper] {
            let mut e = CpuEvaluator::new(&p);
            let whole = plan(config, &mut e, |_| {}).unwrap();
            assert!(!whole.interrupted);
            let last = whole.result.history.len() - 1;
            let swarm_end = config.resolved_swarm().unwrap().iterations;
            if config.method == Method::Refined {
                assert!(whole.refine.rounds >= 4, "{:?}", whole.refine);
            }
            // the swarm's first generations and its last, and every refinement round
            let mut rested = 0;
            for stop in [0, 5].into_iter().chain(swarm_end - 1..last) {
                let (first, resumed, resting) = stopped_and_resumed(config, &p, stop);
                assert!(first.interrupted && !resumed.interrupted);
                assert_eq!(first.result.history.len(), stop + 1);
                assert_same(&resumed, &whole);
                rested = rested.max(resting);
            }
            if config.method == Method::Refined {
                assert!(rested > 0, "some member rested at a stop");
            }
        }
    }

    /// A snapshot resumed with other targets to improve on is refused.
    #[test]
    fn a_snapshot_with_other_targets_is_refused() {
        let p = Zdt::new(ZdtKind::Zdt1);
        let config = PlanConfig {
            budget: Some(1_000),
            swarm_share: 0.2,
            improve_on: vec![vec![0.5, 0.6]],
            swarm: MopsoConfig {
                population: 20,
                archive: 8,
                ..MopsoConfig::default()
            },
            ..PlanConfig::default()
        };
        let mut e = CpuEvaluator::new(&p);
        let mut saved = None;
        plan_with(&config, &mut e, Start::Fresh(Vec::new()), |s| {
            saved = Some(s.snapshot());
            if s.swarm().iteration() == 12 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
        let other = PlanConfig {
            improve_on: vec![vec![0.4, 0.6]],
            ..config.clone()
        };
        let err = plan_with(
            &other,
            &mut e,
            Start::Resume(Box::new(saved.unwrap())),
            |_| ControlFlow::Continue(()),
        )
        .unwrap_err();
        assert!(err.to_string().contains("improve_on"), "{err}");
        assert_ne!(config.identity(), other.identity());
    }
}
