#!/usr/bin/env bash
# Set up .venv from the project's own files, then run ruff, mypy and the whole test suite (which
# builds the documentation site with warnings as errors: tests/test_docs.py).
set -euo pipefail
cd "$(dirname "$0")/.."
# Open3D (an ICP oracle in the tests) needs the system library libusb-1.0 to import.
if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq && apt-get install -y -qq libusb-1.0-0 >/dev/null
    fi
fi
python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[test,docs]"
.venv/bin/ruff check src tests benchmarks scripts
.venv/bin/mypy
.venv/bin/lint-imports
.venv/bin/python -m pytest -n 2 -q
