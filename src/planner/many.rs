//! [`plan_many`]: several problems planned together, one generation of each at a time, their
//! batches evaluated in one pass ([`crate::eval::evaluate_each`]). The problems may differ in
//! everything (robot, joint count, via-point count, configuration); each keeps its own seed,
//! budget, archive and front, and each result equals [`super::plan`]'s for that problem alone,
//! bit for bit: a [`Planner`] sees only its own batches and their evaluations.

use std::ops::ControlFlow;

use super::{PlanConfig, Planned, Planner, Start};
use crate::error::Result;
use crate::eval::{Evaluations, Evaluator, evaluate_each};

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

/// Plans every job together: each generation gathers one batch of every planner whose search
/// is not over ([`Planner::ask`]), evaluates them all in one [`evaluate_each`] pass, and tells
/// each planner its own evaluations. After each generation `observe` sees the progress and may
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
        // one ask of every planner still searching; a refused ask fails its job
        let mut asked = Vec::new();
        let mut failed = Vec::new();
        for (i, run) in runs.iter_mut().enumerate() {
            if let Ok(planner) = run {
                match planner.ask() {
                    Ok(Some(batch)) => asked.push((i, batch.id, batch.x)),
                    Ok(None) => {}
                    Err(e) => failed.push((i, e)),
                }
            }
        }
        let told: Vec<(usize, u64)> = asked.iter().map(|&(i, id, _)| (i, id)).collect();
        let rows: usize = asked
            .iter()
            .map(|&(i, _, x)| x.len() / jobs[i].evaluator.dims().n_vars)
            .sum();
        // the batches in job order, each with its evaluator and its evaluations
        let mut is_asked = vec![false; jobs.len()];
        told.iter().for_each(|&(i, _)| is_asked[i] = true);
        let mut xs = asked.into_iter().map(|(_, _, x)| x);
        let work = jobs
            .iter_mut()
            .zip(evals.iter_mut())
            .zip(is_asked)
            .filter(|&(_, asked)| asked)
            .map(|((job, out), _)| (&mut job.evaluator, xs.next().expect("a batch"), out))
            .collect();
        let results = evaluate_each(work);
        for (i, e) in failed {
            runs[i] = Err(e);
        }
        for (&(i, id), result) in told.iter().zip(results) {
            let told = result.and_then(|()| match &mut runs[i] {
                Ok(planner) => planner.tell(id, &evals[i]),
                Err(_) => unreachable!("only a planner was asked"),
            });
            if let Err(e) = told {
                runs[i] = Err(e);
            }
        }
        if told.is_empty() {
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
