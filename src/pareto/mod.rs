//! Pareto dominance and the non-dominated subset of a set of objective vectors (all objectives
//! minimised). Used by the problems (their true fronts), the optimiser (personal bests and the
//! archive) and the reports; it depends on none of them (only on [`crate::indicators`] for the
//! hypervolume).
//!
//! * [`dominance`]: Pareto dominance and Deb's constraint-domination.
//! * [`nondominated`]: the constraint-non-dominated subset, `O(n log n)` for 2 and 3 objectives.
//! * [`contribution`]: exact hypervolume contributions (2 and 3 objectives) and the subset chosen
//!   by removing the least contributor repeatedly.
//! * [`crowding`]: thinning by crowding distance, one point at a time.
//! * [`screen`]: a constant-time screen for points strictly dominated by a reference set.

use rayon::slice::ParallelSliceMut;

pub mod contribution;
pub mod crowding;
pub mod dominance;
pub mod nondominated;
mod ranked;
pub mod screen;

pub use contribution::{contributions, select_by_contribution};
pub use crowding::CrowdingPruner;
pub use dominance::{constrained_dominates, dominates, violation, weakly_dominates};
pub use nondominated::NonDominated;
pub use screen::DominanceScreen;

/// Sorts of at least this many keys run on rayon's threads (measured: below it the split costs
/// more than it saves).
const PARALLEL_SORT_MIN: usize = 32_768;

/// A `u64` whose order is `f64::total_cmp`'s order of `f` (`-0.0` before `0.0`, NaNs at the
/// ends): integer keys sort several times faster than a float comparator.
fn total_key(f: f64) -> u64 {
    let bits = f.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

/// Sorts `keyed`, whose entries are distinct (an index in each): in parallel from
/// [`PARALLEL_SORT_MIN`] entries. Distinct entries have one sorted order, so the result does
/// not depend on the thread count.
fn sort_keyed(keyed: &mut [(u64, usize)]) {
    if keyed.len() >= PARALLEL_SORT_MIN {
        keyed.par_sort_unstable();
    } else {
        keyed.sort_unstable();
    }
}
