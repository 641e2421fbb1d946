//! [`Mopso`]: the particle swarm, its personal bests and the main loop.

use super::archive::Archive;
use super::config::{MopsoConfig, Variant};
use super::leader::Leaders;
use super::mutation::mutate;
use super::rng::SwarmRng;
use super::schedules::{inertia, learning_factor, mutation_rate};
use crate::error::{Error, Result};
use crate::eval::{CpuEvaluator, Evaluations, Evaluator};
use crate::indicators::hypervolume;
use crate::pareto::{constrained_dominates, violation};
use crate::problem::Problem;

/// One solution of the reported front.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Decision vector (length `n_vars`).
    pub x: Vec<f64>,
    /// Objective values (length `k`).
    pub objectives: Vec<f64>,
    /// Constraint values (`g <= 0` satisfied).
    pub constraints: Vec<f64>,
    /// Total violation `Σ max(0, g)` (0 = feasible).
    pub violation: f64,
}

impl Solution {
    /// All constraints satisfied.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

/// Convergence record of one iteration (iteration 0 = the initial swarm).
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryRecord {
    /// Iteration `k` (0 = initial swarm).
    pub iteration: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Archive members.
    pub archive_size: usize,
    /// Feasible particles in the swarm at this iteration.
    pub swarm_feasible: usize,
    /// Whether the archive holds feasible solutions.
    pub archive_feasible: bool,
    /// Hypervolume of the archive's feasible members against the run's fixed reference point
    /// ([`RunResult::hv_reference`]); `None` for more than 3 objectives.
    pub hypervolume: Option<f64>,
    /// Smallest value of each objective over the archive.
    pub best: Vec<f64>,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The archive at the end, sorted by the first objective. Only feasible solutions when any
    /// feasible one was found; otherwise the least-violating ones.
    pub front: Vec<Solution>,
    /// One record per iteration, `iterations + 1` in all.
    pub history: Vec<HistoryRecord>,
    /// Evaluations made: `population · (iterations + 1)`.
    pub evaluations: usize,
    /// Reference point of the hypervolume history.
    pub hv_reference: Vec<f64>,
    /// The evaluator's backend description.
    pub backend: String,
}

/// The multi-objective particle swarm optimiser (improved or traditional, see
/// [`crate::mopso`]).
#[derive(Clone, Debug)]
pub struct Mopso {
    config: MopsoConfig,
}

impl Mopso {
    /// An optimiser with a validated configuration.
    pub fn new(config: MopsoConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The configuration.
    pub fn config(&self) -> &MopsoConfig {
        &self.config
    }

    /// Runs on `problem` with the CPU evaluator.
    pub fn run_problem<P: Problem>(&self, problem: &P) -> Result<RunResult> {
        let mut evaluator = CpuEvaluator::new(problem);
        self.run(
            &mut evaluator,
            problem.lower_bounds(),
            problem.upper_bounds(),
            |_| {},
        )
    }

    /// Runs over the box `[lower, upper]` (length `n_vars` each), evaluating the whole swarm with
    /// one `evaluator` call per iteration (plus one for the initial swarm). `on_iteration` sees
    /// each history record as it is made (for progress display).
    pub fn run<E: Evaluator + ?Sized>(
        &self,
        evaluator: &mut E,
        lower: &[f64],
        upper: &[f64],
        mut on_iteration: impl FnMut(&HistoryRecord),
    ) -> Result<RunResult> {
        let cfg = &self.config;
        let dims = evaluator.dims();
        let (nv, k, nc) = (dims.n_vars, dims.n_objectives, dims.n_constraints);
        check_bounds(lower, upper, nv)?;
        if k == 0 {
            return Err(Error::invalid("problem", "has no objectives"));
        }
        if (cfg.grid_divisions as u64).checked_pow(k as u32).is_none() {
            return Err(Error::invalid(
                "grid_divisions",
                format!(
                    "{}^{k} grid cells do not fit in 64 bits",
                    cfg.grid_divisions
                ),
            ));
        }
        if let Some(r) = &cfg.hv_reference {
            if r.len() != k {
                return Err(Error::invalid(
                    "hv_reference",
                    format!("has {} values for {k} objectives", r.len()),
                ));
            }
        }
        let n = cfg.population;
        let m = cfg.iterations;
        let mut rng = SwarmRng::new(cfg.seed);
        let truncation = cfg.truncation();
        let vmax: Vec<f64> = lower
            .iter()
            .zip(upper)
            .map(|(l, u)| cfg.velocity_clamp * (u - l))
            .collect();

        // initial swarm: uniform positions (draws: particle by particle, dimension by dimension)
        let mut x = vec![0.0; n * nv];
        for xi in x.chunks_exact_mut(nv) {
            for (d, xd) in xi.iter_mut().enumerate() {
                *xd = rng.uniform(lower[d], upper[d]);
            }
        }
        let mut vel = vec![0.0; n * nv];
        let mut evals = Evaluations::default();
        let mut viol = vec![0.0; n];
        evaluate(evaluator, &x, &mut evals, &mut viol, n, k, nc)?;
        let mut pbest_x = x.clone();
        let mut pbest_f = evals.objectives.clone();
        let mut pbest_v = viol.clone();

        let mut archive = Archive::new(nv, k, nc, cfg.archive);
        archive.update(
            &x,
            &evals.objectives,
            &evals.constraints,
            &viol,
            truncation,
            &mut rng,
        );
        if archive.is_empty() {
            return Err(Error::invalid(
                "problem",
                "no particle of the initial swarm has finite objectives and constraints",
            ));
        }
        let hv_reference = match &cfg.hv_reference {
            Some(r) => r.clone(),
            None => swarm_maximum(&evals.objectives, k),
        };
        let mut history = Vec::with_capacity(m + 1);
        let mut feasible_f = Vec::new();
        let record =
            |iteration: usize, archive: &Archive, viol: &[f64], feasible_f: &mut Vec<f64>| {
                history_record(iteration, n, archive, viol, &hv_reference, feasible_f)
            };
        let r0 = record(0, &archive, &viol, &mut feasible_f);
        on_iteration(&r0);
        history.push(r0);

        let mut leaders = Leaders::default();
        for it in 1..=m {
            let (w, c1, c2, pm) = match cfg.algorithm {
                Variant::Improved => (
                    inertia(it, m, cfg.w_max, cfg.w_min),
                    learning_factor(it, m, cfg.c1_start, cfg.c1_end),
                    learning_factor(it, m, cfg.c2_start, cfg.c2_end),
                    mutation_rate(it, m, cfg.h),
                ),
                Variant::Traditional => (cfg.w, cfg.c1, cfg.c2, 0.0),
            };
            if cfg.algorithm == Variant::Improved {
                leaders.prepare(
                    archive.all_objectives(),
                    k,
                    cfg.grid_divisions,
                    cfg.alpha,
                    cfg.beta,
                );
            }
            // draws per particle, in order: leader, (r1, r2) per dimension, mutation
            for i in 0..n {
                let leader = match cfg.algorithm {
                    Variant::Improved => leaders.pick(&mut rng),
                    Variant::Traditional => rng.index(archive.len()),
                };
                let g = archive.position(leader);
                let xi = &mut x[i * nv..(i + 1) * nv];
                let vi = &mut vel[i * nv..(i + 1) * nv];
                let pi = &pbest_x[i * nv..(i + 1) * nv];
                for d in 0..nv {
                    let (r1, r2) = (rng.unit(), rng.unit());
                    // eq. 49, with |v| <= vmax
                    let v = w * vi[d] + c1 * r1 * (pi[d] - xi[d]) + c2 * r2 * (g[d] - xi[d]);
                    let mut v = v.clamp(-vmax[d], vmax[d]);
                    // eq. 50, then the box: clamp the position and stop that velocity component
                    let mut xd = xi[d] + v;
                    if xd < lower[d] || xd > upper[d] {
                        xd = xd.clamp(lower[d], upper[d]);
                        v = 0.0;
                    }
                    xi[d] = xd;
                    vi[d] = v;
                }
                if pm > 0.0 {
                    mutate(xi, lower, upper, pm, &mut rng);
                }
            }
            evaluate(evaluator, &x, &mut evals, &mut viol, n, k, nc)?;
            // personal bests: replace when dominated by the new position, keep when it
            // dominates, else a fair coin (one draw only in that case)
            for i in 0..n {
                let fi = &evals.objectives[i * k..(i + 1) * k];
                let pf = &mut pbest_f[i * k..(i + 1) * k];
                let replace = if constrained_dominates(fi, viol[i], pf, pbest_v[i]) {
                    true
                } else if constrained_dominates(pf, pbest_v[i], fi, viol[i])
                    || viol[i] == f64::INFINITY
                {
                    false
                } else {
                    rng.unit() < 0.5
                };
                if replace {
                    pf.copy_from_slice(fi);
                    pbest_v[i] = viol[i];
                    pbest_x[i * nv..(i + 1) * nv].copy_from_slice(&x[i * nv..(i + 1) * nv]);
                }
            }
            archive.update(
                &x,
                &evals.objectives,
                &evals.constraints,
                &viol,
                truncation,
                &mut rng,
            );
            let r = record(it, &archive, &viol, &mut feasible_f);
            on_iteration(&r);
            history.push(r);
        }

        let mut front: Vec<Solution> = (0..archive.len())
            .map(|i| Solution {
                x: archive.position(i).to_vec(),
                objectives: archive.objectives(i).to_vec(),
                constraints: archive.constraints(i).to_vec(),
                violation: archive.violation(i),
            })
            .collect();
        front.sort_by(|a, b| {
            a.objectives
                .iter()
                .zip(&b.objectives)
                .map(|(p, q)| p.total_cmp(q))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        Ok(RunResult {
            front,
            history,
            evaluations: n * (m + 1),
            hv_reference,
            backend: evaluator.backend(),
        })
    }
}

fn check_bounds(lower: &[f64], upper: &[f64], nv: usize) -> Result<()> {
    if nv == 0 {
        return Err(Error::invalid("problem", "has no decision variables"));
    }
    for (name, b) in [("lower bounds", lower), ("upper bounds", upper)] {
        if b.len() != nv {
            return Err(Error::invalid(
                name,
                format!("{} values for {nv} variables", b.len()),
            ));
        }
    }
    for d in 0..nv {
        if !(lower[d].is_finite() && upper[d].is_finite() && lower[d] <= upper[d]) {
            return Err(Error::invalid(
                format!("bounds[{d}]"),
                format!(
                    "[{}, {}] is not a finite, non-inverted interval",
                    lower[d], upper[d]
                ),
            ));
        }
    }
    Ok(())
}

/// One evaluator call for the whole swarm, then each particle's total violation (infinite for
/// a non-finite objective, so such a particle never leads or enters the archive).
fn evaluate<E: Evaluator + ?Sized>(
    evaluator: &mut E,
    x: &[f64],
    evals: &mut Evaluations,
    viol: &mut [f64],
    n: usize,
    k: usize,
    nc: usize,
) -> Result<()> {
    evaluator.evaluate(x, evals)?;
    if evals.n != n || evals.objectives.len() != n * k || evals.constraints.len() != n * nc {
        return Err(Error::invalid(
            "evaluator",
            format!(
                "returned {} particles ({} objectives, {} constraints) for {n}",
                evals.n,
                evals.objectives.len(),
                evals.constraints.len()
            ),
        ));
    }
    for (i, v) in viol.iter_mut().enumerate() {
        let finite = evals.objectives[i * k..(i + 1) * k]
            .iter()
            .all(|f| f.is_finite());
        *v = if finite {
            violation(&evals.constraints[i * nc..(i + 1) * nc])
        } else {
            f64::INFINITY
        };
    }
    Ok(())
}

/// Componentwise maximum of the finite objective values of a swarm (the default hypervolume
/// reference point).
fn swarm_maximum(objectives: &[f64], k: usize) -> Vec<f64> {
    let mut r = vec![f64::NEG_INFINITY; k];
    for f in objectives.chunks_exact(k) {
        if f.iter().all(|v| v.is_finite()) {
            for (ri, fi) in r.iter_mut().zip(f) {
                *ri = ri.max(*fi);
            }
        }
    }
    r.iter_mut()
        .filter(|v| !v.is_finite())
        .for_each(|v| *v = 0.0);
    r
}

fn history_record(
    iteration: usize,
    n: usize,
    archive: &Archive,
    viol: &[f64],
    hv_reference: &[f64],
    feasible_f: &mut Vec<f64>,
) -> HistoryRecord {
    let k = hv_reference.len();
    feasible_f.clear();
    let mut best = vec![f64::INFINITY; k];
    for i in 0..archive.len() {
        let f = archive.objectives(i);
        for (b, fi) in best.iter_mut().zip(f) {
            *b = b.min(*fi);
        }
        if archive.violation(i) == 0.0 {
            feasible_f.extend_from_slice(f);
        }
    }
    HistoryRecord {
        iteration,
        evaluations: n * (iteration + 1),
        archive_size: archive.len(),
        swarm_feasible: viol.iter().filter(|&&v| v == 0.0).count(),
        archive_feasible: !feasible_f.is_empty(),
        hypervolume: if k <= 3 {
            hypervolume(feasible_f, hv_reference).ok()
        } else {
            None
        },
        best,
    }
}
