//! Machine-readable figures of the study examples, for `scripts/figures.sh`: with
//! `STUDY_JSON=FILE` set, each call appends one JSON object as a line to FILE (floats at full
//! precision, so that a rerun can be compared exactly); without it, nothing.

use std::io::Write;

/// Appends `value` as one line to `$STUDY_JSON`, when set.
pub fn record(value: serde_json::Value) {
    let Some(path) = std::env::var_os("STUDY_JSON") else {
        return;
    };
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .unwrap_or_else(|e| panic!("STUDY_JSON {}: {e}", path.to_string_lossy()));
    writeln!(file, "{value}")
        .unwrap_or_else(|e| panic!("STUDY_JSON {}: {e}", path.to_string_lossy()));
}
