//! JSON Lines request/response loop shared by the scripting tools (`fk`, `ik`, `rne`, `eval`).
//!
//! One answer per non-blank input line, in order, flushed as it is written. A line that fails
//! (bad JSON, missing field, wrong length, non-finite number, or an error from the handler) is
//! answered with `{"error":"..."}` on stdout and named with its line number on stderr; the other
//! lines are still answered; the exit status is non-zero if any line failed.

use std::io::{BufRead, Write};
use std::process::ExitCode;

use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::error::{Error, Result};

/// Runs `answer` on every non-blank line of `input`, writing one JSON line per answer to
/// `output`. Returns `SUCCESS` only if every line was answered without error.
pub fn run<T, F>(input: impl BufRead, mut output: impl Write, mut answer: F) -> ExitCode
where
    T: DeserializeOwned,
    F: FnMut(T) -> Result<Value>,
{
    let mut failed = 0usize;
    for (i, line) in input.lines().enumerate() {
        let line_no = i + 1;
        let reply = match line {
            Err(e) => Err(Error::invalid("input", e.to_string())),
            Ok(l) if l.trim().is_empty() => continue,
            Ok(l) => serde_json::from_str::<T>(&l)
                .map_err(|e| Error::invalid("JSON", e.to_string()))
                .and_then(&mut answer),
        };
        let out = match reply {
            Ok(v) => v,
            Err(e) => {
                failed += 1;
                eprintln!("trajswarm: line {line_no}: {e}");
                serde_json::json!({ "error": format!("line {line_no}: {e}") })
            }
        };
        if writeln!(output, "{out}")
            .and_then(|_| output.flush())
            .is_err()
        {
            eprintln!("trajswarm: cannot write to stdout");
            return ExitCode::FAILURE;
        }
    }
    if failed > 0 {
        eprintln!("trajswarm: {failed} line(s) failed");
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// Checks that `v` has length `n` and only finite numbers; `name` names the field in errors.
pub fn finite_vec(name: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::invalid(
            name,
            format!("expected {n} numbers, got {}", v.len()),
        ));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(Error::invalid(
            format!("{name}[{i}]"),
            format!("not a finite number ({})", v[i]),
        ));
    }
    Ok(())
}
