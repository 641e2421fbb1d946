//! The reported front of a refined run: chosen from the archive by exact hypervolume
//! contribution (the extremes of each objective kept, a member beating each `improve_on`
//! target that some point beats), then single swaps (see the module docs of [`super`]).

use super::{
    HV_REFERENCE, PlanConfig, PlanState, Planned, Refinement, SWAP_NEIGHBOURS, SWAP_PASSES,
};
use crate::error::Result;
use crate::mopso::{Mopso, Solution, sort_by_objectives};
use crate::pareto::contribution::extreme_of;
use crate::pareto::{
    Normalisation, contributions, dominates, improve_by_swaps, select_by_contribution,
};
use crate::refine::{Member, achievement};

/// The result of a refined run: the archive, the best point found for each `improve_on`
/// target when it beats it, and the front chosen from the archive.
pub(super) fn refined_result(
    config: &PlanConfig,
    mopso: &Mopso,
    state: PlanState,
    backend: String,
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
    let mut result = mopso.finish(state.swarm, backend);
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
pub(super) fn beaten_targets<'t>(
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
pub(super) fn reported_front(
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

/// The archive member of least achievement to `t` (the first on a tie); the archive is not
/// empty.
pub(super) fn closest<'a>(archive: &'a [Solution], t: &[f64]) -> &'a Solution {
    archive
        .iter()
        .min_by(|a, b| achievement(&a.objectives, t).total_cmp(&achievement(&b.objectives, t)))
        .expect("the archive is not empty")
}

/// The reported front of an archive (sorted as [`crate::mopso::sorted_members`]): `size` of the archive's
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
pub(super) fn chosen_by_contribution(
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
