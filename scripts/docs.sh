#!/usr/bin/env bash
# Set up .venv from the project's own files (as scripts/test.sh does), then build the
# documentation site into site/ with warnings as errors. `bash scripts/docs.sh serve` serves it
# on http://127.0.0.1:8000 instead, rebuilding on every change.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[docs]"
export NO_MKDOCS_2_WARNING=1
if [ "${1:-}" = serve ]; then
    exec .venv/bin/mkdocs serve
fi
.venv/bin/mkdocs build --strict --site-dir site
