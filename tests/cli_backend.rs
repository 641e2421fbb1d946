//! The backend choice on a machine without a graphics driver, the loaders' drivers hidden
//! (`VK_ICD_FILENAMES`, `VK_DRIVER_FILES` and `__EGL_VENDOR_LIBRARY_FILENAMES` point nowhere,
//! `WGPU_BACKEND=vulkan`): `--backend gpu` is a clear error naming the cause (never a panic),
//! and `--backend auto` runs the CPU, prints why, and answers exactly like `--backend cpu`.
//! In a build without the `gpu` feature the cause is that the build has none. The same on a
//! machine with an adapter: `tests/gpu_cli.rs`.

mod cli_support;

use cli_support::{run, run_with_env};
use serde_json::Value;

/// The loader settings that hide every Vulkan and EGL driver from wgpu.
const NO_DRIVER: [(&str, &str); 4] = [
    ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
    ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl.json"),
    ("WGPU_BACKEND", "vulkan"),
];

/// What the error says when no GPU can run.
const WHY: &str = if cfg!(feature = "gpu") {
    "no GPU adapter found"
} else {
    "this build has no GPU backend"
};

/// The paper's C (Table 4) as intervals.
const DT_C: &str = "1.199,2.4455,1.7167,1.9137,1.8134";

fn no_driver(args: &[&str]) -> (bool, String, String) {
    run_with_env(args, "", &NO_DRIVER)
}

/// A failure that names the cause and is no panic.
fn assert_says_why(what: &str, (ok, _, err): (bool, String, String)) {
    assert!(!ok, "{what} succeeded without a driver");
    assert!(
        err.contains(WHY) && !err.contains("panicked"),
        "{what}: {err}"
    );
}

#[test]
fn gpu_without_a_driver_is_an_error_that_says_why() {
    assert_says_why(
        "eval",
        no_driver(&["eval", "--backend", "gpu", "--dt", DT_C]),
    );
    let dir = std::env::temp_dir().join(format!("trajswarm-no-driver-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    assert_says_why(
        "plan",
        no_driver(&[
            "plan",
            "--backend",
            "gpu",
            "--population",
            "4",
            "--iterations",
            "1",
            "--no-plots",
            "--out",
            d,
        ]),
    );
    assert_says_why(
        "bench",
        no_driver(&["bench", "--backend", "gpu", "--sizes", "8"]),
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn auto_without_a_driver_runs_the_cpu_and_says_why() {
    let (ok, auto, err) = no_driver(&["eval", "--backend", "auto", "--dt", DT_C]);
    assert!(ok, "{err}");
    assert!(
        err.contains("backend: cpu (auto: ") && err.contains(WHY),
        "the reason line: {err}"
    );
    let (ok, cpu, err) = run(&["eval", "--backend", "cpu", "--dt", DT_C], "");
    assert!(ok, "{err}");
    assert_eq!(auto, cpu, "auto's answer is the CPU's, bit for bit");

    let dir = std::env::temp_dir().join(format!("trajswarm-no-driver-auto-{}", std::process::id()));
    let (ok, _, err) = no_driver(&[
        "plan",
        "--backend",
        "auto",
        "--population",
        "8",
        "--iterations",
        "1",
        "--no-plots",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let front: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("front.json")).unwrap()).unwrap();
    let choice = front["backend_choice"].as_str().unwrap();
    assert!(
        choice.starts_with("backend: cpu (auto: ") && choice.contains(WHY),
        "{choice}"
    );
    assert!(
        front["backend"].as_str().unwrap().starts_with("cpu"),
        "{front}"
    );
    let _ = std::fs::remove_dir_all(&dir);

    let (ok, out, err) = no_driver(&[
        "bench",
        "--backend",
        "auto",
        "--sizes",
        "8",
        "--repeats",
        "1",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("gpu: not timed (") && out.contains(WHY),
        "{out}"
    );
}
