//! The [`Problem`] trait: a box-bounded decision vector, `k` objectives (all minimised) and
//! inequality constraints `g_j(x) <= 0`.
//!
//! A problem evaluates one decision vector at a time into caller-provided slices, with a
//! reusable per-thread [`Problem::Workspace`], so that [`crate::eval::CpuEvaluator`] can run it
//! over a whole swarm in parallel without allocating.
//!
//! Benchmark problems with known fronts: [`zdt`] (ZDT1-4, ZDT6) and [`dtlz`] (DTLZ2).

pub mod dtlz;
pub mod zdt;

pub mod trajectory;

/// A multi-objective minimisation problem with box bounds and inequality constraints.
pub trait Problem: Sync {
    /// Scratch memory reused between evaluations on one thread.
    type Workspace: Send;

    /// Short name, e.g. `"zdt1"` or `"trajectory"`.
    fn name(&self) -> &str;
    /// Number of decision variables `n`.
    fn n_vars(&self) -> usize;
    /// Number of objectives `k`.
    fn n_objectives(&self) -> usize;
    /// Number of constraints; a constraint value `g <= 0` is satisfied.
    fn n_constraints(&self) -> usize {
        0
    }
    /// Lower bounds of the decision variables, length `n`.
    fn lower_bounds(&self) -> &[f64];
    /// Upper bounds of the decision variables, length `n`.
    fn upper_bounds(&self) -> &[f64];
    /// A fresh workspace for [`Problem::evaluate`].
    fn workspace(&self) -> Self::Workspace;
    /// Evaluates `x` (length `n`) into `objectives` (length `k`) and `constraints`
    /// (length [`Problem::n_constraints`]). Must be deterministic.
    fn evaluate(
        &self,
        x: &[f64],
        ws: &mut Self::Workspace,
        objectives: &mut [f64],
        constraints: &mut [f64],
    );
}
