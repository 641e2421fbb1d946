//! `trajswarm plan A.toml B.toml …` and `plan --scenarios DIR`: one folder per scenario with
//! the files a single `plan` writes (its front and archive the same, byte for byte), a
//! `summary.csv` naming every scenario (a bad one among them, reported, without stopping the
//! others, and a non-zero exit), clashing names suffixed, and an interrupt that writes what
//! was planned and exits 130.

mod cli_support;

use std::path::{Path, PathBuf};

use cli_support::{run, run_with_env, temp_dir};

/// A small run: 20 particles, a 10-member front, 600 evaluations, no pictures.
const SMALL: [&str; 7] = [
    "--population",
    "20",
    "--archive",
    "10",
    "--budget",
    "600",
    "--no-plots",
];

fn shipped(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
        .display()
        .to_string()
}

fn plan(files: &[&str], extra: &[&str], out: &Path) -> Vec<String> {
    let mut args = vec!["plan".to_string()];
    args.extend(files.iter().map(|s| s.to_string()));
    args.extend(SMALL.iter().chain(extra).map(|s| s.to_string()));
    args.extend(["--out".into(), out.display().to_string()]);
    args
}

fn read(path: PathBuf) -> String {
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn three_scenarios_one_bad_give_two_folders_a_summary_and_a_failure() {
    let dir = temp_dir("plan-many");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"bad\"\n[via]\njoints = \"not a list\"\n").unwrap();
    let out = dir.join("out");
    let (ur5, z1) = (shipped("ur5.toml"), shipped("z1.toml"));
    let args = plan(&[&ur5, bad.to_str().unwrap(), &z1], &[], &out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (ok, stdout, stderr) = run(&args, "");
    assert!(!ok, "a bad scenario must fail the run: {stdout}\n{stderr}");
    assert!(stderr.contains("bad"), "{stderr}");

    let summary = read(out.join("summary.csv"));
    let lines: Vec<&str> = summary.lines().collect();
    assert_eq!(lines.len(), 4, "{summary}");
    assert!(lines[0].starts_with("name,status,front_size,feasible,min_s1,knee_s1"));
    assert!(lines[1].starts_with("ur5-pick-place,ok,10,"), "{summary}");
    assert!(lines[2].starts_with("bad,failed,"), "{summary}");
    assert!(lines[3].starts_with("z1-sweep,ok,10,"), "{summary}");
    assert!(!out.join("bad").exists());

    // each folder holds what `plan SCENARIO` alone writes: the same front and archive
    for (file, name) in [(&ur5, "ur5-pick-place"), (&z1, "z1-sweep")] {
        let single = dir.join(format!("single-{name}"));
        let args = plan(&[file], &[], &single);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, _, stderr) = run(&args, "");
        assert!(ok, "{stderr}");
        let many = out.join(name);
        for f in ["front.csv", "archive.csv", "history.csv", "archive.json"] {
            assert_eq!(read(many.join(f)), read(single.join(f)), "{name}/{f}");
        }
        let json: serde_json::Value = serde_json::from_str(&read(many.join("front.json"))).unwrap();
        assert_eq!(json["scenario"], name);
        assert_eq!(json["front_size"], 10);
    }
}

#[test]
fn clashing_names_get_suffixes_and_an_interrupt_writes_the_fronts_so_far() {
    let dir = temp_dir("plan-many-dir");
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    let paper = std::fs::read_to_string(shipped("paper.toml")).unwrap();
    for f in ["a.toml", "b.toml"] {
        std::fs::write(scenarios.join(f), &paper).unwrap();
    }
    std::fs::write(scenarios.join("notes.txt"), "not a scenario").unwrap();
    let out = dir.join("out");
    let sdir = scenarios.display().to_string();
    let args = plan(&[], &["--scenarios", &sdir], &out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (ok, stdout, stderr) = run(&args, "");
    assert!(ok, "{stdout}\n{stderr}");
    let summary = read(out.join("summary.csv"));
    assert!(
        summary.contains("\npaper,ok,") && summary.contains("\npaper-2,ok,"),
        "{summary}"
    );
    assert_eq!(
        read(out.join("paper").join("front.csv")),
        read(out.join("paper-2").join("front.csv"))
    );

    // a signal during generation 2: every run stops there, its outputs are written, exit 130
    let stopped = dir.join("stopped");
    let args = plan(&[], &["--scenarios", &sdir], &stopped);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args(&args)
        .env("TRAJSWARM_INTERRUPT_AT", "2")
        .output()
        .unwrap()
        .status;
    assert_eq!(status.code(), Some(130));
    let summary = read(stopped.join("summary.csv"));
    assert!(summary.contains("\npaper,interrupted,"), "{summary}");
    let json: serde_json::Value =
        serde_json::from_str(&read(stopped.join("paper-2").join("front.json"))).unwrap();
    assert_eq!(json["interrupted"], true);
    assert_eq!(json["evaluations"], 60);

    // options of one run are refused, naming the option
    let args = plan(
        &[],
        &["--scenarios", &sdir, "--checkpoint", "ck.json"],
        &out,
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (ok, _, stderr) = run_with_env(&args, "", &[]);
    assert!(!ok && stderr.contains("--checkpoint"), "{stderr}");
}
