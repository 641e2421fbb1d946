//! What a person sees of `plan`, `select` and `export`: a quiet terminal, accepted flags, and
//! files that read back exactly.

mod cli_support;

use std::path::PathBuf;
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "trajswarm-cli-outputs-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// With `XDG_RUNTIME_DIR` unset, the adapter probe of `--backend auto` prints no driver error
/// (Mesa's Wayland probe did, twice, before `quiet_adapter_probe`).
#[test]
fn auto_backend_probe_prints_no_error() {
    let dir = temp_dir("quiet");
    let out = Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args([
            "plan",
            "--population",
            "12",
            "--iterations",
            "2",
            "--no-plots",
        ])
        .args(["--backend", "auto", "--out", dir.to_str().unwrap()])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        !stderr.lines().any(|l| l.trim_start().starts_with("error")),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--no-plots` on a benchmark problem (which draws nothing anyway) is accepted.
#[test]
fn no_plots_is_accepted_with_a_benchmark_problem() {
    let dir = temp_dir("zdt");
    let d = dir.to_str().unwrap();
    let args = ["plan", "--problem", "zdt1", "--population", "10"];
    let (ok, stdout, stderr) = cli_support::run(
        &[&args[..], &["--iterations", "2", "--no-plots", "--out", d]].concat(),
        "",
    );
    assert!(ok, "{stderr}");
    assert!(stdout.contains("igd"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
