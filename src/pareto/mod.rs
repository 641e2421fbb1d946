//! Pareto dominance and the non-dominated subset of a set of objective vectors (all objectives
//! minimised). Used by the problems (their true fronts), the optimiser (personal bests and the
//! archive) and the reports; it depends on none of them.
//!
//! * [`dominance`]: Pareto dominance and Deb's constraint-domination.
//! * [`nondominated`]: the constraint-non-dominated subset, `O(n log n)` for 2 and 3 objectives.
//! * [`contribution`]: exact hypervolume contributions (2 and 3 objectives) and the subset chosen
//!   by removing the least contributor repeatedly.

pub mod contribution;
pub mod dominance;
pub mod nondominated;

pub use contribution::{contributions, select_by_contribution};
pub use dominance::{constrained_dominates, dominates, violation, weakly_dominates};
pub use nondominated::NonDominated;
