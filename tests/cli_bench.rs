//! `trajswarm bench`, the source of the headline throughput figures: the header names the
//! scenario and the repeat count, there is one table row per size in order, each row's
//! evaluations per second is its particle count over its time, the CPU-only run leaves the GPU
//! columns empty; bad arguments are errors that name the option (never a panic). The figures
//! themselves are not asserted (speed targets live in the benchmarks, not in tests). Without a
//! driver: `tests/cli_backend.rs`.

mod cli_support;

use cli_support::run;

/// One table row: particles, then the columns between the `|`s split on whitespace.
struct Row {
    n: usize,
    cpu: Vec<String>,
    gpu: Vec<String>,
    archive: Vec<String>,
}

fn rows(stdout: &str) -> Vec<Row> {
    stdout
        .lines()
        .filter_map(|l| {
            let parts: Vec<&str> = l.split('|').collect();
            let n = parts.first()?.trim().parse().ok()?;
            let words = |i: usize| parts[i].split_whitespace().map(String::from).collect();
            Some(Row {
                n,
                cpu: words(1),
                gpu: words(2),
                archive: words(3),
            })
        })
        .collect()
}

#[test]
fn cpu_bench_prints_one_consistent_row_per_size() {
    let (ok, out, err) = run(
        &[
            "bench",
            "--backend",
            "cpu",
            "--sizes",
            "64,200",
            "--repeats",
            "2",
            "--seed",
            "3",
        ],
        "",
    );
    assert!(ok, "{err}");
    assert!(
        out.starts_with("trajswarm bench: scenario paper (")
            && out.contains("2 timed calls per size"),
        "{out}"
    );
    assert!(
        out.contains("\ncpu: cpu (f64, ") && out.contains("\ngpu: not timed"),
        "{out}"
    );
    let rows = rows(&out);
    assert_eq!(
        rows.iter().map(|r| r.n).collect::<Vec<_>>(),
        [64, 200],
        "{out}"
    );
    for r in &rows {
        let rate: f64 = r.cpu[0].parse().expect("cpu evals/s");
        let ms: f64 = r.cpu[1].parse().expect("cpu [ms]");
        // evals/s = particles / time; the time is printed to 0.01 ms, the rate to 1 eval/s.
        let expected = r.n as f64 / (ms * 1e-3);
        assert!(
            (rate - expected).abs() <= expected * 0.005 / ms + 1.0,
            "{} particles: {rate} evals/s vs {} in {ms} ms",
            r.n,
            r.n
        );
        assert_eq!(
            r.gpu,
            ["-", "-", "-"],
            "no GPU columns (evals/s, ms, gpu-only ms) for --backend cpu"
        );
        let archive_ms: f64 = r.archive[0].parse().expect("archive [ms]");
        let share: f64 = r.archive[1].parse().expect("share cpu");
        assert!(archive_ms >= 0.0 && (0.0..100.0).contains(&share), "{out}");
        assert_eq!(r.archive[2..], ["%", "-"], "{out}");
    }
}

#[test]
fn bad_arguments_name_the_option() {
    let dir = std::env::temp_dir().join(format!("trajswarm-cli-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "[robot\n").unwrap();
    let broken = broken.to_str().unwrap();
    for (args, names) in [
        (&["bench", "--repeats", "0"][..], "--repeats"),
        (&["bench", "--sizes", "200,0"][..], "--sizes"),
        (&["bench", "--sizes", "200,x"][..], "--sizes"),
        (&["bench", "--backend", "tpu"][..], "--backend"),
        (
            &["bench", "/nonexistent/bench.toml"][..],
            "/nonexistent/bench.toml",
        ),
        (&["bench", broken][..], broken),
    ] {
        let (ok, out, err) = run(args, "");
        assert!(!ok, "{args:?} succeeded: {out}");
        assert!(
            err.contains(names) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
