#!/usr/bin/env bash
# Run every test of ortho-widgets: unit, quality, notebooks and (where /usr/bin/chromium exists) browser.
# Creates .venv on first use and installs the package into it with its widget and test extras.
# Extra arguments go to pytest, e.g. `bash scripts/test.sh -m "not browser"`.
source "$(dirname "$0")/venv.sh" widgets,test
exec .venv/bin/python -m pytest "$@"
