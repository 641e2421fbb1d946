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

    /// Evaluates `count = xs.len() / n_vars` decision vectors (`count × n`, row-major) into
    /// `objectives` (`count × k`) and `constraints` (`count × c`). The default calls
    /// [`Problem::evaluate`] row by row; a problem may batch the work (e.g. SIMD across rows)
    /// as long as each row's result does not depend on the other rows of the batch.
    fn evaluate_batch(
        &self,
        xs: &[f64],
        ws: &mut Self::Workspace,
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) {
        let (nv, k, c) = (self.n_vars(), self.n_objectives(), self.n_constraints());
        for (i, x) in xs.chunks_exact(nv).enumerate() {
            self.evaluate(
                x,
                ws,
                &mut objectives[i * k..(i + 1) * k],
                &mut constraints[i * c..(i + 1) * c],
            );
        }
    }
}

/// A problem behind a shared reference or an `Arc` is the problem itself: an evaluator may
/// borrow its problem or own a share of it ([`crate::eval::CpuEvaluator`]).
macro_rules! forward_problem {
    ($($ptr:ty $(: $bound:path)?),*) => {$(
        impl<P: Problem + ?Sized $(+ $bound)?> Problem for $ptr {
            type Workspace = P::Workspace;

            fn name(&self) -> &str {
                (**self).name()
            }
            fn n_vars(&self) -> usize {
                (**self).n_vars()
            }
            fn n_objectives(&self) -> usize {
                (**self).n_objectives()
            }
            fn n_constraints(&self) -> usize {
                (**self).n_constraints()
            }
            fn lower_bounds(&self) -> &[f64] {
                (**self).lower_bounds()
            }
            fn upper_bounds(&self) -> &[f64] {
                (**self).upper_bounds()
            }
            fn workspace(&self) -> Self::Workspace {
                (**self).workspace()
            }
            fn evaluate(
                &self,
                x: &[f64],
                ws: &mut Self::Workspace,
                objectives: &mut [f64],
                constraints: &mut [f64],
            ) {
                (**self).evaluate(x, ws, objectives, constraints)
            }
            fn evaluate_batch(
                &self,
                xs: &[f64],
                ws: &mut Self::Workspace,
                objectives: &mut [f64],
                constraints: &mut [f64],
            ) {
                (**self).evaluate_batch(xs, ws, objectives, constraints)
            }
        }
    )*};
}

forward_problem!(&P, std::sync::Arc<P>: Send);
