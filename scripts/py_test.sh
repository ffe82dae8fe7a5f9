#!/usr/bin/env bash
# Builds the Python package `rigid` (crates/rigid-py, distribution rigid-motion) with maturin,
# installs it into the repository's .venv and runs its pytest suite (crates/rigid-py/tests).
#
# The extension is built with Cargo's `dev` profile, the one `cargo test` builds with, and with
# rigid-py's `workspace-features` (the features the workspace's test build turns on in shared
# dependencies), into the workspace's target/: Cargo then resolves it exactly as scripts/test.sh's
# `cargo test` did and compiles nothing but the extension itself (otherwise the whole Arrow and
# Parquet stack a second time: minutes on 2 cores). RIGID_PY_PROFILE picks another profile
# (`py-test`: release without LTO; `release` for timing). Prints how long the build and the tests
# took.
# Usage: scripts/py_test.sh [extra pytest args]
set -euo pipefail
cd "$(dirname "$0")/.."

venv=.venv
py="$venv/bin/python"
if [[ ! -x "$py" ]]; then
    echo "== creating $venv"
    python3 -m venv "$venv"
fi
pip=("$py" -m pip install --quiet --disable-pip-version-check)
"$py" -c 'import numpy, scipy, pytest' 2>/dev/null || "${pip[@]}" numpy scipy pytest
# maturin >= 1.9.4 sets PYO3_BUILD_EXTENSION_MODULE (no libpython link in the extension).
"$py" -c 'import maturin' 2>/dev/null || "${pip[@]}" 'maturin>=1.9.4,<2'
# The engine tests (test_spark.py, test_ray.py): PySpark 4 (Java 17 on the machine) and Ray Data,
# with pyarrow; installed once into the .venv, the time printed.
if ! "$py" -c 'import pyarrow, polars, pyspark, ray.data' 2>/dev/null; then
    t0=$(date +%s)
    "${pip[@]}" pyarrow polars 'pyspark>=4,<5' 'ray[data]>=2.40'
    echo "== pyarrow, polars, pyspark and ray[data] installed in $(($(date +%s) - t0)) s"
fi

start=$(date +%s)
profile="${RIGID_PY_PROFILE:-dev}"
features=()
[[ "$profile" == dev ]] && features=(--features workspace-features)
wheels="target/wheels/$profile"
rm -rf "$wheels"
"$venv/bin/maturin" build --quiet --manifest-path crates/rigid-py/Cargo.toml \
    --profile "$profile" "${features[@]}" --interpreter "$py" --out "$wheels"
"${pip[@]}" --force-reinstall --no-deps "$wheels"/*.whl
built=$(date +%s)
echo "== rigid-py built and installed in $((built - start)) s"

# The `rigid` binary the rigid.arrow and engine tests compare with: the one scripts/test.sh's
# `cargo test` just built (it sets RIGID_TEST_CLI), else a debug build of it.
if [[ -z "${RIGID_TEST_CLI:-}" ]]; then
    t0=$(date +%s)
    cargo build --quiet -p rigid-cli --bin rigid
    export RIGID_TEST_CLI="$PWD/target/debug/rigid"
    echo "== rigid (CLI) built in $(($(date +%s) - t0)) s"
fi

status=0
"$py" -m pytest -q --durations=15 crates/rigid-py/tests "$@" || status=$?
echo "== rigid-py tests ran in $(($(date +%s) - built)) s"
exit "$status"
