//! `trajswarm select` and `trajswarm export`, run as the built binary on small front files.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

/// Runs `trajswarm <args>`; returns (success, stdout, stderr).
fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args(args)
        .output()
        .expect("binary starts");
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// A fresh temporary folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trajswarm-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A front of the paper scenario with a known knee: the fast end, C (the knee), a slow end, and
/// one infeasible entry that dominates everything (must never be chosen).
const FRONT: &str = r#"{"scenario": "paper", "front": [
  {"dt": [0.75, 0.7566, 0.75, 0.75, 0.75], "objectives": [3.7566, 3.2243, 8.2557], "feasible": true},
  {"times": [0, 1.199, 3.6445, 5.3612, 7.2749, 9.0883], "objectives": [9.0883, 0.49643, 0.47401], "feasible": true},
  {"dt": [7, 7, 7, 7, 7], "objectives": [35.0, 0.03, 0.02], "feasible": true},
  {"dt": [1, 1, 1, 1, 1], "objectives": [1.0, 0.01, 0.01], "feasible": false}
]}"#;

fn index_of(stdout: &str) -> u64 {
    let v: Value = serde_json::from_str(stdout.trim()).expect("one JSON line");
    v["index"].as_u64().unwrap()
}

#[test]
fn select_picks_the_known_point_for_each_method() {
    let dir = temp_dir("select");
    let front = dir.join("front.json");
    std::fs::write(&front, FRONT).unwrap();
    let f = front.to_str().unwrap();
    // Normalised: fast (0, 1, 1), C (0.170, 0.145, 0.055), slow (1, 0, 0).
    for (args, want) in [
        (vec!["--method", "knee"], 1),
        (vec!["--method", "weighted"], 1),
        (vec!["--method", "weighted", "--weights", "1,0,0"], 0),
        (vec!["--method", "weighted", "--weights", "0,1,1"], 2),
        (vec!["--method", "ideal"], 1),
        (vec!["--method", "constrained", "--max-s2", "1.0"], 1),
        (
            vec!["--method", "constrained", "--max-s2", "5", "--max-s3", "9"],
            0,
        ),
        (vec!["--method", "constrained", "--max-s3", "0.1"], 2),
    ] {
        let mut a = vec!["select", f];
        a.extend(&args);
        let (ok, out, err) = run(&a);
        assert!(ok, "{args:?}: {err}");
        assert_eq!(index_of(&out), want, "{args:?}: {out}");
    }
    let (ok, _, err) = run(&["select", f, "--method", "constrained", "--max-s2", "0.001"]);
    assert!(
        !ok && err.contains("no solution on the front has S2 <= 0.001"),
        "{err}"
    );
    let (ok, _, err) = run(&["select", f, "--method", "constrained"]);
    assert!(!ok && err.contains("--max-s2"), "{err}");
    let (ok, _, err) = run(&["select", f, "--method", "weighted", "--weights", "1,nan,1"]);
    assert!(!ok && err.contains("weights"), "{err}");
    let (ok, _, err) = run(&[
        "select",
        dir.join("missing.json").to_str().unwrap(),
        "--method",
        "knee",
    ]);
    assert!(!ok && err.contains("missing.json"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn select_out_feeds_export() {
    let dir = temp_dir("pipe");
    let front = dir.join("front.json");
    std::fs::write(&front, FRONT).unwrap();
    let chosen = dir.join("chosen.json");
    let (ok, _, err) = run(&[
        "select",
        front.to_str().unwrap(),
        "--method",
        "knee",
        "--out",
        chosen.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let csv = dir.join("c.csv");
    let (ok, _, err) = run(&[
        "export",
        chosen.to_str().unwrap(),
        "--rate",
        "1000",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // C: T = 9.0883 s -> 9,089 samples on the 1 kHz grid plus the end.
    assert_eq!(rows.len(), 9090);
    assert_eq!(rows[rows.len() - 1][0], 9.0883);
    assert!((rows[1][0] - 0.001).abs() < 1e-15);
    // The via point at t = 3.6445 s lies on the grid (sample 3,644.5 is not, 1.199 is: 1,199).
    let via1 = [0.4829, -0.3735, -0.7981, 0.6299, -0.9245, 0.2621];
    for (j, q) in via1.iter().enumerate() {
        assert!(
            (rows[1199][1 + j] - q).abs() < 1e-9,
            "joint {j}: {}",
            rows[1199][1 + j]
        );
    }
    // The choice keeps the scenario name; a front of another scenario is refused.
    let chosen_doc: Value =
        serde_json::from_str(&std::fs::read_to_string(&chosen).unwrap()).unwrap();
    assert_eq!(chosen_doc["scenario"], "paper");
    let other = dir.join("other.json");
    std::fs::write(&other, FRONT.replace("\"paper\"", "\"arm3-demo\"")).unwrap();
    let (ok, _, err) = run(&["export", other.to_str().unwrap(), "--index", "1"]);
    assert!(
        !ok && err.contains("arm3-demo") && err.contains("--scenario"),
        "{err}"
    );
    // Index and method are exclusive; a front of several entries needs one of them.
    let (ok, _, err) = run(&[
        "export",
        front.to_str().unwrap(),
        "--index",
        "0",
        "--method",
        "knee",
    ]);
    assert!(!ok && err.contains("either --index or --method"), "{err}");
    let (ok, _, err) = run(&["export", front.to_str().unwrap()]);
    assert!(!ok && err.contains("--method or --index"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_from_times_to_json_and_stdout() {
    let dir = temp_dir("export");
    let json = dir.join("e.json");
    let times = "0,1.3,2.4,5.3,8.4,10.4";
    let (ok, _, err) = run(&[
        "export",
        "--times",
        times,
        "--rate",
        "10",
        "--out",
        json.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["t"].as_array().unwrap().len(), 105);
    assert_eq!(v["rate_hz"], 10.0);
    // Via point 3 at t = 5.3 s is sample 53.
    let q53: Vec<f64> = v["q"][53]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let via3 = [-0.5872, 0.1770, 1.0702, 0.1995, 0.2189, 1.1091];
    for (a, b) in q53.iter().zip(via3) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let (ok, out, err) = run(&["export", "--dt", "1.3,1.1,2.9,3.1,2", "--rate", "1"]);
    assert!(ok, "{err}");
    assert_eq!(out.lines().count(), 1 + 11 + 1, "{out}");
    let (ok, _, err) = run(&["export", "--times", times, "--rate", "0"]);
    assert!(!ok && err.contains("rate"), "{err}");
    let (ok, _, err) = run(&[
        "export",
        "--times",
        times,
        "--out",
        dir.join("x.txt").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains(".csv or .json"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_writes_every_picture_and_the_report() {
    let dir = temp_dir("plan");
    let d = dir.to_str().unwrap();
    let small = [
        "--population",
        "24",
        "--iterations",
        "8",
        "--archive",
        "20",
        "--backend",
        "cpu",
    ];
    let mut args = vec![
        "plan",
        "--compare",
        "--seeds",
        "2",
        "--report",
        "--svg",
        "--out",
        d,
    ];
    args.extend(small);
    let (ok, out, err) = run(&args);
    assert!(ok, "{err}");
    let pictures = [
        "front",
        "convergence",
        "joints_knee",
        "torques_knee",
        "arm_knee",
        "joint2_compare",
    ];
    let mut expected: Vec<String> = [
        "front.json",
        "front.csv",
        "history.csv",
        "arm_knee.gif",
        "REPORT.md",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for p in pictures {
        expected.push(format!("{p}.png"));
        expected.push(format!("{p}.svg"));
    }
    for name in &expected {
        let len = std::fs::metadata(dir.join(name))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 200, "{name}: {len} bytes");
        assert!(
            out.contains(name.as_str()),
            "the summary names {name}: {out}"
        );
    }
    let png = std::fs::read(dir.join("front.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(
        &std::fs::read(dir.join("arm_knee.gif")).unwrap()[..6],
        b"GIF89a"
    );
    assert!(
        std::fs::read_to_string(dir.join("front.svg"))
            .unwrap()
            .contains("<svg")
    );
    let md = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for want in [
        "| improved | 2 | 1, 2 |",
        "| traditional | 2 | 1, 2 |",
        "## Table 4",
        "## Table 5",
        "## Errata",
    ] {
        assert!(md.contains(want), "REPORT.md lacks {want:?}");
    }

    // Without pictures: only the three front files.
    let bare = temp_dir("plan-bare");
    let mut args = vec!["plan", "--no-plots", "--out", bare.to_str().unwrap()];
    args.extend(small);
    let (ok, _, err) = run(&args);
    assert!(ok, "{err}");
    let mut names: Vec<String> = std::fs::read_dir(&bare)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "archive.csv",
            "archive.json",
            "front.csv",
            "front.json",
            "history.csv"
        ]
    );
    let (ok, _, err) = run(&["plan", "--problem", "zdt1", "--report"]);
    assert!(!ok && err.contains("--report"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&bare).unwrap();
}
