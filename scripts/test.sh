#!/usr/bin/env bash
# The project's test command: every crate's unit, integration and doc tests, the Python
# package's pytest suite (scripts/py_test.sh builds and installs it into .venv), plus the checks
# of rigid's files by real clients (pyarrow, polars and DuckDB for Arrow and Parquet, laspy with
# its lazrs backend for LAS/LAZ) and the differential check of `rigid` against scipy
# (scripts/scipy_check.py).
#
# The Python clients live in a virtual environment at .venv/ (git-ignored), created on the first
# run and reused afterwards; its python is handed to the tests as RIGID_TEST_PYTHON. Without
# python3 (or without network on the first run) those tests are skipped and say so.
# Usage: scripts/test.sh [extra cargo test args]
set -euo pipefail
cd "$(dirname "$0")/.."

venv=.venv
if [[ -z "${RIGID_TEST_PYTHON:-}" ]]; then
    if [[ ! -x "$venv/bin/python" ]] || ! "$venv/bin/python" -c 'import pyarrow' 2>/dev/null; then
        if command -v python3 >/dev/null 2>&1; then
            echo "== creating $venv with pyarrow, polars and scipy for the client and reference tests"
            rm -rf "$venv"
            if python3 -m venv "$venv" \
                && "$venv/bin/python" -m pip install --quiet --disable-pip-version-check pyarrow; then
                "$venv/bin/python" -m pip install --quiet --disable-pip-version-check polars \
                    || echo "== polars did not install; its checks are skipped"
            else
                echo "== could not set up $venv; the Python client tests will be skipped"
                rm -rf "$venv"
            fi
        else
            echo "== python3 not found; the Python client tests will be skipped"
        fi
    fi
    if [[ -x "$venv/bin/python" ]] && ! "$venv/bin/python" -c 'import scipy' 2>/dev/null; then
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check scipy \
            || echo "== scipy did not install; the scipy reference checks are skipped"
    fi
    if [[ -x "$venv/bin/python" ]] && ! "$venv/bin/python" -c 'import duckdb, laspy, lazrs' 2>/dev/null; then
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check duckdb laspy lazrs \
            || echo "== duckdb/laspy/lazrs did not install; their client checks are skipped"
    fi
    if [[ -x "$venv/bin/python" ]]; then
        RIGID_TEST_PYTHON="$(pwd)/$venv/bin/python"
        export RIGID_TEST_PYTHON
    fi
fi

cargo test --workspace --all-targets "$@"
cargo test --workspace --doc "$@"
# The Python package (crates/rigid-py): built with maturin into .venv, then its pytest suite.
if command -v python3 >/dev/null 2>&1 || [[ -x "$venv/bin/python" ]]; then
    # The binary the CLI tests ran (target/debug/rigid) is the one the Python tests compare with.
    RIGID_TEST_CLI="${RIGID_TEST_CLI:-$(pwd)/target/debug/rigid}" scripts/py_test.sh
else
    echo "== python3 not found; the Python package tests are skipped"
fi
