//! [`CpuEvaluator`]: any [`Problem`] evaluated over a swarm in float64, in parallel with rayon.

use rayon::prelude::*;

use super::{Dims, Evaluations, Evaluator};
use crate::error::{Error, Result};
use crate::problem::Problem;

/// Evaluates a [`Problem`] for a whole swarm in parallel over particles. Each particle is
/// evaluated independently, so the result does not depend on the thread count.
pub struct CpuEvaluator<'p, P: Problem> {
    problem: &'p P,
}

impl<'p, P: Problem> CpuEvaluator<'p, P> {
    /// An evaluator for `problem`.
    pub fn new(problem: &'p P) -> Self {
        Self { problem }
    }
}

/// Particles handed to one rayon task (amortises workspace creation).
const CHUNK: usize = 64;

impl<P: Problem> Evaluator for CpuEvaluator<'_, P> {
    fn dims(&self) -> Dims {
        Dims {
            n_vars: self.problem.n_vars(),
            n_objectives: self.problem.n_objectives(),
            n_constraints: self.problem.n_constraints(),
        }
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
        let problem = self.problem;
        let run = |xs: &[f64], objs: &mut [f64], cons: &mut [f64]| {
            let mut ws = problem.workspace();
            problem.evaluate_batch(xs, &mut ws, objs, cons);
        };
        let chunks = x
            .par_chunks(nv * CHUNK)
            .zip(out.objectives.par_chunks_mut(k * CHUNK));
        if c == 0 {
            chunks.for_each(|(xs, objs)| run(xs, objs, &mut []));
        } else {
            chunks
                .zip(out.constraints.par_chunks_mut(c * CHUNK))
                .for_each(|((xs, objs), cons)| run(xs, objs, cons));
        }
        Ok(())
    }
}
