#!/usr/bin/env bash
# Open the ortho-widgets studio on the bundled sample character in JupyterLab.
# Creates .venv on first use and installs the package into it with its widget extra.
source "$(dirname "$0")/venv.sh" widgets
exec .venv/bin/jupyter lab notebooks/01_quickstart.ipynb "$@"
