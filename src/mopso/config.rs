//! [`MopsoConfig`]: every parameter of a run, validated, with the paper's Section 4 values as
//! defaults where the paper gives them and documented choices where it does not.
//!
//! The same keys are read from a scenario's `[optimizer]` TOML table by serde
//! (`crate::scenario`, after the planner's keys are taken out); unknown keys are an error
//! (`deny_unknown_fields`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::archive::Truncation;
use crate::error::{Error, Result};
use crate::maxima::{MAX_ARCHIVE, MAX_ITERATIONS, MAX_POPULATION, check_max};

/// Which MOPSO runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The paper's improved MOPSO: adaptive-grid roulette leader selection (eq. 51-52, 54) and
    /// archive deletion (eq. 53-54), adaptive mutation (eq. 55-57), inertia weight (eq. 58) and
    /// learning factors (eq. 59) scheduled over the iterations.
    #[default]
    Improved,
    /// Traditional MOPSO: uniformly random leader and random deletion, constant `w`, `c1`,
    /// `c2`, no mutation.
    Traditional,
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variant::Improved => "improved",
            Variant::Traditional => "traditional",
        })
    }
}

impl FromStr for Variant {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "improved" => Ok(Variant::Improved),
            "traditional" => Ok(Variant::Traditional),
            _ => Err(Error::invalid(
                "algorithm",
                format!("{s:?} (expected \"improved\" or \"traditional\")"),
            )),
        }
    }
}

/// Parameters of a MOPSO run. `Default` gives the paper's Section 4 setting.
///
/// | key | default | source |
/// |---|---|---|
/// | `algorithm` | `"improved"` | |
/// | `population` | 200 | paper Section 4 |
/// | `iterations` | 200 (`M`) | paper Section 4 |
/// | `archive` | 100 | paper Section 4 ("size of the Pareto optimal solution set") |
/// | `grid_divisions` | 5 (`n_d`) | paper Section 4 |
/// | `beta` | 2 (`β`, eq. 52) | paper Section 4 |
/// | `sigma` | 2 (`σ`, eq. 53) | paper Section 4 |
/// | `alpha` | 0.1 (`α`, eq. 51) | not given; Coello et al. 2004's grid inflation rate |
/// | `h` | 0.3 (eq. 55) | not given; tuned (below) |
/// | `w_max`, `w_min` | 0.7, 0.2 (eq. 58) | not given; tuned (below) |
/// | `c1_start`, `c1_end` | 2.5, 0.5 (eq. 59) | not given; Ratnaweera et al. 2004 (TVAC) |
/// | `c2_start`, `c2_end` | 0.5, 2.5 (eq. 59) | not given; Ratnaweera et al. 2004 (TVAC) |
/// | `w`, `c1`, `c2` | 0.7298, 1.49618, 1.49618 (traditional) | Clerc & Kennedy 2002 constriction values (standard PSO) |
/// | `velocity_clamp` | 0.25 | not given; `|v_d| <= 0.25 (x_max,d - x_min,d)`, tuned (below) |
///
/// Tuning (numbers in BENCHMARKS.md): with Coello et al.'s `h = 0.1` (`pm = (1-t)^10`), a clamp
/// of 0.5 and Shi & Eberhart's `w` 0.9 → 0.4 the improved MOPSO stalled on ZDT4's local fronts
/// (median IGD ≈ 30 at 25,000 evaluations, worse than the traditional variant's 5.7);
/// `h = 0.3` (mutation lasting about twice as long) and a clamp of 0.25 brought it to ≈ 10, and
/// `w` 0.7 → 0.2 to ≈ 3, with ZDT1-3, ZDT6, DTLZ2 and the paper scenario unchanged within the
/// seed spread. The traditional variant with Coello et al. 2004's `w = 0.4`, `c = 1` collapsed
/// to a point on every problem (IGD 0.5-1.9); the constriction values make it a fair baseline.
///
/// References: C. A. Coello Coello, G. T. Pulido, M. S. Lechuga, "Handling multiple objectives
/// with particle swarm optimization", *IEEE Trans. Evol. Comput.* 8 (2004) 256–279,
/// doi:10.1109/TEVC.2004.826067. A. Ratnaweera, S. K. Halgamuge, H. C. Watson,
/// "Self-organizing hierarchical particle swarm optimizer with time-varying acceleration
/// coefficients", *IEEE Trans. Evol. Comput.* 8 (2004) 240–255, doi:10.1109/TEVC.2004.826071.
/// Y. Shi, R. Eberhart, "A modified particle swarm optimizer", IEEE ICEC 1998,
/// doi:10.1109/ICEC.1998.699146 (the 0.9 → 0.4 schedule tried first). M. Clerc, J. Kennedy, "The particle swarm — explosion,
/// stability, and convergence in a multidimensional complex space", *IEEE Trans. Evol. Comput.*
/// 6 (2002) 58–73, doi:10.1109/4235.985692.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct MopsoConfig {
    /// Improved or traditional MOPSO.
    pub algorithm: Variant,
    /// Number of particles.
    pub population: usize,
    /// Number of iterations `M` after the initial swarm (evaluations: `population · (M + 1)`).
    pub iterations: usize,
    /// Size of the reported Pareto set. Without `archive_cap` it is also the archive's cap (the
    /// paper's setting), enforced by eq. 53-54 (improved) or random deletion (traditional).
    pub archive: usize,
    /// A large archive: keep up to this many mutually non-dominated solutions, thinned by
    /// crowding past the cap ([`Truncation::Crowding`]); `None` for the paper's archive of
    /// `archive` members. The front is then chosen from it by hypervolume contribution
    /// ([`crate::planner`]).
    pub archive_cap: Option<usize>,
    /// Grid divisions per objective `n_d` (eq. 51).
    pub grid_divisions: usize,
    /// Grid expansion ratio `α` (eq. 51).
    pub alpha: f64,
    /// Leader selection pressure `β` (eq. 52).
    pub beta: f64,
    /// Deletion selection pressure `σ` (eq. 53).
    pub sigma: f64,
    /// Mutation exponent `h` (eq. 55): `pm_k = (1 - (k-1)/(M-1))^(1/h)`.
    pub h: f64,
    /// Initial inertia weight `w_max` (eq. 58).
    pub w_max: f64,
    /// Final inertia weight `w_min` (eq. 58).
    pub w_min: f64,
    /// Initial individual learning factor `c1s` (eq. 59).
    pub c1_start: f64,
    /// Final individual learning factor `c1e` (eq. 59).
    pub c1_end: f64,
    /// Initial group learning factor `c2s` (eq. 59).
    pub c2_start: f64,
    /// Final group learning factor `c2e` (eq. 59).
    pub c2_end: f64,
    /// Constant inertia weight of the traditional variant.
    pub w: f64,
    /// Constant individual learning factor of the traditional variant.
    pub c1: f64,
    /// Constant group learning factor of the traditional variant.
    pub c2: f64,
    /// Velocity limit as a fraction of each variable's range: `|v_d| <= clamp · (x_max,d - x_min,d)`.
    pub velocity_clamp: f64,
    /// Seed of the run's random stream ([`crate::mopso::SwarmRng`]).
    pub seed: u64,
    /// Reference point of the hypervolume history (one value per objective), or `None` for the
    /// initial swarm's componentwise maximum.
    pub hv_reference: Option<Vec<f64>>,
}

impl Default for MopsoConfig {
    fn default() -> Self {
        Self {
            algorithm: Variant::Improved,
            population: 200,
            iterations: 200,
            archive: 100,
            archive_cap: None,
            grid_divisions: 5,
            alpha: 0.1,
            beta: 2.0,
            sigma: 2.0,
            h: 0.3,
            w_max: 0.7,
            w_min: 0.2,
            c1_start: 2.5,
            c1_end: 0.5,
            c2_start: 0.5,
            c2_end: 2.5,
            w: 0.7298,
            c1: 1.49618,
            c2: 1.49618,
            velocity_clamp: 0.25,
            seed: 1,
            hv_reference: None,
        }
    }
}

impl MopsoConfig {
    /// The archive's cap: `archive_cap`, else `archive`.
    pub fn archive_capacity(&self) -> usize {
        self.archive_cap.unwrap_or(self.archive)
    }

    /// The archive's truncation rule: with `archive_cap`, the least crowding distance (either
    /// variant); else eq. 53-54 grid roulette (improved) or uniform deletion (traditional).
    pub fn truncation(&self) -> Truncation {
        if self.archive_cap.is_some() {
            return Truncation::Crowding;
        }
        match self.algorithm {
            Variant::Improved => Truncation::Grid {
                divisions: self.grid_divisions,
                alpha: self.alpha,
                sigma: self.sigma,
            },
            Variant::Traditional => Truncation::Random,
        }
    }

    /// Checks the sizes (`population`, `iterations`, `archive`) against their documented maxima
    /// ([`crate::maxima`]); the error names the field.
    pub fn check_sizes(&self) -> Result<()> {
        check_max("population", self.population, MAX_POPULATION)?;
        check_max("iterations", self.iterations, MAX_ITERATIONS)?;
        check_max("archive", self.archive, MAX_ARCHIVE)
    }

    /// Checks every parameter, the sizes last ([`MopsoConfig::check_sizes`]); the error names
    /// the field and the bad value.
    pub fn validate(&self) -> Result<()> {
        let positive_count = [
            ("population", self.population),
            ("iterations", self.iterations),
            ("archive", self.archive),
            ("grid_divisions", self.grid_divisions),
        ];
        if let Some(cap) = self.archive_cap {
            if cap < self.archive {
                return Err(Error::invalid(
                    "archive_cap",
                    format!(
                        "{cap} is below the reported front's size archive = {}",
                        self.archive
                    ),
                ));
            }
        }
        for (name, v) in positive_count {
            if v == 0 {
                return Err(Error::invalid(name, "must be at least 1"));
            }
        }
        let non_negative = [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("sigma", self.sigma),
            ("w_max", self.w_max),
            ("w_min", self.w_min),
            ("c1_start", self.c1_start),
            ("c1_end", self.c1_end),
            ("c2_start", self.c2_start),
            ("c2_end", self.c2_end),
            ("w", self.w),
            ("c1", self.c1),
            ("c2", self.c2),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("{v} (must be finite and >= 0)"),
                ));
            }
        }
        for (name, v) in [("h", self.h), ("velocity_clamp", self.velocity_clamp)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("{v} (must be finite and > 0)"),
                ));
            }
        }
        if let Some(r) = &self.hv_reference {
            if let Some(i) = r.iter().position(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    format!("hv_reference[{i}]"),
                    format!("{} is not finite", r[i]),
                ));
            }
        }
        self.check_sizes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers() {
        let c = MopsoConfig::default();
        assert_eq!(
            (c.population, c.iterations, c.archive, c.grid_divisions),
            (200, 200, 100, 5)
        );
        assert_eq!((c.beta, c.sigma), (2.0, 2.0));
        assert_eq!(c.algorithm, Variant::Improved);
        c.validate().unwrap();
    }

    #[test]
    fn toml_reads_keys_and_rejects_unknown_ones() {
        // what `crate::scenario` does with the swarm's keys of `[optimizer]`
        let read = |text: &str| -> std::result::Result<MopsoConfig, String> {
            let c: MopsoConfig = toml::from_str(text).map_err(|e| e.message().to_string())?;
            c.validate().map_err(|e| e.to_string())?;
            Ok(c)
        };
        let c = read(
            "algorithm = \"traditional\"\npopulation = 50\nseed = 9\nbeta = 1.5\nhv_reference = [1.0, 2.0]",
        )
        .unwrap();
        assert_eq!(c.algorithm, Variant::Traditional);
        assert_eq!((c.population, c.seed, c.beta), (50, 9, 1.5));
        assert_eq!(c.iterations, 200);
        assert_eq!(c.hv_reference, Some(vec![1.0, 2.0]));

        let e = read("populaton = 50").unwrap_err();
        assert!(e.contains("populaton"), "{e}");
        assert!(read("algorithm = \"fast\"").is_err());
        assert!(read("population = -3").is_err());
        let e = read("population = 0").unwrap_err();
        assert!(e.contains("population"), "{e}");
    }

    #[test]
    fn validate_names_the_field() {
        let bad = [
            MopsoConfig {
                sigma: -1.0,
                ..Default::default()
            },
            MopsoConfig {
                h: 0.0,
                ..Default::default()
            },
            MopsoConfig {
                w_max: f64::NAN,
                ..Default::default()
            },
            MopsoConfig {
                velocity_clamp: f64::INFINITY,
                ..Default::default()
            },
            MopsoConfig {
                archive: 0,
                ..Default::default()
            },
            MopsoConfig {
                hv_reference: Some(vec![1.0, f64::NAN]),
                ..Default::default()
            },
        ];
        for (c, field) in bad.iter().zip([
            "sigma",
            "h",
            "w_max",
            "velocity_clamp",
            "archive",
            "hv_reference[1]",
        ]) {
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
        assert_eq!(
            "traditional".parse::<Variant>().unwrap(),
            Variant::Traditional
        );
        assert!("x".parse::<Variant>().is_err());
    }
}
