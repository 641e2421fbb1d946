//! What the planner tests compare runs by.
#![allow(dead_code)]

use trajswarm::mopso::Solution;
use trajswarm::planner::Planned;

/// Every number of a run as bits (front, then archive: each member's decision vector,
/// objectives and constraints), its history as JSON, and its evaluations: equal only when the
/// runs are bit-identical.
pub fn fingerprint(p: &Planned) -> (Vec<u64>, String, usize) {
    let bits = |s: &Solution| {
        s.x.iter()
            .chain(&s.objectives)
            .chain(&s.constraints)
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    let mut all: Vec<u64> = p.result.front.iter().flat_map(bits).collect();
    all.push(u64::MAX); // front | archive
    all.extend(p.result.archive.iter().flat_map(bits));
    let history = serde_json::to_string(&p.result.history).unwrap();
    (all, history, p.result.evaluations)
}
