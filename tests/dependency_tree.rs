//! The library builds without the command line, the pictures and the GPU: `cargo tree` of the
//! crate's normal dependencies under `--no-default-features` lists none of their crates, and
//! `--features gpu` adds wgpu but not the command line's.

use std::process::Command;

/// The crates of the `cli` and `plots` features.
const CLI_AND_PLOTS: [&str; 5] = ["clap", "plotters", "gif", "indicatif", "signal-hook"];
/// The crates of the `gpu` feature.
const GPU: [&str; 2] = ["wgpu", "pollster"];

/// The package names in `cargo tree -e normal` of this crate with `features` (cargo arguments).
fn dependencies(features: &[&str]) -> Vec<String> {
    let out = Command::new(env!("CARGO"))
        .args(["tree", "--offline", "-e", "normal", "--prefix", "none"])
        .args(["--format", "{p}", "--package", env!("CARGO_PKG_NAME")])
        .args(features)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree starts");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|line| line.split_whitespace().next().map(str::to_owned))
        .collect()
}

/// Which of `names` are in `deps`.
fn present<'a>(deps: &[String], names: &[&'a str]) -> Vec<&'a str> {
    names
        .iter()
        .copied()
        .filter(|n| deps.iter().any(|d| d == n))
        .collect()
}

#[test]
fn the_library_alone_has_no_cli_plot_or_gpu_crates() {
    let deps = dependencies(&["--no-default-features"]);
    assert!(
        deps.iter().any(|d| d == "nalgebra"),
        "the tree lists the library's own dependencies: {deps:?}"
    );
    assert_eq!(present(&deps, &CLI_AND_PLOTS), Vec::<&str>::new());
    assert_eq!(present(&deps, &GPU), Vec::<&str>::new());
}

#[test]
fn the_gpu_feature_adds_wgpu_but_no_cli_crates() {
    let deps = dependencies(&["--no-default-features", "--features", "gpu"]);
    assert_eq!(present(&deps, &GPU), GPU);
    assert_eq!(present(&deps, &CLI_AND_PLOTS), Vec::<&str>::new());
}

#[test]
fn the_default_features_have_the_cli_plot_and_gpu_crates() {
    let deps = dependencies(&[]);
    assert_eq!(present(&deps, &CLI_AND_PLOTS), CLI_AND_PLOTS);
    assert_eq!(present(&deps, &GPU), GPU);
}
