//! `trajswarm plan --init FRONT.json`: the decision vectors of an earlier run's front as the
//! first particles of a new swarm (re-planning after a via point moved a little), the rest of
//! the swarm random.
//!
//! Each entry gives its `dt` (a trajectory front), its `x` (a benchmark front), or its via
//! `times` (their differences). Feasible entries come first, and at most `population` are
//! taken. A vector of another dimension is an error naming the file and the entry; a value
//! outside the current bounds is clamped into them (the bounds may have changed since).

use std::path::Path;

use crate::error::{Error, Result};
use crate::front_file::read_front;

/// The initial positions read from the front file `path` for a swarm of `population` over the
/// box `[lower, upper]`.
pub fn initial_positions(
    path: &Path,
    lower: &[f64],
    upper: &[f64],
    population: usize,
) -> Result<Vec<Vec<f64>>> {
    let front = read_front(path)?;
    let at = |i: usize, what: String| {
        Error::invalid(
            format!("--init {}", path.display()),
            format!("front entry {i} {what}"),
        )
    };
    let mut rows: Vec<(bool, Vec<f64>)> = Vec::with_capacity(front.front.len());
    for (i, e) in front.front.iter().enumerate() {
        let x = match (&e.dt, &e.x) {
            (Some(dt), _) => dt.clone(),
            (None, Some(x)) => x.clone(),
            (None, None) => e
                .via_times()
                .map_err(|_| at(i, "has none of dt, x and times".into()))?
                .windows(2)
                .map(|t| t[1] - t[0])
                .collect(),
        };
        if x.len() != lower.len() {
            return Err(at(
                i,
                format!(
                    "has {} decision variables where this run has {} (a front of another \
                     scenario or problem?)",
                    x.len(),
                    lower.len()
                ),
            ));
        }
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(at(i, format!("has the value {v}, which is not finite")));
        }
        let clamped = x
            .iter()
            .zip(lower.iter().zip(upper))
            .map(|(v, (lo, hi))| v.clamp(*lo, *hi))
            .collect();
        rows.push((e.feasible != Some(false), clamped));
    }
    // feasible first, each group in file order (a stable sort)
    rows.sort_by_key(|(feasible, _)| !feasible);
    Ok(rows.into_iter().map(|(_, x)| x).take(population).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_are_checked_clamped_and_feasible_first() {
        let dir = std::env::temp_dir().join(format!("trajswarm-init-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("front.json");
        std::fs::write(
            &path,
            r#"{"front":[{"dt":[0.5,9.0],"objectives":[1,1,1],"feasible":false},
                         {"times":[0,1,3],"objectives":[2,2,2],"feasible":true}]}"#,
        )
        .unwrap();
        let rows = initial_positions(&path, &[0.75, 0.75], &[6.0, 6.0], 10).unwrap();
        assert_eq!(rows, vec![vec![1.0, 2.0], vec![0.75, 6.0]]);
        assert_eq!(
            initial_positions(&path, &[0.75; 2], &[6.0; 2], 1).unwrap(),
            vec![vec![1.0, 2.0]]
        );
        let err = initial_positions(&path, &[0.75; 3], &[6.0; 3], 10)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("front.json") && err.contains("entry 0"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
