#!/usr/bin/env bash
# The one test command (README's second line; .ci/run calls exactly this): installs what a
# fresh Debian machine lacks, then runs every suite — the Rust tests in the default build,
# without default features (and a build with `gpu` alone), the numbered examples, the figures' smoke run,
# the Python package's tests (when python/ is there), clippy, rustfmt and rustdoc.
#
# The GPU tests run for real on Mesa's software Vulkan driver (lavapipe), which this script
# installs: a missing adapter is then a failure, not a skip (TRAJSWARM_REQUIRE_GPU=1).
# Installing needs root or sudo; without either, the script names what is missing and stops.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { echo; echo "== $(date +%T) $*"; }

# --- what a fresh machine lacks -------------------------------------------------------------
need=()
ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || need+=(libvulkan1 mesa-vulkan-drivers)
command -v jq >/dev/null || need+=(jq)
if [ -d python ]; then
  python3 -m venv --help >/dev/null 2>&1 || need+=(python3-venv)
fi
if [ ${#need[@]} -gt 0 ]; then
  step "installing ${need[*]}"
  if [ "$(id -u)" = 0 ]; then sudo=; elif command -v sudo >/dev/null; then sudo=sudo; else
    echo "scripts/test.sh: needs ${need[*]} (apt-get install ${need[*]}) and is neither root nor has sudo" >&2
    exit 2
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
rustup component list --installed 2>/dev/null | grep -q clippy || rustup component add clippy rustfmt

export TRAJSWARM_REQUIRE_GPU=1
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/trajswarm-xdg}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"

# --- Rust -----------------------------------------------------------------------------------
step "cargo test --release (default features: cli, gpu)"
cargo test --release
# The library alone (no command line, pictures or wgpu) builds, and its tests and doctests pass
# (the targets that run the binary need `cli`, the GPU ones `gpu`; tests/dependency_tree.rs
# checks its crates); example 07 plans through it.
step "cargo test --release --no-default-features (the library alone)"
cargo test --release --no-default-features
cargo run --release --quiet --no-default-features --example 07_library_plan
# The library with the GPU backend and without the command line builds (its unit tests ran in
# the default build; the Python package builds on this build).
step "cargo build --release --no-default-features --features gpu --lib"
cargo build --release --no-default-features --features gpu --lib
# The numbered examples must run; each asserts what it prints.
for ex in examples/[0-9][0-9]_*.rs; do
  name=$(basename "$ex" .rs)
  step "example $name"
  cargo run --release --quiet --example "$name"
done
# Every figure script and study example runs at a tiny size, and its deterministic figures
# equal those in BENCHMARKS.json.
step "scripts/figures.sh --smoke"
bash scripts/figures.sh --smoke

# --- Python ---------------------------------------------------------------------------------
if [ -x python/run_tests.sh ]; then
  step "python/run_tests.sh (the Python package: build, install, pytest)"
  python/run_tests.sh
fi

# --- lints ----------------------------------------------------------------------------------
step "clippy, rustfmt, rustdoc"
cargo clippy --all-targets -- -D warnings
# the command line without the GPU backend: the library's code without `gpu` and the binary's
# fallbacks for it
cargo clippy --all-targets --no-default-features --features cli -- -D warnings
cargo fmt --check
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps
step "all suites passed"
