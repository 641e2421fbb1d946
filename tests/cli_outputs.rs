//! What a person sees of `plan`, `select` and `export`: a quiet terminal, accepted flags, and
//! files that read back exactly.

mod cli_support;

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;
use trajswarm::scenario::Scenario;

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

/// Every number in front.json reads back as the f64 that was written (re-printing the parsed
/// file gives the same text: the shortest round-trip form of a wrongly parsed value differs),
/// and `export --method knee` samples the knee's own via times, whose evaluation gives the
/// objectives front.json records, bit for bit.
#[test]
fn front_json_round_trips_and_export_reproduces_the_objectives() {
    let dir = temp_dir("roundtrip");
    let d = dir.to_str().unwrap();
    let (ok, _, stderr) = cli_support::run(
        &[
            "plan",
            "--population",
            "30",
            "--iterations",
            "6",
            "--backend",
            "cpu",
            "--no-plots",
            "--out",
            d,
        ],
        "",
    );
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(dir.join("front.json")).unwrap();
    // every number reads back to the same f64: the re-printed document parses to the same value
    // (the typed Front keeps its field order, so the text is compared after a re-print)
    let doc: Value = serde_json::from_str(&text).unwrap();
    let again: Value = serde_json::from_str(&serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    assert_eq!(again, doc);
    let names: Vec<String> = (1..=6).map(|i| format!("joint {i}")).collect();
    assert_eq!(doc["joint_names"], serde_json::json!(names));
    let reprinted = serde_json::to_string_pretty(&doc).unwrap();
    assert_eq!(serde_json::to_string_pretty(&again).unwrap(), reprinted);

    let traj = dir.join("knee.json");
    let (ok, _, stderr) = cli_support::run(
        &[
            "export",
            dir.join("front.json").to_str().unwrap(),
            "--method",
            "knee",
            "--rate",
            "50",
            "--out",
            traj.to_str().unwrap(),
        ],
        "",
    );
    assert!(ok, "{stderr}");
    let (ok, chosen, stderr) = cli_support::run(
        &[
            "select",
            dir.join("front.json").to_str().unwrap(),
            "--method",
            "knee",
        ],
        "",
    );
    assert!(ok, "{stderr}");
    let chosen: Value = serde_json::from_str(&chosen).unwrap();
    let exported: Value = serde_json::from_str(&std::fs::read_to_string(&traj).unwrap()).unwrap();
    let via: Vec<f64> = serde_json::from_value(exported["via_times"].clone()).unwrap();
    let member = &doc["front"][chosen["index"].as_u64().unwrap() as usize];
    assert_eq!(member["times"], exported["via_times"]);
    let recorded: Vec<f64> = serde_json::from_value(member["objectives"].clone()).unwrap();
    let problem = Scenario::paper().problem().unwrap();
    let again = problem.evaluate_times(&via).unwrap().objectives.as_array();
    for (a, b) in again.iter().zip(&recorded) {
        assert_eq!(a.to_bits(), b.to_bits(), "{again:?} vs {recorded:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
