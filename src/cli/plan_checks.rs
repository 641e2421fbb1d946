//! What `trajswarm plan` checks before it computes anything besides the sizes of
//! [`crate::maxima`]: an estimate of the memory the run needs against the machine's memory (or
//! `--max-memory`), and options that would silently have no effect.

use crate::error::{Error, Result};
use crate::eval::Dims;
use crate::mopso::MopsoConfig;

/// Share of the machine's memory a run may plan to use unless `--max-memory` says otherwise.
pub const DEFAULT_MEMORY_SHARE: f64 = 0.75;
/// The limit when the machine's memory cannot be read \[GiB\].
const FALLBACK_LIMIT_GIB: f64 = 16.0;

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// An estimate of the bytes a run of `config` on a problem of `dims` holds at once: per
/// particle its position, velocity and personal best (`3 n_vars`), the personal best's and the
/// current evaluation's objectives and constraints (`3 (k + c)`), and the backend's buffers
/// (`n_vars + k + c`, and bookkeeping); the archive and the candidates it is merged with; one
/// history record per iteration.
pub fn memory_estimate(config: &MopsoConfig, dims: Dims) -> f64 {
    let (nv, k, c) = (
        dims.n_vars as f64,
        dims.n_objectives as f64,
        dims.n_constraints as f64,
    );
    let per_particle = 8.0 * (4.0 * nv + 4.0 * (k + c)) + 128.0;
    let per_member = 8.0 * (nv + k + c) + 64.0;
    let per_record = 96.0 + 8.0 * k;
    config.population as f64 * per_particle
        + 2.0 * (config.archive as f64 + config.population as f64) * per_member
        + (config.iterations as f64 + 1.0) * per_record
}

/// The machine's memory \[bytes\] (Linux `/proc/meminfo` `MemTotal`), when it can be read.
fn machine_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Refuses a run whose [`memory_estimate`] exceeds `max_memory_gib` (`--max-memory`), or by
/// default [`DEFAULT_MEMORY_SHARE`] of the machine's memory. The message gives the estimate,
/// what it is made of, and how to change it.
pub fn check_memory(config: &MopsoConfig, dims: Dims, max_memory_gib: Option<f64>) -> Result<()> {
    let need = memory_estimate(config, dims);
    if !need.is_finite() {
        return Err(Error::invalid(
            "memory estimate",
            format!(
                "not finite for population {}, archive {}, iterations {}",
                config.population, config.archive, config.iterations
            ),
        ));
    }
    let (limit, what) = match max_memory_gib {
        Some(g) => (g * GIB, format!("--max-memory {g} GiB")),
        None => match machine_memory() {
            Some(total) => (
                DEFAULT_MEMORY_SHARE * total,
                format!(
                    "{:.0} % of this machine's {:.1} GiB (raise it with --max-memory GIB)",
                    100.0 * DEFAULT_MEMORY_SHARE,
                    total / GIB
                ),
            ),
            None => (
                FALLBACK_LIMIT_GIB * GIB,
                format!("{FALLBACK_LIMIT_GIB} GiB (raise it with --max-memory GIB)"),
            ),
        },
    };
    if need > limit {
        return Err(Error::invalid(
            "--population",
            format!(
                "a run of {} particles ({} decision variables, {} objectives, {} constraints), \
                 archive {} and {} iterations needs about {:.1} GiB, above the limit of {what}",
                config.population,
                dims.n_vars,
                dims.n_objectives,
                dims.n_constraints,
                config.archive,
                config.iterations,
                need / GIB,
            ),
        ));
    }
    Ok(())
}

/// `--max-memory GIB`: a positive finite number.
pub fn parse_gib(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a positive number of GiB")),
    }
}

/// The options of the pictures (`--compare`, `--seeds N` with N > 1) only act when pictures
/// are drawn; `drawing` says whether they are. Refuses them otherwise, naming the reason.
pub fn check_picture_options(
    compare: bool,
    seeds: u64,
    drawing: bool,
    why_not: &str,
) -> Result<()> {
    if seeds == 0 {
        return Err(Error::invalid("--seeds", "must be at least 1"));
    }
    if drawing {
        return Ok(());
    }
    for (flag, given) in [("--compare", compare), ("--seeds", seeds > 1)] {
        if given {
            return Err(Error::invalid(
                flag,
                format!("only acts on the pictures and the report, and {why_not}"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const DIMS: Dims = Dims {
        n_vars: 5,
        n_objectives: 3,
        n_constraints: 24,
    };

    #[test]
    fn a_billion_particles_is_refused_with_the_estimate() {
        let config = MopsoConfig {
            population: 1_000_000_000,
            ..MopsoConfig::default()
        };
        // 1e9 × (8 × (20 + 108) + 128) B for the swarm alone: about 1 TB.
        let need = memory_estimate(&config, DIMS);
        assert!(need > 1.0e12 && need < 2.0e12, "{need}");
        let e = check_memory(&config, DIMS, None).unwrap_err().to_string();
        assert!(e.contains("GiB") && e.contains("--max-memory"), "{e}");
        // The paper's run fits anywhere; a cap the user sets is obeyed both ways.
        let paper = MopsoConfig::default();
        check_memory(&paper, DIMS, None).unwrap();
        assert!(check_memory(&paper, DIMS, Some(1e-6)).is_err());
        check_memory(&config, DIMS, Some(4096.0)).unwrap();
    }

    #[test]
    fn picture_options_without_pictures_are_refused() {
        assert!(check_picture_options(true, 1, true, "").is_ok());
        let e = check_picture_options(true, 1, false, "--no-plots is given").unwrap_err();
        assert!(e.to_string().contains("--compare"), "{e}");
        let e = check_picture_options(false, 3, false, "--no-plots is given").unwrap_err();
        assert!(e.to_string().contains("--seeds"), "{e}");
        assert!(check_picture_options(false, 1, false, "").is_ok());
        assert!(check_picture_options(false, 0, true, "").is_err());
        assert!(parse_gib("0").is_err() && parse_gib("nan").is_err());
        assert_eq!(parse_gib("1.5"), Ok(1.5));
    }
}
