//! [`SwarmSnapshot`]: a [`SwarmState`] as plain data, for checkpoints. It holds every value
//! that carries from one iteration to the next — the box, positions, velocities, personal
//! bests, the last evaluations, the archive's members, the random stream, the counters, the
//! reference point and the history — with every `f64` as its bit pattern, so that a restored
//! run continues bit for bit. The work space that each iteration rebuilds (leader grid and
//! wheel, the archive's buffers) is not saved; the velocity limit and the truncation rule come
//! from the configuration.

use serde::{Deserialize, Serialize};

use super::{HistoryRecord, Mopso, SwarmState};
use crate::error::{Error, Result};
use crate::eval::{Dims, Evaluations};
use crate::f64_bits;
use crate::mopso::archive::Archive;
use crate::mopso::leader::Leaders;
use crate::mopso::rng::SwarmRng;

/// A swarm's state between two iterations, as plain data ([`SwarmState::snapshot`],
/// [`Mopso::restore`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwarmSnapshot {
    #[serde(with = "f64_bits::vec")]
    lower: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    upper: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    x: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    vel: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    pbest_x: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    pbest_f: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    pbest_v: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    objectives: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    constraints: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    viol: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    archive_x: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    archive_f: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    archive_g: Vec<f64>,
    #[serde(with = "f64_bits::vec")]
    archive_v: Vec<f64>,
    rng: SwarmRng,
    iteration: usize,
    evaluations: usize,
    #[serde(with = "f64_bits::vec")]
    hv_reference: Vec<f64>,
    history: Vec<HistoryRecord>,
}

impl SwarmState {
    /// The state as plain data (for a checkpoint; [`Mopso::restore`] turns it back).
    pub fn snapshot(&self) -> SwarmSnapshot {
        let [ax, af, ag, av] = self.archive.rows();
        SwarmSnapshot {
            lower: self.lower.clone(),
            upper: self.upper.clone(),
            x: self.x.clone(),
            vel: self.vel.clone(),
            pbest_x: self.pbest_x.clone(),
            pbest_f: self.pbest_f.clone(),
            pbest_v: self.pbest_v.clone(),
            objectives: self.evals.objectives.clone(),
            constraints: self.evals.constraints.clone(),
            viol: self.viol.clone(),
            archive_x: ax.to_vec(),
            archive_f: af.to_vec(),
            archive_g: ag.to_vec(),
            archive_v: av.to_vec(),
            rng: self.rng.clone(),
            iteration: self.iteration,
            evaluations: self.evaluations,
            hv_reference: self.hv_reference.clone(),
            history: self.history.clone(),
        }
    }
}

/// The error of a snapshot that does not fit the run it should continue.
fn mismatch(what: impl std::fmt::Display) -> Error {
    Error::invalid("checkpoint", format!("does not fit this run: {what}"))
}

impl Mopso {
    /// The state saved in `snap` ([`SwarmState::snapshot`]), for a run of this configuration
    /// over the box `[lower, upper]` with an evaluator of `dims`. Every size is checked against
    /// them (the error says which does not fit), so that a snapshot of another run is refused
    /// instead of mixed in.
    pub fn restore(
        &self,
        snap: SwarmSnapshot,
        dims: Dims,
        lower: &[f64],
        upper: &[f64],
    ) -> Result<SwarmState> {
        let cfg = &self.config;
        let (n, nv, k, nc) = (
            cfg.population,
            dims.n_vars,
            dims.n_objectives,
            dims.n_constraints,
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        if bits(&snap.lower) != bits(lower) || bits(&snap.upper) != bits(upper) {
            return Err(mismatch("the box of the decision variables differs"));
        }
        for (name, len, want) in [
            ("positions", snap.x.len(), n * nv),
            ("velocities", snap.vel.len(), n * nv),
            ("personal bests", snap.pbest_x.len(), n * nv),
            ("personal best objectives", snap.pbest_f.len(), n * k),
            ("personal best violations", snap.pbest_v.len(), n),
            ("objectives", snap.objectives.len(), n * k),
            ("constraints", snap.constraints.len(), n * nc),
            ("violations", snap.viol.len(), n),
            ("hypervolume reference", snap.hv_reference.len(), k),
        ] {
            if len != want {
                return Err(mismatch(format!(
                    "{len} {name} where population {n}, {nv} variables, {k} objectives and \
                     {nc} constraints need {want}"
                )));
            }
        }
        if snap.history.len() != snap.iteration + 1 {
            return Err(mismatch(format!(
                "{} history records for iteration {}",
                snap.history.len(),
                snap.iteration
            )));
        }
        if snap.history.iter().any(|r| r.best.len() != k) {
            return Err(mismatch(
                "a history record without one best value per objective",
            ));
        }
        let mut archive = Archive::new(nv, k, nc, cfg.archive_capacity());
        archive
            .set_rows([
                snap.archive_x,
                snap.archive_f,
                snap.archive_g,
                snap.archive_v,
            ])
            .map_err(mismatch)?;
        if archive.is_empty() {
            return Err(mismatch("the archive is empty"));
        }
        Ok(SwarmState {
            vmax: lower
                .iter()
                .zip(upper)
                .map(|(l, u)| cfg.velocity_clamp * (u - l))
                .collect(),
            lower: snap.lower,
            upper: snap.upper,
            x: snap.x,
            vel: snap.vel,
            pbest_x: snap.pbest_x,
            pbest_f: snap.pbest_f,
            pbest_v: snap.pbest_v,
            evals: Evaluations {
                n,
                objectives: snap.objectives,
                constraints: snap.constraints,
            },
            viol: snap.viol,
            archive,
            truncation: cfg.truncation(),
            rng: snap.rng,
            leaders: Leaders::default(),
            iteration: snap.iteration,
            evaluations: snap.evaluations,
            hv_reference: snap.hv_reference,
            history: snap.history,
            feasible_f: Vec::new(),
            moved: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{CpuEvaluator, Evaluator};
    use crate::mopso::MopsoConfig;
    use crate::problem::Problem;
    use crate::problem::zdt::{Zdt, ZdtKind};

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// A state saved after iteration 4, written to JSON, read back and restored, runs the other
    /// iterations to the same archive, history and evaluations as the run that never stopped,
    /// for both archives (the paper's grid deletion, and the large one with crowding).
    #[test]
    fn a_restored_state_continues_bit_for_bit() {
        let p = Zdt::new(ZdtKind::Zdt3);
        for archive_cap in [None, Some(40)] {
            let mopso = Mopso::new(MopsoConfig {
                population: 30,
                iterations: 10,
                archive: 15,
                archive_cap,
                ..MopsoConfig::default()
            })
            .unwrap();
            let mut e = CpuEvaluator::new(&p);
            let (lo, hi) = (p.lower_bounds(), p.upper_bounds());
            let whole = mopso.run(&mut e, |_| {}).unwrap();
            let mut state = mopso.init(&mut e).unwrap();
            for _ in 0..4 {
                mopso.step(&mut state, &mut e).unwrap();
            }
            let text = serde_json::to_string(&state.snapshot()).unwrap();
            drop(state);
            let snap: SwarmSnapshot = serde_json::from_str(&text).unwrap();
            let mut state = mopso.restore(snap, e.dims(), lo, hi).unwrap();
            for _ in 4..10 {
                mopso.step(&mut state, &mut e).unwrap();
            }
            let resumed = mopso.finish(state, e.backend());
            assert_eq!(resumed.evaluations, whole.evaluations);
            assert_eq!(resumed.history, whole.history);
            assert_eq!(resumed.archive.len(), whole.archive.len());
            for (a, b) in resumed.archive.iter().zip(&whole.archive) {
                assert_eq!(bits(&a.x), bits(&b.x));
                assert_eq!(bits(&a.objectives), bits(&b.objectives));
            }
        }
    }

    /// A snapshot of another run (another population or box) is refused with the reason.
    #[test]
    fn a_snapshot_of_another_run_is_refused() {
        let p = Zdt::new(ZdtKind::Zdt1);
        let config = MopsoConfig {
            population: 10,
            iterations: 3,
            ..MopsoConfig::default()
        };
        let mopso = Mopso::new(config.clone()).unwrap();
        let mut e = CpuEvaluator::new(&p);
        let (lo, hi) = (p.lower_bounds(), p.upper_bounds());
        let snap = mopso.init(&mut e).unwrap().snapshot();
        let bigger = Mopso::new(MopsoConfig {
            population: 11,
            ..config
        })
        .unwrap();
        let err = bigger.restore(snap.clone(), e.dims(), lo, hi).unwrap_err();
        assert!(err.to_string().contains("positions"), "{err}");
        let mut other_hi = hi.to_vec();
        other_hi[0] = 2.0;
        let err = mopso.restore(snap, e.dims(), lo, &other_hi).unwrap_err();
        assert!(err.to_string().contains("box"), "{err}");
    }
}
