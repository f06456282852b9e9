#!/usr/bin/env bash
# Run every test of ortho-widgets: unit, quality, notebooks and (where /usr/bin/chromium exists) browser.
# Creates .venv on first use and installs the package into it with its widget and test extras.
# Extra arguments go to pytest, e.g. `bash scripts/test.sh -m "not browser"`.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e ".[widgets,test]"
exec .venv/bin/python -m pytest "$@"
