//! Pareto dominance and the non-dominated subset of a set of objective vectors (all objectives
//! minimised). Used by the problems (their true fronts), the optimiser (personal bests and the
//! archive) and the reports; it depends on none of them (only on [`crate::indicators`] for the
//! hypervolume).
//!
//! * [`dominance`]: Pareto dominance and Deb's constraint-domination.
//! * [`nondominated`]: the constraint-non-dominated subset, `O(n log n)` for 2 and 3 objectives.
//! * [`decision`]: choosing one solution of a front (knee, weighted sum, TOPSIS, constrained).
//! * [`contribution`]: exact hypervolume contributions (2 and 3 objectives) and the subset chosen
//!   by removing the least contributor repeatedly.
//! * [`crowding`]: thinning by crowding distance, one point at a time.
//! * [`normalise`]: objective vectors mapped onto `[0, 1]` by a set's least and greatest values.
//! * [`screen`]: a constant-time screen for points strictly dominated by a reference set.
//! * [`subset_swaps`]: a hypervolume subset improved by single swaps.

pub mod contribution;
pub mod crowding;
pub mod decision;
pub mod dominance;
pub mod nondominated;
pub mod normalise;
mod ranked;
pub mod screen;
pub mod subset_swaps;

pub use contribution::{contributions, select_by_contribution};
pub use crowding::CrowdingPruner;
pub use dominance::{constrained_dominates, dominates, violation, weakly_dominates};
pub use nondominated::NonDominated;
pub use normalise::Normalisation;
pub use screen::DominanceScreen;
pub use subset_swaps::improve_by_swaps;
