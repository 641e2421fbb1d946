//! Reading a Pareto front file (`front.json`, as `trajswarm plan` writes it) and choosing one of
//! its entries.
//!
//! Format: `{"front": [{"dt": [..], "times": [..], "objectives": [S1, S2, S3], "feasible": bool,
//! ...}, ...], ...}`; each entry needs `objectives` and `times` or `dt` \[s\]; other keys are
//! ignored, so the file may carry more (ratios, run settings).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::report::select::{Choice, Method, select};

/// One solution of a front file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrontEntry {
    /// Time intervals \[s\] (the decision vector).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<Vec<f64>>,
    /// Via times `t_0 = 0, …, t_m` \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<f64>>,
    /// Objectives `[S1 [s], S2 [rad/s²], S3 [rad/s³]]`.
    pub objectives: Vec<f64>,
    /// Whether every constraint holds (absent: unknown, taken as feasible).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible: Option<bool>,
}

impl FrontEntry {
    /// Via times \[s\]: `times`, or `[0, cumulative sums of dt]`.
    pub fn via_times(&self) -> Result<Vec<f64>> {
        match (&self.times, &self.dt) {
            (Some(t), _) => Ok(t.clone()),
            (None, Some(dt)) => {
                let mut t = vec![0.0];
                for d in dt {
                    t.push(t[t.len() - 1] + d);
                }
                Ok(t)
            }
            (None, None) => Err(Error::invalid(
                "front entry",
                "has neither `times` nor `dt`",
            )),
        }
    }
}

/// A front file: its entries and the name of the scenario it was planned on (if recorded).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct FrontFile {
    /// The solutions, in file order.
    pub front: Vec<FrontEntry>,
    /// `scenario` of the file (`trajswarm plan` records the scenario's name).
    #[serde(default)]
    pub scenario: Option<String>,
}

/// Reads a front file; an empty front is an error.
pub fn read_front(path: &Path) -> Result<FrontFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let doc: FrontFile = serde_json::from_str(&text).map_err(|e| Error::Parse {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    if doc.front.is_empty() {
        return Err(Error::invalid(
            path.display().to_string(),
            "the front is empty",
        ));
    }
    Ok(doc)
}

/// Chooses an entry by `method` among the feasible ones (all of them when none is marked
/// feasible); returns its index in `entries` and the method's score.
pub fn choose(entries: &[FrontEntry], method: &Method) -> Result<Choice> {
    let feasible: Vec<usize> = (0..entries.len())
        .filter(|&i| entries[i].feasible != Some(false))
        .collect();
    let pool: Vec<usize> = if feasible.is_empty() {
        (0..entries.len()).collect()
    } else {
        feasible
    };
    let rows: Vec<&[f64]> = pool
        .iter()
        .map(|&i| entries[i].objectives.as_slice())
        .collect();
    let c = select(&rows, method)?;
    Ok(Choice {
        index: pool[c.index],
        score: c.score,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(obj: [f64; 3], feasible: Option<bool>) -> FrontEntry {
        FrontEntry {
            dt: Some(vec![1.0, 2.0]),
            times: None,
            objectives: obj.to_vec(),
            feasible,
        }
    }

    #[test]
    fn infeasible_entries_are_skipped_while_feasible_ones_exist() {
        let e = vec![
            entry([3.0, 9.0, 9.0], Some(false)),
            entry([4.0, 2.0, 2.0], Some(true)),
            entry([9.0, 0.5, 0.5], None),
        ];
        let fastest = Method::Constrained(vec![None, None, None]);
        assert_eq!(choose(&e, &fastest).unwrap().index, 1);
        let all_bad = vec![
            entry([3.0, 9.0, 9.0], Some(false)),
            entry([4.0, 2.0, 2.0], Some(false)),
        ];
        assert_eq!(choose(&all_bad, &fastest).unwrap().index, 0);
    }

    #[test]
    fn times_come_from_dt_when_absent() {
        assert_eq!(
            entry([1.0; 3], None).via_times().unwrap(),
            vec![0.0, 1.0, 3.0]
        );
        let none = FrontEntry {
            dt: None,
            times: None,
            objectives: vec![1.0],
            feasible: None,
        };
        assert!(none.via_times().is_err());
    }

    #[test]
    fn files_are_parsed_with_clear_errors() {
        let dir = std::env::temp_dir().join(format!("trajswarm-front-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("front.json");
        std::fs::write(&good, r#"{"front":[{"times":[0,1,2],"objectives":[2,1,1],"ratios":{},"feasible":true}],"seed":1}"#).unwrap();
        let f = read_front(&good).unwrap();
        assert_eq!(f.front[0].times.as_deref(), Some(&[0.0, 1.0, 2.0][..]));
        assert_eq!(f.scenario, None);
        std::fs::write(
            &good,
            r#"{"scenario":"paper","front":[{"dt":[1],"objectives":[1,1,1]}]}"#,
        )
        .unwrap();
        assert_eq!(
            read_front(&good).unwrap().scenario.as_deref(),
            Some("paper")
        );
        let bad = dir.join("bad.json");
        std::fs::write(&bad, r#"{"front":[{"times":[0,1]}]}"#).unwrap();
        let err = read_front(&bad).unwrap_err().to_string();
        assert!(err.contains("objectives"), "{err}");
        std::fs::write(&bad, r#"{"front":[]}"#).unwrap();
        assert!(read_front(&bad).unwrap_err().to_string().contains("empty"));
        assert!(read_front(&dir.join("missing.json")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
