//! A fuzz suite on stable Rust: `arbitrary`-driven mutations of the paper scenario, of a robot
//! file and of JSON Lines requests to `fk`, `ik`, `rne` and `eval`.
//!
//! Asserted for every case: no panic; a scenario or robot file either loads, and then
//! everything computed from it is finite or an error (the optimiser's evaluation: finite or
//! `+inf`), or is refused with an error; every JSON Lines tool answers one JSON line per
//! non-blank input line, each finite (no `null`) or `{"error": …}`, exit status 1 exactly when
//! a line failed.
//!
//! `TRAJSWARM_FUZZ_CASES` sets the number of cases (default 20,000, split a quarter scenario
//! files, a quarter robot files, half JSON lines), `TRAJSWARM_FUZZ_SEED` the seed (default 1):
//! `TRAJSWARM_FUZZ_CASES=10000000 cargo test --release --test fuzz -- --nocapture`. A panic
//! prints the case that caused it; each one found is kept in [`REGRESSIONS`].

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use arbitrary::Unstructured;
use rand::{RngExt, SeedableRng};
use serde_json::Value;
use trajswarm::problem::Problem;
use trajswarm::robot::{RneWorkspace, RobotModel, fk_end, rne};
use trajswarm::scenario::{PAPER_TOML, Scenario};

/// Values that break naive code.
const NASTY: [&str; 24] = [
    "0",
    "-0.0",
    "-1",
    "1e-300",
    "1e-200",
    "1e-100",
    "1e-7",
    "1e-6",
    "1e6",
    "1e150",
    "1e200",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1000000000",
    "18446744073709551615",
    "3.5",
    "0.5",
    "7",
    "2",
    "\"x\"",
    "[]",
];

/// The least share of mutated robot files that must load [%], so that the checks on loaded
/// models run on enough of them.
const MIN_LOADED_PERCENT: usize = 10;

/// Cases that once failed, kept as regressions (scenario TOML).
const REGRESSIONS: [&str; 0] = [];

fn cases() -> usize {
    std::env::var("TRAJSWARM_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000)
}

fn seed() -> u64 {
    std::env::var("TRAJSWARM_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

/// Random bytes for one case's `Unstructured`.
fn bytes(rng: &mut rand_pcg::Pcg64, n: usize) -> Vec<u8> {
    (0..n).map(|_| rng.random::<u8>()).collect()
}

/// One mutation of a TOML (or any line-based) text, chosen by `u`.
fn mutate(text: &str, u: &mut Unstructured) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let rounds = u.int_in_range(1..=3).unwrap_or(1);
    for _ in 0..rounds {
        let i = u.choose_index(lines.len()).unwrap_or(0);
        match u.int_in_range(0..=6).unwrap_or(0) {
            // Replace one number (or value) of a line by a nasty one.
            0..=2 => {
                let line = &lines[i];
                let spans: Vec<(usize, usize)> = number_spans(line);
                if let Ok(k) = u.choose_index(spans.len().max(1)) {
                    if let Some(&(a, b)) = spans.get(k) {
                        let v = NASTY[u.choose_index(NASTY.len()).unwrap_or(0)];
                        lines[i] = format!("{}{v}{}", &line[..a], &line[b..]);
                    }
                }
            }
            3 => {
                lines.remove(i);
                if lines.is_empty() {
                    lines.push(String::new());
                }
            }
            4 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            5 => {
                let j = u.choose_index(lines.len()).unwrap_or(0);
                lines.swap(i, j);
            }
            _ => {
                let key = [
                    "foo = 1",
                    "population = 3",
                    "seed = -1",
                    "[extra]",
                    "dt = [1, 2, 3]",
                ];
                lines.insert(i, key[u.choose_index(key.len()).unwrap_or(0)].to_string());
            }
        }
    }
    let mut out = lines.join("\n");
    if u.ratio(1, 20).unwrap_or(false) {
        let cut = u.choose_index(out.len().max(1)).unwrap_or(0);
        while !out.is_char_boundary(cut.min(out.len())) {
            out.pop();
        }
        out.truncate(cut.min(out.len()));
    }
    out
}

/// Byte ranges of the numbers (and bare words) of a line, outside comments.
fn number_spans(line: &str) -> Vec<(usize, usize)> {
    let code = line.split('#').next().unwrap_or("");
    let b = code.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_digit() || (c == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b"._+-".contains(&b[i])) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// Loads a mutated scenario and computes from it; panics (caught by the caller) or asserts.
fn check_scenario(text: &str, rng: &mut rand_pcg::Pcg64) {
    let Ok(s) = Scenario::from_toml_str(text, "fuzz", Path::new(".")) else {
        return;
    };
    // Validation in one place: what loads also builds and configures.
    let problem = s.problem().expect("a loaded scenario builds its problem");
    s.optimizer
        .resolved_swarm()
        .expect("a loaded scenario has a valid optimiser table");
    let (lo, hi) = s.dt_bounds;
    let m = problem.n_intervals();
    let mut ws = problem.workspace();
    let (mut o, mut c) = (vec![0.0; 3], vec![0.0; problem.n_constraints()]);
    for k in 0..3 {
        let dt: Vec<f64> = (0..m)
            .map(|_| match k {
                0 => lo,
                1 => hi,
                _ => lo + (hi - lo) * rng.random::<f64>(),
            })
            .collect();
        if let Ok(d) = problem.evaluate_details(&dt) {
            let all = d
                .objectives
                .as_array()
                .into_iter()
                .chain(d.ratios.iter().flatten().copied());
            assert!(all.clone().all(f64::is_finite), "details not finite: {d:?}");
        }
        problem.evaluate(&dt, &mut ws, &mut o, &mut c);
        let finite = o.iter().chain(&c).all(|v| v.is_finite());
        let poisoned = o.iter().chain(&c).all(|v| *v == f64::INFINITY);
        assert!(finite || poisoned, "objectives {o:?}, constraints {c:?}");
    }
}

/// Loads a mutated robot file and runs FK and Newton–Euler on random states; whether it loaded.
/// A loaded model's `fk_end` pose and `rne` torques (which return no error) must be finite.
fn check_robot(text: &str, rng: &mut rand_pcg::Pcg64) -> bool {
    let Ok(model) = RobotModel::from_toml_str(text, "fuzz") else {
        return false;
    };
    let n = model.dof();
    let mut ws = RneWorkspace::new(&model);
    let mut tau = vec![0.0; n];
    for _ in 0..2 {
        let mut v = || {
            (0..n)
                .map(|_| rng.random_range(-3.0..3.0))
                .collect::<Vec<f64>>()
        };
        let (q, qd, qdd) = (v(), v(), v());
        let pose = fk_end(&model, &q);
        assert!(
            pose.iter().all(|x| x.is_finite()),
            "fk_end not finite at q = {q:?}: {pose}"
        );
        rne(&model, &mut ws, &q, &qd, &qdd, &mut tau);
        assert!(
            tau.iter().all(|x| x.is_finite()),
            "rne not finite at q = {q:?}, qd = {qd:?}, qdd = {qdd:?}: {tau:?}"
        );
    }
    true
}

/// Runs `case` under `catch_unwind`; a panic fails the test, naming the case.
fn guarded<T>(kind: &str, text: &str, case: impl FnOnce() -> T + std::panic::UnwindSafe) -> T {
    match std::panic::catch_unwind(case) {
        Ok(v) => v,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{kind} case panicked: {msg}\n--- case ---\n{text}\n---");
        }
    }
}

#[test]
fn mutated_scenarios_load_or_fail_cleanly() {
    let n = cases() / 4;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed());
    for text in REGRESSIONS {
        let mut r = rng.clone();
        guarded("regression", text, move || check_scenario(text, &mut r));
    }
    let mut loaded = 0;
    for _ in 0..n {
        let data = bytes(&mut rng, 64);
        let text = mutate(PAPER_TOML, &mut Unstructured::new(&data));
        loaded += usize::from(Scenario::from_toml_str(&text, "fuzz", Path::new(".")).is_ok());
        let mut r = rand_pcg::Pcg64::seed_from_u64(rng.random());
        let t = text.clone();
        guarded("scenario", &text, move || check_scenario(&t, &mut r));
    }
    eprintln!("fuzz: {n} scenario cases, {loaded} loaded");
    assert!(
        n < 20 || (loaded > 0 && loaded < n),
        "mutations are neither all good nor all bad"
    );
}

#[test]
fn mutated_robot_files_load_or_fail_cleanly() {
    let n = cases() / 4;
    let base = include_str!("../examples/robots/puma560.toml");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed() ^ 0x5eed);
    let mut loaded = 0;
    for _ in 0..n {
        let data = bytes(&mut rng, 64);
        let text = mutate(base, &mut Unstructured::new(&data));
        let mut r = rand_pcg::Pcg64::seed_from_u64(rng.random());
        let t = text.clone();
        loaded += usize::from(guarded("robot", &text, move || check_robot(&t, &mut r)));
    }
    eprintln!("fuzz: {n} robot cases, {loaded} loaded");
    // A mutator that never yields a loadable file would check only the parser: at the default
    // 5,000 cases (seed 1) 1,033 of them load, 21 %.
    assert!(
        n < 100 || loaded * 100 >= n * MIN_LOADED_PERCENT,
        "only {loaded} of {n} mutated robot files loaded (at least {MIN_LOADED_PERCENT} % expected)"
    );
}

/// A random JSON Lines request for `tool`: mostly well-formed with nasty numbers, sometimes
/// with wrong lengths, missing or unknown fields, garbage or a blank line.
fn request(tool: &str, u: &mut Unstructured) -> String {
    let num = |u: &mut Unstructured| -> String {
        if u.ratio(1, 3).unwrap_or(false) {
            NASTY[u.choose_index(NASTY.len() - 2).unwrap_or(0)]
                .replace("nan", "1e999")
                .replace("inf", "1e400")
        } else {
            format!(
                "{:.4}",
                (u.int_in_range(-7000..=7000).unwrap_or(0) as f64) / 1000.0
            )
        }
    };
    let vec = |u: &mut Unstructured, len: usize| -> String {
        let len = if u.ratio(1, 10).unwrap_or(false) {
            u.int_in_range(0..=9).unwrap_or(0)
        } else {
            len
        };
        let items: Vec<String> = (0..len).map(|_| num(u)).collect();
        format!("[{}]", items.join(","))
    };
    match u.int_in_range(0..=19).unwrap_or(0) {
        0 => return String::new(),
        1 => return "{not json".into(),
        2 => return "{\"unknown\": 1}".into(),
        _ => {}
    }
    match tool {
        "fk" => format!("{{\"q\":{}}}", vec(u, 6)),
        "rne" => format!(
            "{{\"q\":{},\"qd\":{},\"qdd\":{}}}",
            vec(u, 6),
            vec(u, 6),
            vec(u, 6)
        ),
        "ik" => {
            let rows: Vec<String> = (0..4).map(|_| vec(u, 4)).collect();
            format!("{{\"T\":[{}]}}", rows.join(","))
        }
        _ => {
            if u.ratio(1, 2).unwrap_or(false) {
                let mut t = 0.0;
                let times: Vec<String> = (0..6)
                    .map(|k| {
                        if k > 0 {
                            t += 0.75 + (u.int_in_range(0..=6250).unwrap_or(0) as f64) / 1000.0;
                        }
                        if u.ratio(1, 15).unwrap_or(false) {
                            num(u)
                        } else {
                            format!("{t:.4}")
                        }
                    })
                    .collect();
                let via = if u.ratio(1, 6).unwrap_or(false) {
                    let rows = u.int_in_range(1..=7).unwrap_or(6);
                    let v: Vec<String> = (0..rows).map(|_| vec(u, 6)).collect();
                    format!(",\"via\":[{}]", v.join(","))
                } else {
                    String::new()
                };
                format!("{{\"times\":[{}]{via}}}", times.join(","))
            } else {
                format!("{{\"dt\":{}}}", vec(u, 5))
            }
        }
    }
}

/// Pipes `lines` through `trajswarm <tool>` and checks the answers.
fn check_tool(tool: &str, args: &[&str], lines: &[String]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_trajswarm"))
        .arg(tool)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let input = lines.join("\n") + "\n";
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(input.as_bytes());
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{tool}: {stderr}");
    let answers: Vec<&str> = stdout.lines().collect();
    let asked: Vec<&String> = lines.iter().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        answers.len(),
        asked.len(),
        "{tool}: one answer per non-blank line"
    );
    let mut errors = 0;
    for (q, a) in asked.iter().zip(&answers) {
        let v: Value = serde_json::from_str(a).unwrap_or_else(|e| panic!("{tool}: {a:?}: {e}"));
        assert!(!a.contains("null"), "{tool}: {q} -> {a}");
        if v.get("error").is_some() {
            errors += 1;
        } else if tool == "eval" {
            assert!(
                v["objectives"].is_array() && v["feasible"].is_boolean(),
                "{q} -> {a}"
            );
        }
    }
    assert_eq!(out.status.success(), errors == 0, "{tool}: exit status");
}

#[test]
fn json_lines_tools_answer_every_line() {
    let n = cases() / 2;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed() ^ 0x15_0715);
    for (tool, args, share) in [
        ("eval", &["--backend", "cpu"][..], 4),
        ("rne", &[][..], 2),
        ("fk", &[][..], 1),
        ("ik", &[][..], 1),
    ] {
        let count = n * share / 8;
        // Chunks of at most 200,000 lines per process.
        let mut done = 0;
        while done < count {
            let chunk = (count - done).min(200_000);
            let lines: Vec<String> = (0..chunk)
                .map(|_| request(tool, &mut Unstructured::new(&bytes(&mut rng, 128))))
                .collect();
            check_tool(tool, args, &lines);
            done += chunk;
        }
        eprintln!("fuzz: {count} {tool} lines");
    }
}
