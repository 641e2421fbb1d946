//! Global-leader selection of the improved MOPSO (paper eq. 51-52, 54): a grid cell by
//! roulette with `P_i ∝ exp(-β N_i)` over the occupied cells, then a uniform member of it.
//!
//! The archive is constraint-non-dominated, so leaders respect constraint-domination: while a
//! feasible solution is known, every leader is feasible.

use super::grid::Grid;
use super::rng::SwarmRng;
use super::roulette::Roulette;

/// The grid and roulette wheel over the archive, prepared once per iteration.
#[derive(Clone, Debug, Default)]
pub struct Leaders {
    grid: Grid,
    wheel: Roulette,
}

impl Leaders {
    /// Builds the adaptive grid (eq. 51) over the archive's objectives (`len × k`) and the
    /// eq. 52 wheel.
    pub fn prepare(
        &mut self,
        archive_objectives: &[f64],
        k: usize,
        divisions: usize,
        alpha: f64,
        beta: f64,
    ) {
        self.grid.build(archive_objectives, k, divisions, alpha);
        self.wheel.set_leader_weights(self.grid.counts(), beta);
    }

    /// Index of an archive member: a cell by eq. 52/54 (one `unit` draw), then a uniform member
    /// of it (one `index` draw). The archive must not be empty.
    pub fn pick(&self, rng: &mut SwarmRng) -> usize {
        let cell = self
            .wheel
            .pick(rng.unit())
            .expect("the archive is not empty");
        let members = self.grid.members(cell);
        members[rng.index(members.len())]
    }
}
