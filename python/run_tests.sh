#!/usr/bin/env bash
# Builds the Python package `trajswarm` and runs its tests, on a fresh machine too:
#   1. a virtual environment python/.venv with pinned maturin, pytest, numpy, pymoo, mypy
#      (kept between runs; nothing is downloaded when the pins are already installed);
#   2. the release CLI binary target/release/trajswarm (the tests check numbers against it),
#      built or brought up to date;
#   3. the package, built and installed into the venv (`maturin develop --release`);
#   4. the stubs against the module (mypy's stubtest);
#   5. pytest on python/tests;
#   6. `maturin build --release` makes one abi3 wheel, which installs into a fresh venv that
#      then imports trajswarm and plans (skip with TRAJSWARM_SKIP_WHEEL=1).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$here")
venv="$here/.venv"
py="$venv/bin/python3"
pins=(maturin==1.9.6 pytest==8.3.4 numpy==2.2.6 pymoo==0.6.2 mypy==1.15.0)

step() { echo "== python: $*"; }

# the binding shares the crate's target folder: the library's dependencies (same versions, same
# release profile) are built once for the Rust tests and the package
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"

if [ ! -x "$py" ]; then
    step "creating $venv"
    "${PYTHON:-python3}" -m venv "$venv"
fi
if ! "$py" - "${pins[@]}" <<'PY'
import sys
from importlib.metadata import version, PackageNotFoundError
for pin in sys.argv[1:]:
    name, want = pin.split("==")
    try:
        if version(name) != want:
            sys.exit(1)
    except PackageNotFoundError:
        sys.exit(1)
PY
then
    step "installing ${pins[*]}"
    "$py" -m pip install --quiet --disable-pip-version-check "${pins[@]}"
fi

# always asked for (a no-op when it is up to date): a stale binary would test old numbers. Built
# as `cargo test --release` builds it for the CLI tests (features unified with the tests'), so
# that after the Rust tests of scripts/test.sh nothing is compiled again.
step "the release CLI (as cargo test --release builds it)"
(cd "$root" && cargo test --release --no-run --quiet --test cli_plan)

step "building and installing the package (maturin develop --release)"
(cd "$here" && PYO3_PYTHON="$py" VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" \
    "$venv/bin/maturin" develop --release --quiet)

step "checking the stubs (mypy.stubtest)"
(cd "$here" && "$py" -m mypy.stubtest trajswarm --mypy-config-file "$here/pyproject.toml")

step "pytest"
(cd "$here/tests" && "$py" -m pytest -q -p no:cacheprovider .)

if [ "${TRAJSWARM_SKIP_WHEEL:-0}" != 1 ]; then
    step "the abi3 wheel in a fresh venv"
    dist="$here/target-wheel"
    rm -rf "$dist"
    (cd "$here" && PYO3_PYTHON="$py" "$venv/bin/maturin" build --release --quiet --out "$dist")
    wheels=("$dist"/*.whl)
    [ "${#wheels[@]}" = 1 ] || { echo "expected one wheel, got ${wheels[*]}"; exit 1; }
    case "${wheels[0]}" in *abi3*) ;; *) echo "not an abi3 wheel: ${wheels[0]}"; exit 1 ;; esac
    fresh=$(mktemp -d)
    "${PYTHON:-python3}" -m venv "$fresh/venv"
    # numpy from pip's cache when offline
    "$fresh/venv/bin/python3" -m pip install --quiet --disable-pip-version-check \
        "${wheels[0]}" numpy==2.2.6
    (cd "$fresh" && "$fresh/venv/bin/python3" -c '
import trajswarm
f = trajswarm.plan(trajswarm.Scenario.paper(), budget=4000, population=40, archive=20)
assert len(f) == 20 and f.hypervolume > 0, f
print("wheel OK:", trajswarm.__version__, f)
')
    rm -rf "$fresh" "$dist"
fi
