//! `plan` interrupted, checkpointed, killed, resumed and warm-started: SIGINT ends a long run
//! within seconds with its outputs; a resumed run's files equal the uninterrupted run's bit for
//! bit (refined and paper method, interrupted in the swarm and in the refinement); checkpoints
//! of another run and damaged checkpoints are refused; `--init` starts from an earlier front.

mod cli_support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// The paper scenario, 20 particles, front of 10, seed 1, CPU, no pictures, into `dir`.
fn small(dir: &Path) -> Vec<String> {
    [
        "plan",
        "--population",
        "20",
        "--archive",
        "10",
        "--no-plots",
        "--backend",
        "cpu",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([dir.display().to_string()])
    .collect()
}

/// Runs `plan` with `env` (2 evaluator threads unless it says otherwise).
fn plan(args: &[String], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args(args)
        .env("RAYON_NUM_THREADS", "2")
        .envs(env.iter().copied())
        .output()
        .expect("binary starts")
}

fn with(base: &[String], extra: &[&str]) -> Vec<String> {
    base.iter()
        .cloned()
        .chain(extra.iter().map(|s| s.to_string()))
        .collect()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn front_json(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("front.json")).expect("front.json written");
    serde_json::from_str(&text).expect("front.json parses")
}

/// What must be equal bit for bit between a resumed and an uninterrupted run: the front (dt,
/// times, objectives, ratios, feasibility), the evaluations, the hypervolume, the refinement's
/// counts, and the whole history and archive files.
fn result_of(dir: &Path) -> (Value, Value, Value, Value, String, String) {
    let f = front_json(dir);
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    (
        f["front"].clone(),
        f["evaluations"].clone(),
        f["hypervolume"].clone(),
        f["refinement"].clone(),
        read("history.csv"),
        read("archive.csv"),
    )
}

/// Stops `base` (with a checkpoint) after generation `at`, checks the interrupted outputs and
/// the checkpoint's generation, resumes it, and checks the result against `reference`'s.
fn interrupt_and_resume(base: &[String], at: usize, reference: &Path, name: &str) -> Value {
    let dir = cli_support::temp_dir(name);
    let ck = dir.with_extension("ck.json");
    let _ = std::fs::remove_file(&ck);
    let mut args = base.to_vec();
    let out_at = args.iter().position(|a| a == "--out").unwrap() + 1;
    args[out_at] = dir.display().to_string();
    let ck_s = ck.display().to_string();
    let stopped = plan(
        &with(&args, &["--checkpoint", &ck_s, "--checkpoint-every", "4"]),
        &[("TRAJSWARM_INTERRUPT_AT", &at.to_string())],
    );
    assert_eq!(stopped.status.code(), Some(130), "{}", stderr(&stopped));
    assert!(
        stderr(&stopped).contains("--resume"),
        "{}",
        stderr(&stopped)
    );
    let f = front_json(&dir);
    assert_eq!(f["interrupted"], Value::Bool(true));
    assert!(!f["front"].as_array().unwrap().is_empty());
    let checkpoint: Value = serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
    assert_eq!(checkpoint["generation"], Value::from(at));
    // on another number of threads: the result does not depend on it
    let resumed = plan(
        &with(&args, &["--resume", &ck_s]),
        &[("RAYON_NUM_THREADS", "1")],
    );
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let f = front_json(&dir);
    assert_eq!(f.get("interrupted"), None);
    assert_eq!(f["resumed_from"], Value::String(ck_s));
    assert!(
        result_of(&dir) == result_of(reference),
        "{name}: the resumed run differs"
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&ck);
    checkpoint
}

/// Interrupted in the swarm, in the refinement and in its polish (refined method), and in the
/// paper's method:
/// each resumed run ends with the uninterrupted run's front, history and archive, bit for bit.
#[test]
fn a_resumed_run_equals_the_uninterrupted_one() {
    // refined: 20 × (29 + 1) swarm evaluations (share 0.3 of 2,000), then refinement rounds
    let refined_dir = cli_support::temp_dir("resume-refined-whole");
    let refined = with(&small(&refined_dir), &["--budget", "2000"]);
    let whole = plan(&refined, &[]);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let generations = front_json(&refined_dir)["refinement"]["rounds"]
        .as_u64()
        .unwrap()
        + 29;
    assert!(generations >= 33, "{generations} generations");
    let swarm = interrupt_and_resume(&refined, 11, &refined_dir, "resume-refined-swarm");
    assert_eq!(swarm["state"]["members"], Value::Array(Vec::new()));
    let refining = interrupt_and_resume(&refined, 31, &refined_dir, "resume-refined-refining");
    assert!(
        !refining["state"]["members"].as_array().unwrap().is_empty(),
        "the checkpoint of generation 31 is in the refinement"
    );
    let polishing = interrupt_and_resume(
        &refined,
        generations as usize - 2,
        &refined_dir,
        "resume-refined-polishing",
    );
    assert_eq!(
        polishing["state"]["polished"],
        Value::Bool(true),
        "the checkpoint of the last generation but two is in the polish"
    );
    // the paper's method
    let paper_dir = cli_support::temp_dir("resume-paper-whole");
    let paper = with(&small(&paper_dir), &["--paper", "--iterations", "15"]);
    let whole = plan(&paper, &[]);
    assert!(whole.status.success(), "{}", stderr(&whole));
    interrupt_and_resume(&paper, 7, &paper_dir, "resume-paper");
    for d in [refined_dir, paper_dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}

fn spawn(args: &[String]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts")
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {name}");
}

/// Waits at most `limit` for the child to exit; its status, or `None` (then it is killed).
fn wait_at_most(child: &mut Child, limit: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(status) = child.try_wait().unwrap() {
            return Some(status);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// SIGINT 2 s into a run of millions of evaluations: it exits within 5 s with status 130, a
/// parseable front.json marked interrupted, and a checkpoint that resumes it.
#[cfg(unix)]
#[test]
fn sigint_ends_a_long_run_within_seconds_with_its_outputs() {
    let dir = cli_support::temp_dir("sigint");
    let ck = dir.with_extension("ck.json");
    let ck_s = ck.display().to_string();
    let args = with(
        &small(&dir),
        &["--budget", "5000000", "--checkpoint", &ck_s],
    );
    let mut child = spawn(&args);
    std::thread::sleep(Duration::from_secs(2));
    signal(&child, "-INT");
    let sent = Instant::now();
    let status = wait_at_most(&mut child, Duration::from_secs(5)).expect("exits within 5 s");
    let waited = sent.elapsed();
    assert_eq!(status.code(), Some(130), "after {waited:?}");
    let f = front_json(&dir);
    assert_eq!(f["interrupted"], Value::Bool(true));
    let evaluations = f["evaluations"].as_u64().unwrap();
    assert!((20..5_000_000).contains(&evaluations), "{evaluations}");
    assert!(!f["front"].as_array().unwrap().is_empty());
    let checkpoint: Value = serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
    assert_eq!(checkpoint["evaluations"].as_u64(), Some(evaluations));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&ck);
}

/// SIGTERM works as SIGINT; a second signal ends the run at once, still with status 130.
#[cfg(unix)]
#[test]
fn sigterm_stops_and_a_second_signal_aborts() {
    let dir = cli_support::temp_dir("sigterm");
    let args = with(&small(&dir), &["--budget", "5000000"]);
    let mut child = spawn(&args);
    std::thread::sleep(Duration::from_millis(1500));
    signal(&child, "-TERM");
    let status = wait_at_most(&mut child, Duration::from_secs(5)).expect("exits within 5 s");
    assert_eq!(status.code(), Some(130));
    assert_eq!(front_json(&dir)["interrupted"], Value::Bool(true));
    let mut child = spawn(&args);
    std::thread::sleep(Duration::from_millis(1500));
    signal(&child, "-INT");
    signal(&child, "-INT");
    let status = wait_at_most(&mut child, Duration::from_secs(5)).expect("exits within 5 s");
    assert_eq!(status.code(), Some(130));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run killed (SIGKILL) after its first checkpoints, resumed from the last one, ends as the
/// run never stopped.
#[cfg(unix)]
#[test]
fn a_killed_run_resumes_from_its_last_checkpoint() {
    let reference = cli_support::temp_dir("killed-whole");
    let base = with(&small(&reference), &["--budget", "12000"]);
    let whole = plan(&base, &[]);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let dir = cli_support::temp_dir("killed");
    let ck = dir.with_extension("ck.json");
    let _ = std::fs::remove_file(&ck);
    let ck_s = ck.display().to_string();
    let mut args = base.clone();
    let out_at = args.iter().position(|a| a == "--out").unwrap() + 1;
    args[out_at] = dir.display().to_string();
    let mut child = spawn(&with(
        &args,
        &["--checkpoint", &ck_s, "--checkpoint-every", "3"],
    ));
    let start = Instant::now();
    while !ck.exists() && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(100));
    signal(&child, "-KILL");
    let _ = child.wait();
    let resumed = plan(&with(&args, &["--resume", &ck_s]), &[]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert!(
        result_of(&dir) == result_of(&reference),
        "the resumed run differs"
    );
    for d in [dir, reference] {
        let _ = std::fs::remove_dir_all(d);
    }
    let _ = std::fs::remove_file(&ck);
}

/// A checkpoint written by one run, and the options to resume it with.
fn checkpoint_of(name: &str) -> (PathBuf, Vec<String>, PathBuf) {
    let dir = cli_support::temp_dir(name);
    let ck = dir.with_extension("ck.json");
    let args = with(&small(&dir), &["--budget", "1000"]);
    let ck_s = ck.display().to_string();
    let o = plan(
        &with(&args, &["--checkpoint", &ck_s]),
        &[("TRAJSWARM_INTERRUPT_AT", "5")],
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    (ck, args, dir)
}

fn refused(args: &[String], expected: &[&str]) {
    let o = plan(args, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expected {
        assert!(err.contains(e), "{e:?} not in: {err}");
    }
}

/// Resuming with another seed, budget, method or scenario is refused, naming what differs.
#[test]
fn a_checkpoint_of_another_run_is_refused() {
    let (ck, args, dir) = checkpoint_of("other-run");
    let ck_s = ck.display().to_string();
    let resume = with(&args, &["--resume", &ck_s]);
    refused(
        &with(&resume, &["--seed", "4"]),
        &[&ck_s, "plan.swarm.seed is 1 there and 4 here"],
    );
    let base = small(&dir);
    refused(
        &with(&base, &["--budget", "1200", "--resume", &ck_s]),
        &["plan.budget is 1000 there and 1200 here"],
    );
    refused(
        &with(&base, &["--paper", "--resume", &ck_s]),
        &["the checkpoint is of another run: plan."],
    );
    // the paper scenario with its first via point moved
    let scenario = dir.with_extension("moved.toml");
    let (ok, text, err) = cli_support::run(&["scenario", "show"], "");
    assert!(ok, "{err}");
    std::fs::write(&scenario, shift_first_via(&text)).unwrap();
    let mut other = vec!["plan".to_string(), scenario.display().to_string()];
    other.extend(resume[1..].iter().cloned());
    refused(&other, &["problem.via"]);
    let _ = std::fs::remove_dir_all(&dir);
    for f in [ck, scenario] {
        let _ = std::fs::remove_file(f);
    }
}

/// The scenario TOML with the first joint angle of the first via point changed by 0.01 rad.
fn shift_first_via(text: &str) -> String {
    let start = text.find("joints = [").expect("a joints table") + "joints = [".len();
    let rest = &text[start..];
    let open = rest.find('[').unwrap() + 1;
    let end = open + rest[open..].find([',', ']']).unwrap();
    let value: f64 = rest[open..end].trim().parse().unwrap();
    format!("{}{}{}", &text[..start + open], value + 0.01, &rest[end..])
}

/// Damaged checkpoints (truncated, a digit changed, not a checkpoint, empty, missing) are
/// refused with the file named, exit status 1 and no panic.
#[test]
fn damaged_checkpoints_are_refused() {
    let (ck, args, dir) = checkpoint_of("damaged");
    let text = std::fs::read_to_string(&ck).unwrap();
    let bad = dir.with_extension("bad.json");
    let bad_s = bad.display().to_string();
    let resume = with(&args, &["--resume", &bad_s]);
    std::fs::write(&bad, &text[..text.len() / 2]).unwrap();
    refused(&resume, &[&bad_s, "truncated"]);
    // the last digit of a velocity changed: still a valid checkpoint, but the checksum fails
    let vel = text.find("\"vel\":[").unwrap();
    let at = vel + text[vel..].find([',', ']']).unwrap() - 1;
    let digit = text.as_bytes()[at];
    let mut changed = text.clone().into_bytes();
    changed[at] = if digit == b'1' { b'2' } else { b'1' };
    std::fs::write(&bad, &changed).unwrap();
    refused(&resume, &[&bad_s, "checksum"]);
    std::fs::write(&bad, r#"{"front": []}"#).unwrap();
    refused(&resume, &[&bad_s, "format"]);
    std::fs::write(&bad, text.replace("\"version\":1", "\"version\":99")).unwrap();
    refused(&resume, &[&bad_s, "version"]);
    std::fs::write(&bad, "").unwrap();
    refused(&resume, &[&bad_s]);
    let _ = std::fs::remove_file(&bad);
    refused(&resume, &[&bad_s]);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&ck);
}

/// `--init` with an earlier front of the same scenario: at a small budget the front's
/// hypervolume is at least the cold start's. A front of another dimension is refused, naming
/// the file.
#[test]
fn init_warm_starts_from_an_earlier_front() {
    let earlier = cli_support::temp_dir("init-earlier");
    let o = plan(&with(&small(&earlier), &["--budget", "6000"]), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let hv = |dir: &Path| front_json(dir)["hypervolume"].as_f64().unwrap();
    let cold_dir = cli_support::temp_dir("init-cold");
    let cold = with(&small(&cold_dir), &["--budget", "400", "--seed", "9"]);
    assert!(plan(&cold, &[]).status.success());
    let warm_dir = cli_support::temp_dir("init-warm");
    let front = earlier.join("front.json").display().to_string();
    let warm = with(
        &small(&warm_dir),
        &["--budget", "400", "--seed", "9", "--init", &front],
    );
    let o = plan(&warm, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        front_json(&warm_dir)["initial_front"],
        Value::String(front.clone())
    );
    let (h_cold, h_warm, h_earlier) = (hv(&cold_dir), hv(&warm_dir), hv(&earlier));
    assert!(
        h_warm >= h_cold && h_warm >= 0.98 * h_earlier,
        "warm {h_warm}, cold {h_cold}, earlier {h_earlier}"
    );
    // a front of three intervals for the paper scenario's six
    let wrong = warm_dir.with_extension("wrong.json");
    std::fs::write(&wrong, r#"{"front":[{"dt":[1,2,3],"objectives":[6,1,1]}]}"#).unwrap();
    let wrong_s = wrong.display().to_string();
    refused(
        &with(&small(&warm_dir), &["--budget", "400", "--init", &wrong_s]),
        &[&wrong_s, "decision variables"],
    );
    let _ = std::fs::remove_file(&wrong);
    for d in [earlier, cold_dir, warm_dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The `(iteration, evaluations)` of every record of a `--log` file.
fn log_records(path: &Path) -> Vec<(u64, u64)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap();
            (
                v["iteration"].as_u64().unwrap(),
                v["evaluations"].as_u64().unwrap(),
            )
        })
        .collect()
}

/// A resumed run's `--log` continues the interrupted run's: the records up to the checkpoint
/// are kept, those the interrupted run wrote after it are dropped, and the whole log lists the
/// uninterrupted run's generations once each.
#[test]
fn a_resumed_log_continues_from_the_checkpoint() {
    let reference = cli_support::temp_dir("log-whole");
    let whole_log = reference.with_extension("log.jsonl");
    let base = with(&small(&reference), &["--budget", "6000"]);
    let whole = plan(
        &with(&base, &["--log", &whole_log.display().to_string()]),
        &[],
    );
    assert!(whole.status.success(), "{}", stderr(&whole));
    let dir = cli_support::temp_dir("log-resumed");
    let (ck, log) = (
        dir.with_extension("ck.json"),
        dir.with_extension("log.jsonl"),
    );
    let early = dir.with_extension("ck4.json");
    let mut args = base.clone();
    let out_at = args.iter().position(|a| a == "--out").unwrap() + 1;
    args[out_at] = dir.display().to_string();
    let args = with(
        &args,
        &[
            "--log",
            &log.display().to_string(),
            "--checkpoint",
            &ck.display().to_string(),
        ],
    );
    // stopped at 4 (checkpoint 4), resumed and stopped at 8: the log reaches 8
    let stop = |at: &str, extra: &[&str]| {
        let o = plan(&with(&args, extra), &[("TRAJSWARM_INTERRUPT_AT", at)]);
        assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    };
    stop("4", &[]);
    std::fs::copy(&ck, &early).unwrap();
    let early_s = early.display().to_string();
    stop("8", &["--resume", &early_s]);
    assert_eq!(log_records(&log).last().unwrap().0, 8);
    // resumed from generation 4 again: 5..8 are written once, by this run
    let resumed = plan(&with(&args, &["--resume", &early_s]), &[]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(log_records(&log), log_records(&whole_log));
    for f in [&ck, &log, &early, &whole_log] {
        let _ = std::fs::remove_file(f);
    }
    for d in [dir, reference] {
        let _ = std::fs::remove_dir_all(d);
    }
}
