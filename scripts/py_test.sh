#!/usr/bin/env bash
# Builds the Python package `rigid` (crates/rigid-py, distribution rigid-motion) with maturin,
# installs it into the repository's .venv and runs its pytest suite (crates/rigid-py/tests).
#
# The extension is built with the `py-test` profile of the root Cargo.toml (release without LTO,
# 16 codegen units: fast enough to build on CI's 2 cores) into the workspace's target/, so
# repeated runs rebuild only what changed. Prints how long the build and the tests took.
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

start=$(date +%s)
rm -rf target/wheels/py-test
"$venv/bin/maturin" build --quiet --manifest-path crates/rigid-py/Cargo.toml \
    --profile py-test --interpreter "$py" --out target/wheels/py-test
"${pip[@]}" --force-reinstall --no-deps target/wheels/py-test/*.whl
built=$(date +%s)
echo "== rigid-py built and installed in $((built - start)) s"

status=0
"$py" -m pytest -q crates/rigid-py/tests "$@" || status=$?
echo "== rigid-py tests ran in $(($(date +%s) - built)) s"
exit "$status"
