//! [`plan_many`]: several problems planned together, one generation of each at a time, the
//! generations of all side by side in one rayon pass (each planner's ask, its batch's
//! evaluation and its tell), so that the cores stay busy across problem boundaries: a small
//! problem's generation, or a planner's serial archive update, does not leave a core idle.
//! The problems may differ in everything (robot, joint count, via-point count,
//! configuration); each keeps its own seed, budget, archive and front, and each result equals
//! [`super::plan`]'s for that problem alone, bit for bit: a [`Planner`] sees only its own
//! batches and their evaluations, and an evaluator is a pure function of its input.

use std::ops::ControlFlow;

use rayon::prelude::*;

use super::{PlanConfig, Planned, Planner, Start};
use crate::error::Result;
use crate::eval::{Evaluations, Evaluator};

/// One problem of [`plan_many`]: its run's configuration and the evaluator of its problem
/// (which also gives the box and the sizes, as for [`super::plan`]).
#[derive(Debug)]
pub struct Job<E> {
    /// The run's settings (seed, budget, method, …).
    pub config: PlanConfig,
    /// The problem's evaluator.
    pub evaluator: E,
}

/// Where a [`plan_many`] stands after a generation, for its observer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ManyProgress {
    /// Generations evaluated so far (1 after the initial swarms).
    pub generation: usize,
    /// Problems planned together.
    pub problems: usize,
    /// Problems whose search is over: failed, or found over by this generation's ask (a run
    /// is found over at the ask after its last batch).
    pub finished: usize,
    /// Evaluations of all problems so far.
    pub evaluations: usize,
    /// Rows evaluated in this generation, over all problems.
    pub rows: usize,
}

/// Plans every job together: in each generation every planner whose search is not over asks
/// for its batch ([`Planner::ask`]), has it evaluated by its job's evaluator and is told the
/// evaluations, all jobs side by side on rayon's pool (a CPU evaluator's chunks join the same
/// pool). After each generation `observe` sees the progress and may
/// stop the whole batch ([`ControlFlow::Break`]): the runs not over then end with the
/// generations they ran, marked [`Planned::interrupted`], as [`super::plan_with`] ends a
/// stopped run.
///
/// Returns one result per job, in order. A job whose configuration is refused or whose
/// evaluation fails gets its error; the others go on. A job's result does not depend on the
/// other jobs: it is bit-identical to [`super::plan`] with the same configuration and
/// evaluator.
///
/// ```
/// use trajswarm::eval::CpuEvaluator;
/// use trajswarm::mopso::MopsoConfig;
/// use trajswarm::planner::{Job, PlanConfig, plan, plan_many};
/// use trajswarm::problem::zdt::{Zdt, ZdtKind};
///
/// let (zdt1, zdt2) = (Zdt::new(ZdtKind::Zdt1), Zdt::new(ZdtKind::Zdt2));
/// let config = |seed| PlanConfig {
///     swarm: MopsoConfig { population: 20, archive: 10, seed, ..MopsoConfig::default() },
///     budget: Some(800),
///     ..PlanConfig::default()
/// };
/// let mut jobs = vec![
///     Job { config: config(1), evaluator: CpuEvaluator::new(&zdt1) },
///     Job { config: config(2), evaluator: CpuEvaluator::new(&zdt2) },
/// ];
/// let planned = plan_many(&mut jobs, |_| std::ops::ControlFlow::Continue(()));
/// for (job, many) in jobs.iter_mut().zip(planned) {
///     let alone = plan(&job.config, &mut job.evaluator, |_| {})?;
///     assert_eq!(many?.result.front, alone.result.front);
/// }
/// # Ok::<(), trajswarm::Error>(())
/// ```
pub fn plan_many<E: Evaluator + Send>(
    jobs: &mut [Job<E>],
    mut observe: impl FnMut(&ManyProgress) -> ControlFlow<()>,
) -> Vec<Result<Planned>> {
    let mut runs: Vec<Result<Planner>> = jobs
        .iter()
        .map(|j| Planner::for_evaluator(&j.config, &j.evaluator, Start::Fresh(Vec::new())))
        .collect();
    let mut evals = vec![Evaluations::default(); jobs.len()];
    let mut generation = 0;
    let mut stopped = false;
    loop {
        // one generation of every run still searching, all at once: rayon runs the runs'
        // steps side by side and each CPU evaluator's chunks among them
        let steps: Vec<Result<Option<usize>>> = runs
            .par_iter_mut()
            .zip(jobs.par_iter_mut())
            .zip(evals.par_iter_mut())
            .map(|((run, job), out)| match run {
                Ok(planner) => planner.step(&mut job.evaluator, out),
                Err(_) => Ok(None),
            })
            .collect();
        let mut rows = 0;
        for (run, step) in runs.iter_mut().zip(steps) {
            match step {
                Ok(n) => rows += n.unwrap_or(0),
                Err(e) => *run = Err(e),
            }
        }
        if rows == 0 {
            break;
        }
        generation += 1;
        let progress = ManyProgress {
            generation,
            problems: jobs.len(),
            finished: runs
                .iter()
                .filter(|r| r.as_ref().map_or(true, Planner::is_done))
                .count(),
            evaluations: runs
                .iter()
                .filter_map(|r| r.as_ref().ok())
                .map(Planner::evaluations)
                .sum(),
            rows,
        };
        if observe(&progress).is_break() {
            stopped = true;
            break;
        }
    }
    runs.into_iter()
        .zip(jobs.iter())
        .map(|(run, job)| {
            let planner = run?;
            let interrupted = stopped && !planner.is_done();
            let mut planned = planner.finish(job.evaluator.backend())?;
            planned.interrupted = interrupted;
            Ok(planned)
        })
        .collect()
}
