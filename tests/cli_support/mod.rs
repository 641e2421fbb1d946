//! Running the built `trajswarm` binary from the CLI tests.
#![allow(dead_code)]

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `trajswarm <args>` with `input` on stdin; returns (success, stdout, stderr).
pub fn run(args: &[&str], input: &str) -> (bool, String, String) {
    run_with_env(args, input, &[])
}

/// [`run`] with the environment variables `env` set for the child.
pub fn run_with_env(args: &[&str], input: &str, env: &[(&str, &str)]) -> (bool, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args(args)
        .envs(env.iter().copied())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts");
    // The tool may exit before reading (a bad robot file): a broken pipe is fine.
    let _ = child.stdin.take().unwrap().write_all(input.as_bytes());
    let out = child.wait_with_output().unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}
