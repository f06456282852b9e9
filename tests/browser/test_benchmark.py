"""The browser benchmark of issue 5: a drag-click on the front canvas to the updated 3D preview, median of 20."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))

from browser_latency import TARGET_MS, measure  # noqa: E402

#: the test fails above this median: twice the target, a regression guard for a shared 2-core machine (the
#: target itself is reported, met or not, in docs/benchmarks.md by benchmarks/browser_latency.py)
REGRESSION_MS = 2 * TARGET_MS


def test_click_to_updated_preview_stays_interactive(lab):
    result = measure(lab, clicks=20)
    (lab.artifacts / "latency.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    lab.shot("after")
    assert result["edits"] == 20, "each drag-click is one model update"
    assert result["median"] < REGRESSION_MS, result
