//! Checkpoint files (`trajswarm plan --checkpoint FILE`, `--resume FILE`): a planned run's state
//! between two generations ([`PlanSnapshot`]), what it is a run of (an identity: the
//! configuration, the problem, the evaluator), and the optimisation time so far.
//!
//! The file is one JSON object `{"format": "trajswarm checkpoint", "version": 1, "checksum",
//! "generation", "evaluations", "elapsed_s", "identity": {…}, "state": {…}}`, written
//! atomically ([`crate::output_dir::write_atomic`]). Every `f64` of the state is its
//! bit pattern, so a resumed run continues bit for bit. `checksum` is the FNV-1a 64-bit hash of
//! the compact JSON of `identity` and `state`: a file that was truncated, or changed by hand or
//! by a disk, is refused with a clear error rather than resumed into a silently different run.
//! [`check_identity`] refuses a checkpoint of another run, naming the first setting that
//! differs.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{Error, Result};
use crate::output_dir::write_atomic;
use crate::planner::PlanSnapshot;

/// The `format` of a checkpoint file.
pub const FORMAT: &str = "trajswarm checkpoint";

/// The version of the format this program writes and reads.
pub const VERSION: u32 = 1;

/// A checkpoint: what it is a run of, how long that run has optimised, and its state.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The run's identity (its configuration, problem and evaluator; [`check_identity`]).
    pub identity: Value,
    /// Optimisation time so far \[s\].
    pub elapsed_s: f64,
    /// The state after the last generation.
    pub state: PlanSnapshot,
}

/// The file: the checkpoint and the fields that tell what it is.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckpointFile {
    format: String,
    version: u32,
    checksum: String,
    generation: usize,
    evaluations: usize,
    elapsed_s: f64,
    identity: Value,
    state: PlanSnapshot,
}

/// The fields read first, to tell a checkpoint of another format or version from a damaged
/// one.
#[derive(Deserialize)]
struct Header {
    format: Option<String>,
    version: Option<u32>,
}

/// FNV-1a, 64 bits (Fowler, Noll, Vo) of the concatenated `parts`: a hash that is the same on
/// every machine and in every version, for checksums and fingerprints.
pub fn fnv1a64(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in *part {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The checksum of an identity and a state: FNV-1a of their compact JSON, in hex.
fn checksum(identity: &Value, state: &PlanSnapshot) -> Result<String> {
    let id =
        serde_json::to_vec(identity).map_err(|e| Error::invalid("checkpoint", e.to_string()))?;
    let st = serde_json::to_vec(state).map_err(|e| Error::invalid("checkpoint", e.to_string()))?;
    Ok(format!("{:016x}", fnv1a64(&[&id, b"\n", &st])))
}

/// Writes `checkpoint` to `path` atomically (the old file stays whole until the new one is).
pub fn write(path: &Path, checkpoint: &Checkpoint) -> Result<()> {
    let file = CheckpointFile {
        format: FORMAT.into(),
        version: VERSION,
        checksum: checksum(&checkpoint.identity, &checkpoint.state)?,
        generation: checkpoint.state.generation(),
        evaluations: checkpoint.state.evaluations(),
        elapsed_s: checkpoint.elapsed_s,
        identity: checkpoint.identity.clone(),
        state: checkpoint.state.clone(),
    };
    let text =
        serde_json::to_vec(&file).map_err(|e| Error::invalid("checkpoint", e.to_string()))?;
    write_atomic(path, &text)
}

/// Reads a checkpoint. A file that is not one, is of another format version, is truncated or
/// damaged (it does not parse, or its checksum does not match) is an error naming the file and
/// saying which.
pub fn read(path: &Path) -> Result<Checkpoint> {
    let text = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let damaged = |why: String| Error::Parse {
        path: path.display().to_string(),
        message: format!("not a usable checkpoint: {why}"),
    };
    let header: Header = serde_json::from_slice(&text)
        .map_err(|e| damaged(format!("{e} (is the file truncated?)")))?;
    if header.format.as_deref() != Some(FORMAT) {
        return Err(damaged(format!("its format is not {FORMAT:?}")));
    }
    if header.version != Some(VERSION) {
        return Err(damaged(format!(
            "it is of format version {:?}; this program reads version {VERSION}",
            header.version
        )));
    }
    let file: CheckpointFile =
        serde_json::from_slice(&text).map_err(|e| damaged(format!("damaged: {e}")))?;
    if checksum(&file.identity, &file.state)? != file.checksum {
        return Err(damaged(
            "damaged: its checksum does not match its contents".into(),
        ));
    }
    Ok(Checkpoint {
        identity: file.identity,
        elapsed_s: file.elapsed_s,
        state: file.state,
    })
}

/// A place where two identities differ: its path (`plan.swarm.seed`) and the two values there
/// (`None` where one side lacks it).
type Difference = (String, Option<Value>, Option<Value>);

/// Every place where two identities differ, depth first. Within an object the keys whose
/// values are objects come first, so that a lone value (a hash) comes after the settings.
fn differences(a: &Value, b: &Value, path: &str, out: &mut Vec<Difference>) {
    let join = |key: &str| {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<(&String, &Value)> = x.iter().collect();
            keys.sort_by_key(|(_, v)| !v.is_object());
            for (key, va) in keys {
                match y.get(key) {
                    Some(vb) => differences(va, vb, &join(key), out),
                    None => out.push((join(key), Some(va.clone()), None)),
                }
            }
            out.extend(
                y.iter()
                    .filter(|(key, _)| !x.contains_key(*key))
                    .map(|(key, vb)| (join(key), None, Some(vb.clone()))),
            );
        }
        _ if a == b => {}
        _ => out.push((path.to_string(), Some(a.clone()), Some(b.clone()))),
    }
}

/// Differences named in an error, at most.
const SHOWN_DIFFERENCES: usize = 3;

/// Refuses to resume the checkpoint `path`, of identity `saved`, in a run of identity `now`
/// unless they are equal; the error names the settings that differ (the first
/// three) with both values.
pub fn check_identity(path: &Path, saved: &Value, now: &Value) -> Result<()> {
    let mut found = Vec::new();
    differences(saved, now, "", &mut found);
    if found.is_empty() {
        return Ok(());
    }
    let show = |v: &Option<Value>| {
        let v = v.as_ref().map_or("absent".to_string(), Value::to_string);
        if v.chars().count() > 120 {
            format!("{}…", v.chars().take(120).collect::<String>())
        } else {
            v
        }
    };
    let mut listed: Vec<String> = found
        .iter()
        .take(SHOWN_DIFFERENCES)
        .map(|(at, there, here)| format!("{at} is {} there and {} here", show(there), show(here)))
        .collect();
    if found.len() > SHOWN_DIFFERENCES {
        listed.push(format!("{} more", found.len() - SHOWN_DIFFERENCES));
    }
    Err(Error::invalid(
        format!("--resume {}", path.display()),
        format!(
            "the checkpoint is of another run: {}; resume with the scenario and options of the \
             run that wrote it",
            listed.join("; ")
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_differences_are_named() {
        let a = json!({"answers": "ab", "plan": {"swarm": {"seed": 1, "population": 20}}, "problem": "zdt1"});
        let mut b = a.clone();
        let found = |a: &Value, b: &Value| {
            let mut out = Vec::new();
            differences(a, b, "", &mut out);
            out
        };
        assert!(found(&a, &b).is_empty());
        assert!(check_identity(Path::new("ck.json"), &a, &b).is_ok());
        b["plan"]["swarm"]["seed"] = json!(2);
        b["answers"] = json!("cd");
        b["extra"] = json!(true);
        let d = found(&a, &b);
        // the nested setting first, then the lone values, then what only one side has
        let paths: Vec<&str> = d.iter().map(|(p, _, _)| p.as_str()).collect();
        assert_eq!(paths, ["plan.swarm.seed", "answers", "extra"]);
        assert_eq!(
            (d[0].1.clone(), d[0].2.clone()),
            (Some(json!(1)), Some(json!(2)))
        );
        assert_eq!((d[2].1.clone(), d[2].2.clone()), (None, Some(json!(true))));
        let err = check_identity(Path::new("ck.json"), &a, &b)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("ck.json") && err.contains("plan.swarm.seed is 1 there and 2 here"),
            "{err}"
        );
    }

    #[test]
    fn the_hash_is_fnv1a() {
        // the published FNV-1a 64 test vectors
        assert_eq!(fnv1a64(&[b""]), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(&[b"a"]), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(&[b"foo"]), 0xdcb2_7518_fed9_d577);
        assert_eq!(fnv1a64(&[b"fo", b"o"]), fnv1a64(&[b"foo"]));
    }
}
