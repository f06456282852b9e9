#!/usr/bin/env bash
# Open the ortho-widgets studio on the bundled sample character in JupyterLab.
# Creates .venv on first use and installs the package into it with its widget extra.
# Extra arguments go to `jupyter lab`, e.g. `bash scripts/studio.sh --no-browser --port 8890`.
source "$(dirname "$0")/venv.sh" widgets
root=()
if [ "$(id -u)" = 0 ]; then
  root=(--allow-root)  # containers and CI machines often run as root; Jupyter refuses that unless told
fi
exec .venv/bin/jupyter lab "${root[@]}" notebooks/01_quickstart.ipynb "$@"
