#!/usr/bin/env bash
# Open the ortho-widgets studio on the bundled sample character in JupyterLab.
# Creates .venv on first use and installs the package into it with its widget extra.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e ".[widgets]"
exec .venv/bin/jupyter lab notebooks/01_quickstart.ipynb "$@"
