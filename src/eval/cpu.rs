//! [`CpuEvaluator`]: any [`Problem`] evaluated over a swarm in float64, in parallel with rayon.

use rayon::prelude::*;

use super::{Dims, Evaluations, Evaluator};
use crate::error::{Error, Result};
use crate::problem::Problem;

/// Evaluates a [`Problem`] for a whole swarm in parallel over particles. Each particle is
/// evaluated independently, so the result does not depend on the thread count.
///
/// It borrows its problem (`CpuEvaluator::new(&problem)`) or owns it (by value, or shared as
/// an `Arc`, for a long-lived service or a language binding): `&P` and `Arc<P>` are problems
/// too.
///
/// ```
/// use std::sync::Arc;
/// use trajswarm::eval::{CpuEvaluator, Evaluations, Evaluator};
/// use trajswarm::problem::zdt::{Zdt, ZdtKind};
///
/// let problem = Arc::new(Zdt::new(ZdtKind::Zdt1));
/// let mut evaluator = CpuEvaluator::new(problem.clone()); // owns a share of the problem
/// let x = vec![0.5; 2 * evaluator.dims().n_vars]; // two particles
/// let mut out = Evaluations::default();
/// evaluator.evaluate(&x, &mut out)?;
/// assert_eq!((out.n, out.objectives.len()), (2, 4));
/// assert_eq!(evaluator.lower_bounds(), &[0.0; 30][..]);
/// # Ok::<(), trajswarm::Error>(())
/// ```
pub struct CpuEvaluator<P: Problem> {
    problem: P,
}

impl<P: Problem> CpuEvaluator<P> {
    /// An evaluator for `problem` (a `&P`, a `P` or an `Arc<P>`).
    pub fn new(problem: P) -> Self {
        Self { problem }
    }

    /// The problem evaluated.
    pub fn problem(&self) -> &P {
        &self.problem
    }
}

/// Most particles handed to one rayon task (amortises workspace creation).
const MAX_CHUNK: usize = 64;

/// Particles per rayon task for a swarm of `n`: about four tasks per thread so that the threads
/// finish together (a swarm of 200 in chunks of 64 leaves one of two threads idle a third of
/// the time), a multiple of 8 (the SIMD lane group of the trajectory problem), at most
/// [`MAX_CHUNK`]. A particle's result does not depend on its chunk, so neither does the output.
fn chunk_len(n: usize) -> usize {
    let tasks = 4 * rayon::current_num_threads();
    n.div_ceil(tasks).next_multiple_of(8).clamp(8, MAX_CHUNK)
}

impl<P: Problem> Evaluator for CpuEvaluator<P> {
    fn dims(&self) -> Dims {
        Dims {
            n_vars: self.problem.n_vars(),
            n_objectives: self.problem.n_objectives(),
            n_constraints: self.problem.n_constraints(),
        }
    }

    fn lower_bounds(&self) -> &[f64] {
        self.problem.lower_bounds()
    }

    fn upper_bounds(&self) -> &[f64] {
        self.problem.upper_bounds()
    }

    fn backend(&self) -> String {
        format!("cpu (f64, {} threads)", rayon::current_num_threads())
    }

    fn evaluate(&mut self, x: &[f64], out: &mut Evaluations) -> Result<()> {
        let dims = self.dims();
        if dims.n_vars == 0 || x.len() % dims.n_vars != 0 {
            return Err(Error::invalid(
                "decision vectors",
                format!(
                    "length {} is not a multiple of n_vars = {}",
                    x.len(),
                    dims.n_vars
                ),
            ));
        }
        let n = x.len() / dims.n_vars;
        out.resize(n, dims);
        let (nv, k, c) = (dims.n_vars, dims.n_objectives, dims.n_constraints);
        let problem = &self.problem;
        let run = |xs: &[f64], objs: &mut [f64], cons: &mut [f64]| {
            let mut ws = problem.workspace();
            problem.evaluate_batch(xs, &mut ws, objs, cons);
        };
        let chunk = chunk_len(n);
        let chunks = x
            .par_chunks(nv * chunk)
            .zip(out.objectives.par_chunks_mut(k * chunk));
        if c == 0 {
            chunks.for_each(|(xs, objs)| run(xs, objs, &mut []));
        } else {
            chunks
                .zip(out.constraints.par_chunks_mut(c * chunk))
                .for_each(|((xs, objs), cons)| run(xs, objs, cons));
        }
        Ok(())
    }
}
