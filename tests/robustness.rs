//! Nothing lost, nothing torn, nothing silently wrong (issue 14): atomic output folders under
//! kills, checks before computing, progress without a terminal, and one test per row of the
//! issue's table of failures.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod cli_support;
use cli_support::run;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trajswarm-robust-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The arguments as `&str`s.
fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// A small paper-scenario plan into `dir` (pictures on, CPU backend).
fn small_plan(dir: &Path, seed: &str, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "plan",
        "--population",
        "16",
        "--iterations",
        "4",
        "--archive",
        "10",
        "--backend",
        "cpu",
        "--seed",
        seed,
        "--out",
        dir.to_str().unwrap(),
        // the paper's method: these runs check outputs and progress per generation, not the
        // refined search
        "--paper",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

/// The files of a folder by name (hidden temporary names of a killed run excluded, and
/// returned apart).
fn snapshot(dir: &Path) -> (BTreeMap<String, Vec<u8>>, Vec<String>) {
    let mut files = BTreeMap::new();
    let mut hidden = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(".trajswarm-tmp-") {
            hidden.push(name);
        } else {
            files.insert(name, std::fs::read(e.path()).unwrap());
        }
    }
    (files, hidden)
}

/// front.json without what differs between two runs of the same seed (wall time) or between
/// its two writes in one run (the list of files, complete only after the pictures).
fn comparable_front(bytes: &[u8]) -> Value {
    let mut v: Value = serde_json::from_slice(bytes).expect("front.json parses");
    let map = v.as_object_mut().unwrap();
    map.remove("timing");
    map.remove("files");
    v
}

fn same_file(name: &str, a: &[u8], b: &[u8]) -> bool {
    if name == "front.json" {
        comparable_front(a) == comparable_front(b)
    } else {
        a == b
    }
}

/// Kills `plan` at pseudo-random moments while it writes into a folder holding an earlier
/// run's complete outputs (with a REPORT.md the new run does not write). Afterwards every file
/// is the old complete one or the new complete one, REPORT.md is the old one or gone, and a
/// rerun cleans up the killed run's temporary files.
#[test]
fn a_killed_plan_leaves_old_or_new_complete_files() {
    let root = temp_dir("kill");
    let (old_dir, new_dir) = (root.join("old"), root.join("new"));
    let old_args = small_plan(&old_dir, "1", &["--report"]);
    let new_args = small_plan(&new_dir, "2", &[]);
    assert!(run(&args(&old_args), "").0);
    let started = Instant::now();
    assert!(run(&args(&new_args), "").0);
    let full = started.elapsed();
    let (old, _) = snapshot(&old_dir);
    let (new, _) = snapshot(&new_dir);
    assert!(old.contains_key("REPORT.md") && !new.contains_key("REPORT.md"));
    // A second run of the same seed gives the same files (so "new complete" is well defined).
    assert!(run(&args(&new_args), "").0);
    let (again, _) = snapshot(&new_dir);
    for (name, bytes) in &again {
        assert!(
            same_file(name, bytes, &new[name]),
            "{name} differs between runs"
        );
    }

    let work = root.join("work");
    let work_args = small_plan(&work, "2", &[]);
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut outcomes = BTreeMap::new();
    for trial in 0..12 {
        let _ = std::fs::remove_dir_all(&work);
        std::fs::create_dir_all(&work).unwrap();
        for (name, bytes) in &old {
            std::fs::write(work.join(name), bytes).unwrap();
        }
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let at = full.mul_f64((state >> 11) as f64 / (1u64 << 53) as f64 * 1.2);
        let mut child = Command::new(env!("CARGO_BIN_EXE_trajswarm"))
            .args(args(&work_args))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(at);
        let _ = child.kill();
        let status = child.wait().unwrap();
        let (files, _hidden) = snapshot(&work);
        let mut kinds = (0, 0);
        for (name, bytes) in &files {
            let is_old = old.get(name).is_some_and(|o| same_file(name, bytes, o));
            let is_new = new.get(name).is_some_and(|n| same_file(name, bytes, n));
            assert!(
                is_old || is_new,
                "trial {trial} (killed after {at:?}): {name} is neither the old nor the new file"
            );
            kinds.0 += usize::from(is_old && !is_new);
            kinds.1 += usize::from(is_new && !is_old);
        }
        for name in new.keys() {
            assert!(
                files.contains_key(name),
                "trial {trial}: {name} is missing (neither old nor new)"
            );
        }
        outcomes.insert(trial, (status.success(), kinds));
    }
    eprintln!("kill outcomes (finished, (old-only, new-only) files): {outcomes:?}");
    // Some kills landed while the run was writing (before it finished).
    assert!(outcomes.values().any(|o| !o.0), "{outcomes:?}");
    // A complete rerun leaves exactly the new files and no temporary ones.
    assert!(run(&args(&work_args), "").0);
    let (files, hidden) = snapshot(&work);
    assert!(hidden.is_empty(), "{hidden:?}");
    assert_eq!(
        files.keys().collect::<Vec<_>>(),
        new.keys().collect::<Vec<_>>()
    );
    let front: Value = serde_json::from_slice(&files["front.json"]).unwrap();
    let listed: Vec<String> = serde_json::from_value(front["files"].clone()).unwrap();
    let mut listed_sorted = listed.clone();
    listed_sorted.sort();
    assert_eq!(
        listed_sorted,
        files.keys().cloned().collect::<Vec<_>>(),
        "front.json lists its run's files"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

/// A rerun with fewer outputs removes the earlier run's pictures and REPORT.md.
#[test]
fn a_rerun_with_fewer_outputs_leaves_one_run() {
    let dir = temp_dir("fewer");
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let full = small_plan(&dir, "1", &["--report"]);
    assert!(run(&args(&full), "").0);
    assert!(dir.join("REPORT.md").exists() && dir.join("arm_knee.gif").exists());
    let bare = small_plan(&dir, "1", &["--no-plots"]);
    assert!(run(&args(&bare), "").0);
    let (files, hidden) = snapshot(&dir);
    assert!(hidden.is_empty());
    assert_eq!(
        files.keys().map(String::as_str).collect::<Vec<_>>(),
        [
            "archive.csv",
            "archive.json",
            "front.csv",
            "front.json",
            "history.csv",
            "notes.txt"
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Row "`--out` an existing file or a read-only folder": refused before the optimisation, in
/// well under the time the run would take.
#[test]
fn an_unwritable_out_is_refused_before_computing() {
    let dir = temp_dir("out");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let started = Instant::now();
    let (ok, stdout, stderr) = run(
        &[
            "plan",
            "--population",
            "100000",
            "--iterations",
            "1000",
            "--out",
            file.to_str().unwrap(),
        ],
        "",
    );
    assert!(!ok && stdout.is_empty(), "{stdout}");
    assert!(
        stderr.contains("a-file") && stderr.contains("not a folder"),
        "{stderr}"
    );
    assert!(started.elapsed() < Duration::from_secs(20));
    // Root may write anywhere: the read-only case only means something for other users.
    let readonly = dir.join("ro");
    std::fs::create_dir(&readonly).unwrap();
    use std::os::unix::fs::PermissionsExt;
    let perm = |mode| std::fs::Permissions::from_mode(mode);
    std::fs::set_permissions(&readonly, perm(0o555)).unwrap();
    let probe = std::fs::write(readonly.join("probe"), "x").is_ok();
    if !probe {
        let out = readonly.join("sub");
        let (ok, _, stderr) = run(
            &[
                "plan",
                "--iterations",
                "1000",
                "--out",
                out.to_str().unwrap(),
            ],
            "",
        );
        assert!(!ok && stderr.contains("ro"), "{stderr}");
    }
    std::fs::set_permissions(&readonly, perm(0o755)).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Row "`plan --population 1000000000`": a clear error, not an allocation failure.
#[test]
fn a_huge_population_is_refused_with_a_memory_estimate() {
    let (ok, _, stderr) = run(&["plan", "--population", "1000000000"], "");
    assert!(!ok && stderr.contains("maximum"), "{stderr}");
    let (ok, _, stderr) = run(
        &["plan", "--population", "50000000", "--max-memory", "1"],
        "",
    );
    assert!(
        !ok && stderr.contains("GiB") && stderr.contains("--max-memory"),
        "{stderr}"
    );
}

/// Row "`--compare`, `--seeds` with `--no-plots`": refused, not ignored.
#[test]
fn picture_options_without_pictures_are_refused() {
    for args in [
        &["plan", "--compare", "--no-plots"][..],
        &["plan", "--seeds", "3", "--no-plots"][..],
        &["plan", "--seeds", "0"][..],
    ] {
        let (ok, _, stderr) = run(args, "");
        assert!(!ok, "{args:?} was accepted");
        assert!(
            stderr.contains("--compare") || stderr.contains("--seeds"),
            "{args:?}: {stderr}"
        );
    }
}

/// Progress without a terminal: timed lines on stderr (interval shortened for the test), and
/// `--log` with one parseable record per generation.
#[test]
fn progress_lines_and_the_log() {
    let dir = temp_dir("progress");
    let log = dir.join("run.jsonl");
    let mut args = small_plan(&dir, "3", &["--no-plots", "--log", log.to_str().unwrap()]);
    args[4] = "6".into(); // iterations
    let out = Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args(&args[..])
        .env("TRAJSWARM_PROGRESS_SECONDS", "0")
        .output()
        .unwrap();
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = stderr.lines().filter(|l| l.contains("iteration")).collect();
    assert_eq!(lines.len(), 7, "{stderr}");
    assert!(
        lines[6].contains("iteration 6, 112/112 evaluations")
            && lines[6].contains("ETA")
            && lines[6].contains("HV"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(&log).unwrap();
    let records: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(records.len(), 7);
    for (i, r) in records.iter().enumerate() {
        assert_eq!(r["iteration"], i);
        assert_eq!(r["evaluations"], 16 * (i + 1));
        assert!(r["eta_s"].as_f64().unwrap() >= 0.0);
    }
    // The history file and the log agree on the hypervolume of the last generation.
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let last: Vec<&str> = history.lines().last().unwrap().split(',').collect();
    let hv: f64 = last[5].parse().unwrap();
    assert_eq!(records[6]["hypervolume"].as_f64().unwrap(), hv);
    // Without the shortened interval a short run prints nothing.
    let out = Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args(&args[..])
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The paper scenario with line `from` (a whole `key = …` line, matched at its start)
/// replaced by `to`, written to `dir/name.toml`.
fn scenario_with(dir: &Path, name: &str, key: &str, to: &str) -> PathBuf {
    let paper = trajswarm::scenario::PAPER_TOML;
    let mut found = false;
    let text: Vec<String> = paper
        .lines()
        .map(|l| {
            if !found && l.starts_with(key) {
                found = true;
                to.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(found, "{key} not in the paper scenario");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text.join("\n")).unwrap();
    path
}

/// Every command that loads a scenario refuses it with the same message.
fn refused_everywhere(path: &Path, wants: &[&str]) {
    let p = path.to_str().unwrap();
    let mut messages = Vec::new();
    for args in [
        vec!["scenario", "show", p],
        vec![
            "plan",
            p,
            "--iterations",
            "1",
            "--population",
            "4",
            "--no-plots",
        ],
        vec!["eval", p, "--dt", "1,1,1,1,1"],
        vec!["bench", p, "--sizes", "8"],
    ] {
        let (ok, out, err) = run(&args, "");
        assert!(!ok, "{args:?} accepted {p}: {out}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for want in wants {
            assert!(err.contains(want), "{args:?}: {err:?} lacks {want:?}");
        }
        messages.push(err.lines().next().unwrap_or("").to_string());
    }
    assert!(messages.windows(2).all(|w| w[0] == w[1]), "{messages:?}");
}

/// Rows "`dt = [1e-300, 1e-300]`" (also `[1e-300, 7]`, `[1e-200, 1e-200]`, `[1e-100, 1e-100]`):
/// a load-time error naming `bounds.dt`, not a panic, from every command.
#[test]
fn tiny_interval_bounds_name_bounds_dt() {
    let dir = temp_dir("dt");
    for (i, dt) in [
        "[1e-300, 1e-300]",
        "[1e-300, 7]",
        "[1e-200, 1e-200]",
        "[1e-100, 1e-100]",
    ]
    .iter()
    .enumerate()
    {
        let path = scenario_with(&dir, &format!("dt{i}"), "dt = ", &format!("dt = {dt}"));
        refused_everywhere(&path, &["bounds.dt", "1e-6"]);
    }
    // The smallest and largest allowed bounds load and evaluate to finite numbers.
    let path = scenario_with(&dir, "edge", "dt = ", "dt = [1e-6, 1e6]");
    let (ok, out, err) = run(
        &["eval", path.to_str().unwrap(), "--dt", "1e-6,1,1e6,1,1"],
        "",
    );
    assert!(ok && !out.contains("null"), "{out} {err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Rows "`start_velocity = [1e308, …]`" and "a via point outside the angle limits": errors
/// naming the key, the point and the joint (not a hypervolume reference the user never set).
#[test]
fn impossible_scenarios_name_their_inputs() {
    let dir = temp_dir("names");
    let path = scenario_with(
        &dir,
        "v",
        "start_velocity",
        "start_velocity = [1e308, 0.0, 0.0, 0.0, 0.0, 0.0]",
    );
    refused_everywhere(&path, &["boundary.start_velocity[0]", "limit"]);
    // Joint 2 of via point 1 at 3.5 rad, beyond its 3.1 rad... whatever the limit is.
    let paper = trajswarm::scenario::Scenario::paper();
    let mut via = paper.via.clone();
    via[1][1] = paper.limits.angle_upper[1] + 0.4;
    let rows: Vec<String> = via
        .iter()
        .map(|r| {
            format!(
                "[{}]",
                r.iter()
                    .map(|v| format!("{v:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let text = trajswarm::scenario::PAPER_TOML.to_string();
    let start = text.find("joints = [").unwrap();
    let end = start + text[start..].find("\n]").unwrap() + 2;
    let replaced = format!(
        "{}joints = [{}]{}",
        &text[..start],
        rows.join(", "),
        &text[end..]
    );
    let path = dir.join("via.toml");
    std::fs::write(&path, replaced).unwrap();
    refused_everywhere(
        &path,
        &["via[1][1]", "joint 2 of via point 1", "angle limit"],
    );
    // A missing robot file says it is the robot file.
    let path = scenario_with(&dir, "robot", "preset = ", "file = \"nope.toml\"");
    refused_everywhere(&path, &["robot file", "nope.toml"]);
    let (ok, _, err) = run(&["fk", "--robot", "nope.toml"], "");
    assert!(!ok && err.contains("robot file nope.toml"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Rows "`scenario show FILE` accepts files that `plan` rejects" and "`torque_samples =
/// 1000000000`": every command refuses the same files.
#[test]
fn every_command_refuses_the_same_files() {
    let dir = temp_dir("same");
    for (name, key, line, wants) in [
        (
            "pop0",
            "population",
            "population = 0",
            &["optimizer.population"][..],
        ),
        (
            "popbig",
            "population",
            "population = 1000000000",
            &["optimizer.population", "maximum"][..],
        ),
        ("seed", "seed", "seed = nan", &["optimizer"][..]),
        (
            "unknown",
            "seed",
            "seed = 1\nfoo = 2",
            &["optimizer", "foo"][..],
        ),
        (
            "samples",
            "torque_samples",
            "torque_samples = 1000000000",
            &["evaluation.torque_samples", "maximum of 100000"][..],
        ),
    ] {
        let path = scenario_with(&dir, name, key, line);
        refused_everywhere(&path, wants);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Whether a failed `--backend gpu` run's `stderr` says only that no GPU can run here, so the
/// test skips its GPU half: no adapter found, or a build without the `gpu` feature. Any other
/// GPU error (every one starts "GPU backend:") is the test's failure, and with
/// `TRAJSWARM_REQUIRE_GPU=1` (CI, as for the GPU tests in `tests/gpu_support`) a missing
/// adapter is a failure too.
fn no_gpu_here(stderr: &str) -> bool {
    if !cfg!(feature = "gpu") {
        return stderr.contains("this build has no GPU backend");
    }
    let absent = stderr.contains("no GPU adapter found");
    let required = std::env::var("TRAJSWARM_REQUIRE_GPU").is_ok_and(|v| v == "1");
    assert!(
        !(absent && required),
        "TRAJSWARM_REQUIRE_GPU=1 but no GPU adapter: {stderr}"
    );
    if absent {
        eprintln!("GPU half skipped: {stderr}");
    }
    absent
}

#[test]
fn only_a_missing_gpu_skips_a_gpu_half() {
    let required = std::env::var("TRAJSWARM_REQUIRE_GPU").is_ok_and(|v| v == "1");
    assert!(!no_gpu_here(
        "error: GPU backend: device lost while evaluating the swarm"
    ));
    if cfg!(feature = "gpu") && !required {
        assert!(no_gpu_here(
            "error: GPU backend: no GPU adapter found (no adapter); install a Vulkan driver"
        ));
    }
}

/// Rows "`rne` with `qd = [1e200, …]`" and "`eval` with a via coordinate of 1e308": an error
/// for the line and exit 1, never `null`, never `feasible: true`; on every backend.
#[test]
fn overflowing_lines_get_errors_not_nulls() {
    let (ok, out, _) = run(
        &["rne"],
        "{\"q\":[0,0,0,0,0,0],\"qd\":[1e200,0,0,0,0,0],\"qdd\":[0,0,0,0,0,0]}\n{\"q\":[0,0,0,0,0,0],\"qd\":[0,0,0,0,0,0],\"qdd\":[0,0,0,0,0,0]}\n",
    );
    let lines: Vec<&str> = out.lines().collect();
    assert!(!ok && lines.len() == 2, "{out}");
    assert!(
        lines[0].contains("error") && lines[0].contains("tau"),
        "{out}"
    );
    assert!(
        lines[1].starts_with("{\"tau\"") && !out.contains("null"),
        "{out}"
    );
    let zero = "[0,0,0,0,0,0]";
    let huge_via = format!(
        "{{\"times\":[0,1,2,3,4,5],\"via\":[[1e308,0,0,0,0,0],{zero},{zero},{zero},{zero},{zero}]}}"
    );
    let big_via = format!(
        "{{\"times\":[0,1,2,3,4,5],\"via\":[[1e150,0,0,0,0,0],{zero},{zero},{zero},{zero},{zero}]}}"
    );
    let input =
        format!("{huge_via}\n{big_via}\n{{\"dt\":[1,1,1,1,1e300]}}\n{{\"dt\":[1,1,1,1,1]}}\n");
    for backend in ["cpu", "gpu"] {
        let (ok, out, err) = run(&["eval", "--backend", backend], &input);
        if backend == "gpu" && out.is_empty() && no_gpu_here(&err) {
            continue;
        }
        let lines: Vec<&str> = out.lines().collect();
        assert!(!ok && lines.len() == 4, "{backend}: {out} {err}");
        assert!(!out.contains("null"), "{backend}: {out}");
        for l in &lines[..2] {
            assert!(
                l.contains("\"error\"") && !l.contains("feasible"),
                "{backend}: {l}"
            );
        }
        assert!(lines[3].contains("\"feasible\":true"), "{backend}: {out}");
    }
}

/// Row "front.json row: objectives from the backend but `feasible` from an f64
/// re-evaluation": front.json, front.csv and the summary show one float64 evaluation per row;
/// on the GPU the reference check is recorded (and counts its disagreements).
#[test]
fn reported_rows_come_from_one_evaluation() {
    for backend in ["cpu", "gpu"] {
        let dir = temp_dir(&format!("rows-{backend}"));
        let mut a = small_plan(&dir, "5", &["--no-plots"]);
        let at = a.iter().position(|s| s == "cpu").unwrap();
        a[at] = backend.into();
        let (ok, stdout, stderr) = run(&args(&a), "");
        if !ok && backend == "gpu" && no_gpu_here(&stderr) {
            continue;
        }
        assert!(ok, "{backend}: {stderr}");
        let front: Value =
            serde_json::from_slice(&std::fs::read(dir.join("front.json")).unwrap()).unwrap();
        let check = &front["reference_check"];
        assert_eq!(check["reported_from"], "cpu (f64)", "{front}");
        assert!(check["feasibility_disagreements"].as_u64().is_some());
        if backend == "cpu" {
            assert_eq!(check["max_objective_rel_diff"], 0.0, "{check}");
        } else {
            assert!(
                check["max_objective_rel_diff"].as_f64().unwrap() > 0.0,
                "{check}"
            );
        }
        let csv = std::fs::read_to_string(dir.join("front.csv")).unwrap();
        let entries = front["front"].as_array().unwrap();
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        assert_eq!(rows.len(), entries.len());
        let mut feasible = 0;
        for (row, e) in rows.iter().zip(entries) {
            let cells: Vec<&str> = row.split(',').collect();
            for k in 0..3 {
                // (serde_json reads floats to within an ulp unless float_roundtrip is on)
                let v: f64 = cells[1 + k].parse().unwrap();
                let j = e["objectives"][k].as_f64().unwrap();
                assert!((v - j).abs() <= 4e-16 * j.abs(), "{backend}: {row} vs {j}");
            }
            assert_eq!(cells[4], e["feasible"].as_bool().unwrap().to_string());
            feasible += usize::from(e["feasible"] == Value::Bool(true));
            let torque: Vec<f64> = serde_json::from_value(e["ratios"]["torque"].clone()).unwrap();
            let ok = torque.iter().all(|r| *r <= 1.0);
            assert!(!(e["feasible"] == Value::Bool(true)) || ok, "{e}");
        }
        assert_eq!(front["feasible_count"], feasible);
        assert!(
            stdout.contains(&format!("{feasible} feasible")),
            "{backend}: summary: {stdout}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
