//! JSON Lines request/response loop shared by the scripting tools (`fk`, `ik`, `rne`, `eval`).
//!
//! One answer per non-blank input line, in order. A line that fails (bad JSON, missing field,
//! wrong length, non-finite number, an error from the handler, or a result that is not finite)
//! is answered with `{"error":"..."}` on stdout and named with its line number on stderr; the
//! other lines are still answered; the exit status is non-zero if any line failed.
//!
//! Lines are answered in batches ([`run_batched`]): whatever has arrived, up to [`BATCH`] lines,
//! is handed to the handler at once (so that `eval` evaluates a batch as a swarm), and the
//! answers are flushed after each batch. A line that arrives alone (an interactive pipe) is
//! answered within milliseconds: a batch waits at most [`GATHER`] for its next line.

use std::io::{BufRead, Write};
use std::process::ExitCode;
use std::sync::mpsc;

use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::error::{Error, Result};

/// Most lines answered in one batch.
pub const BATCH: usize = 4096;

/// How long a batch waits for its next line before it is answered: long enough for a pipe to
/// deliver the next line, short enough not to be noticed by someone typing.
const GATHER: std::time::Duration = std::time::Duration::from_millis(2);

/// Runs `answer` on every non-blank line of `input`, one line at a time, writing one JSON line
/// per answer to `output`. Returns `SUCCESS` only if every line was answered without error.
pub fn run<T, F>(
    input: impl BufRead + Send + 'static,
    output: impl Write,
    mut answer: F,
) -> ExitCode
where
    T: DeserializeOwned,
    F: FnMut(T) -> Result<Value>,
{
    run_batched(input, output, |batch: Vec<Result<T>>| {
        batch.into_iter().map(|r| r.and_then(&mut answer)).collect()
    })
}

/// Runs `answer` on batches of the parsed non-blank lines of `input` (each a request or its
/// parse error, in order; at most [`BATCH`]); `answer` returns one result per request, in the
/// same order. Writes one JSON line per result to `output`.
pub fn run_batched<T, F>(
    input: impl BufRead + Send + 'static,
    mut output: impl Write,
    mut answer: F,
) -> ExitCode
where
    T: DeserializeOwned,
    F: FnMut(Vec<Result<T>>) -> Vec<Result<Value>>,
{
    // A reader thread, so that a batch takes what has arrived without waiting for more.
    let (send, lines) = mpsc::sync_channel::<(usize, std::io::Result<String>)>(2 * BATCH);
    std::thread::spawn(move || {
        for (i, line) in input.lines().enumerate() {
            let last = line.is_err();
            if send.send((i + 1, line)).is_err() || last {
                break;
            }
        }
    });
    let mut failed = 0usize;
    while let Ok(first) = lines.recv() {
        let mut numbers = Vec::new();
        let mut requests = Vec::new();
        let mut next = Some(first);
        while let Some((line_no, line)) = next.take() {
            let request = match line {
                Err(e) => Some(Err(Error::invalid("input", e.to_string()))),
                Ok(l) if l.trim().is_empty() => None,
                Ok(l) => Some(
                    serde_json::from_str::<T>(&l)
                        .map_err(|e| Error::invalid("JSON", e.to_string())),
                ),
            };
            if let Some(r) = request {
                numbers.push(line_no);
                requests.push(r);
            }
            if requests.len() < BATCH {
                next = lines.recv_timeout(GATHER).ok();
            }
        }
        if requests.is_empty() {
            continue;
        }
        let replies = answer(requests);
        debug_assert_eq!(replies.len(), numbers.len());
        for (line_no, reply) in numbers.into_iter().zip(replies) {
            let out = match reply.and_then(finite_answer) {
                Ok(v) => v,
                Err(e) => {
                    failed += 1;
                    eprintln!("trajswarm: line {line_no}: {e}");
                    serde_json::json!({ "error": format!("line {line_no}: {e}") })
                }
            };
            if writeln!(output, "{out}").is_err() {
                eprintln!("trajswarm: cannot write to stdout");
                return ExitCode::FAILURE;
            }
        }
        if output.flush().is_err() {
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

/// The last guard of "no non-finite number leaves as a result": `serde_json` writes a
/// non-finite `f64` as `null`, and no answer of these tools holds a `null` otherwise.
fn finite_answer(v: Value) -> Result<Value> {
    fn has_null(v: &Value) -> bool {
        match v {
            Value::Null => true,
            Value::Array(a) => a.iter().any(has_null),
            Value::Object(o) => o.values().any(has_null),
            _ => false,
        }
    }
    if has_null(&v) {
        return Err(Error::invalid(
            "result",
            "not finite (float64 overflow): the inputs are out of range",
        ));
    }
    Ok(v)
}

/// Checks that a computed result `v` is finite; the error names `name[i]` and says the inputs
/// overflowed.
pub fn finite_result(name: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(
            format!("{name}[{i}]"),
            format!(
                "the result is not finite ({}): the inputs overflow float64",
                v[i]
            ),
        )),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// One answer per non-blank line, in order, with per-line errors; a batch of more than
    /// [`BATCH`] lines keeps the order.
    #[test]
    fn answers_every_line_in_order() {
        let mut text = String::new();
        for i in 0..(BATCH + 10) {
            text.push_str(&format!("{i}\n"));
            if i % 1000 == 0 {
                text.push_str("  \nnot json\n");
            }
        }
        let input: &'static [u8] = Box::leak(text.into_bytes().into_boxed_slice());
        let mut out = Vec::new();
        let mut batches = Vec::new();
        let code = run_batched(input, &mut out, |batch: Vec<Result<f64>>| {
            batches.push(batch.len());
            batch
                .into_iter()
                .map(|r| {
                    r.map(|x| {
                        if x == 7.0 {
                            serde_json::json!({ "inf": f64::INFINITY })
                        } else {
                            serde_json::json!(x)
                        }
                    })
                })
                .collect()
        });
        assert_eq!(code, ExitCode::FAILURE);
        assert!(batches.iter().all(|&b| b <= BATCH), "{batches:?}");
        let lines: Vec<Value> = String::from_utf8(out)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let bad = (BATCH + 10).div_ceil(1000);
        assert_eq!(lines.len(), BATCH + 10 + bad);
        let numbers: Vec<f64> = lines.iter().filter_map(Value::as_f64).collect();
        let expect: Vec<f64> = (0..(BATCH + 10))
            .filter(|&i| i != 7)
            .map(|i| i as f64)
            .collect();
        assert_eq!(numbers, expect);
        let errors: Vec<&str> = lines.iter().filter_map(|l| l["error"].as_str()).collect();
        assert_eq!(errors.len(), bad + 1);
        assert!(errors[0].starts_with("line 3: invalid JSON"), "{errors:?}");
        assert!(errors[1].contains("not finite"), "{errors:?}");
    }
}
