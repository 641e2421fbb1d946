//! Batch evaluation: the seam between the optimiser and the backends.
//!
//! The optimiser hands an [`Evaluator`] the decision vectors of a whole swarm, contiguous
//! (`n_particles × n_vars`, row-major), and gets back per particle the objective vector and the
//! constraint values in an [`Evaluations`]. Nothing in the optimiser knows which backend ran.

mod backend;
mod capped;
mod cpu;
#[cfg(feature = "gpu")]
pub mod gpu;

pub use backend::{BackendKind, Selected, select_backend};
#[cfg(all(feature = "gpu", unix))]
pub use backend::{ProbeRuntimeDir, quiet_adapter_probe};
pub use capped::{Capped, ObjectiveCaps};
pub use cpu::CpuEvaluator;

use crate::error::Result;

/// Sizes of a problem as an evaluator sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    /// Decision variables per particle.
    pub n_vars: usize,
    /// Objectives per particle (all minimised).
    pub n_objectives: usize,
    /// Constraint values per particle (`g <= 0` is satisfied).
    pub n_constraints: usize,
}

/// The results of evaluating a swarm: row-major, one row per particle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Evaluations {
    /// Number of particles evaluated.
    pub n: usize,
    /// `n × n_objectives` objective values.
    pub objectives: Vec<f64>,
    /// `n × n_constraints` constraint values (`g <= 0` is satisfied).
    pub constraints: Vec<f64>,
}

impl Evaluations {
    /// Resizes the buffers for `n` particles of the given dims (reusing their allocation).
    pub fn resize(&mut self, n: usize, dims: Dims) {
        self.n = n;
        self.objectives.resize(n * dims.n_objectives, 0.0);
        self.constraints.resize(n * dims.n_constraints, 0.0);
    }
}

/// Evaluates a whole swarm at a time.
///
/// The optimisers take their box and sizes from the evaluator, so that anything answering
/// these five methods can be planned with: the CPU and GPU backends, an objective cap
/// ([`Capped`]) over either, or a caller's own (another process, a cluster, a cache):
///
/// ```
/// use trajswarm::eval::{CpuEvaluator, Dims, Evaluations, Evaluator};
/// use trajswarm::problem::zdt::{Zdt, ZdtKind};
///
/// /// Counts the rows it is asked for and lets the CPU backend answer.
/// struct Counting<E> {
///     inner: E,
///     rows: usize,
/// }
///
/// impl<E: Evaluator> Evaluator for Counting<E> {
///     fn dims(&self) -> Dims {
///         self.inner.dims()
///     }
///     fn lower_bounds(&self) -> &[f64] {
///         self.inner.lower_bounds()
///     }
///     fn upper_bounds(&self) -> &[f64] {
///         self.inner.upper_bounds()
///     }
///     fn backend(&self) -> String {
///         format!("counting, {}", self.inner.backend())
///     }
///     fn evaluate(&mut self, x: &[f64], out: &mut Evaluations) -> trajswarm::Result<()> {
///         self.rows += x.len() / self.dims().n_vars;
///         self.inner.evaluate(x, out)
///     }
/// }
///
/// // the evaluator owns its problem (by value here; `&P` and `Arc<P>` work too)
/// let mut e = Counting { inner: CpuEvaluator::new(Zdt::new(ZdtKind::Zdt1)), rows: 0 };
/// assert_eq!(e.dims().n_vars, 30);
/// assert_eq!((e.lower_bounds()[0], e.upper_bounds()[0]), (0.0, 1.0));
/// // two rows of ZDT1: x = 0 gives f = (0, 1); x1 = 1, the rest 0 gives f = (1, 0)
/// let mut x = vec![0.0; 60];
/// x[30] = 1.0;
/// let mut out = Evaluations::default();
/// e.evaluate(&x, &mut out)?;
/// assert_eq!(out.objectives, [0.0, 1.0, 1.0, 0.0]);
/// assert_eq!(e.rows, 2);
/// # Ok::<(), trajswarm::Error>(())
/// ```
pub trait Evaluator {
    /// Sizes of the problem being evaluated.
    fn dims(&self) -> Dims;
    /// Lower bound of each decision variable (length `n_vars`; for the trajectory problem the
    /// shortest time interval \[s\]). The optimisers search the box these bounds span.
    fn lower_bounds(&self) -> &[f64];
    /// Upper bound of each decision variable (length `n_vars`), see
    /// [`Evaluator::lower_bounds`].
    fn upper_bounds(&self) -> &[f64];
    /// Human-readable backend description, e.g. `"cpu (2 threads, f64)"` or the GPU adapter name.
    fn backend(&self) -> String;
    /// Evaluates `x` (`n × n_vars`, row-major; `n = x.len() / n_vars`) into `out`, which is
    /// resized as needed. Deterministic: the same `x` gives the same `out`.
    fn evaluate(&mut self, x: &[f64], out: &mut Evaluations) -> Result<()>;
}

/// Implements [`Evaluator`] for a pointer to an evaluator by forwarding every method.
macro_rules! forward_evaluator {
    ($($pointer:ty),*) => {$(
        impl<E: Evaluator + ?Sized> Evaluator for $pointer {
            fn dims(&self) -> Dims {
                (**self).dims()
            }
            fn lower_bounds(&self) -> &[f64] {
                (**self).lower_bounds()
            }
            fn upper_bounds(&self) -> &[f64] {
                (**self).upper_bounds()
            }
            fn backend(&self) -> String {
                (**self).backend()
            }
            fn evaluate(&mut self, x: &[f64], out: &mut Evaluations) -> Result<()> {
                (**self).evaluate(x, out)
            }
        }
    )*};
}

forward_evaluator!(&mut E, Box<E>);
