"""Browser benchmark: from a drag-click on the front canvas to the 3D preview rendering the updated part.

``python benchmarks/browser_latency.py`` starts JupyterLab and headless Chromium with the browser tests' harness
(``tests/browser/browser_harness.py``), runs ``notebooks/01_quickstart.ipynb``, and times 20 edits: with the edit
tool, a press on the right arm's elbow key point, a 6-pixel move and the release, dispatched in the page; the
time runs until the first WebGL draw call after it (the preview draws only when its scene changes, and nothing
else changes it here: the part is selected beforehand). It writes the ``browser`` section of docs/benchmarks.md.
The browser test ``tests/browser/test_benchmark.py`` runs the same measurement and checks the target.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "browser"))

from browser_harness import CHROMIUM, CHROMIUM_ARGS, TIMEOUT, JupyterServer, Lab  # noqa: E402
from report import machine, write_section  # noqa: E402  (benchmarks/ is on sys.path when run as a script)
from studio_page import StudioPage  # noqa: E402

#: the target of issue 5: click to updated 3D preview, median
TARGET_MS = 150.0
#: the part whose key point is dragged, and which one
PART, INDEX = "arm_r", 1
#: CSS pixels each drag moves the key point, alternately right and left
STEP_PX = 6

#: counts WebGL draw calls with their times (the preview's renderer is the page's only WebGL user)
_HOOK = """() => {
    if (window.__draws) return;
    window.__draws = [];
    for (const proto of [WebGLRenderingContext.prototype, WebGL2RenderingContext.prototype]) {
        for (const name of ["drawElements", "drawArrays"]) {
            const original = proto[name];
            proto[name] = function (...args) {
                window.__draws.push(performance.now());
                return original.apply(this, args);
            };
        }
    }
}"""
#: one edit: press, move, release on the canvas at [x, y] -> [x + dx, y]; resolves to ms until the next draw call
_EDIT = """async ([x, y, dx]) => {
    const canvas = document.querySelectorAll(".ortho-studio .ortho-view canvas.ortho-canvas")[0];
    const fire = (type, cx) => canvas.dispatchEvent(new MouseEvent(type, {
        clientX: cx, clientY: y, bubbles: true, cancelable: true, view: window, button: 0, buttons: 1}));
    const start = performance.now();
    const seen = window.__draws.length;
    fire("mousedown", x);
    fire("mousemove", x + dx / 2);
    fire("mousemove", x + dx);
    fire("mouseup", x + dx);
    while (window.__draws.length === seen) {
        if (performance.now() - start > 10000) return null;
        await new Promise((resolve) => setTimeout(resolve, 1));
    }
    return window.__draws[seen] - start;
}"""
#: resolves once no draw call came for `quiet` ms
_SETTLE = """async (quiet) => {
    let count = -1;
    while (count !== window.__draws.length) {
        count = window.__draws.length;
        await new Promise((resolve) => setTimeout(resolve, quiet));
    }
}"""


def measure(lab: Lab, *, clicks: int = 20) -> dict:
    """Time ``clicks`` edits of the quickstart's studio in ``lab`` (a fresh tab); returns the samples in ms.

    Returns a dict with ``samples`` (list of float ms), ``median``, ``p90``, ``min``, ``max``, ``edits`` (the model
    revisions the edits made, read in the kernel: one per edit) and ``browser`` (the user agent).
    """
    studio = StudioPage(lab)
    lab.kernel_eval(f"studio.model.select({PART!r})", setup="studio.perform('edit')")
    studio.wait("studio.model.tool", lambda tool: tool == "edit")
    lab.page.evaluate(_HOOK)
    start = lab.kernel_eval(f"studio.model.document.part({PART!r}).alignment['front'][{INDEX}].tolist()")
    revision = lab.kernel_eval("studio.model.revision")
    x, y = studio.page_point("front", *start)
    samples = []
    for i in range(clicks):
        lab.page.evaluate(_SETTLE, 150)
        dx = STEP_PX if i % 2 == 0 else -STEP_PX
        latency = lab.page.evaluate(_EDIT, [x, y, dx])
        if latency is None:
            raise AssertionError(f"edit {i}: the preview did not draw within 10 s")
        samples.append(latency)
        x += dx
    lab.page.evaluate(_SETTLE, 150)
    edits = lab.kernel_eval("studio.model.revision") - revision
    ordered = sorted(samples)
    return {
        "samples": samples,
        "median": statistics.median(samples),
        "p90": ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))],
        "min": ordered[0],
        "max": ordered[-1],
        "edits": edits,
        "browser": lab.page.evaluate("() => navigator.userAgent"),
    }


def markdown(result: dict) -> str:
    """The ``browser`` section of docs/benchmarks.md."""
    browser = next((part for part in result["browser"].split() if "Chrome/" in part), result["browser"])
    met = "yes" if result["median"] < TARGET_MS else "no"
    return "\n".join(
        [
            "## In the browser: click to updated 3D preview",
            "",
            f"`python benchmarks/browser_latency.py` on {machine()}; {browser} headless (SwiftShader WebGL), "
            "JupyterLab 4, `notebooks/01_quickstart.ipynb` (the sample, 8 parts). Each of "
            f"{len(result['samples'])} edits is a press on the right arm's elbow key point with the edit tool, a "
            f"{STEP_PX}-pixel drag and the release, dispatched in the page; it ends at the first WebGL draw call "
            "after it: the message to the kernel, the part's reconstruction, the new positions back to the page "
            "and the render.",
            "",
            "| what | median (ms) | p90 (ms) | min (ms) | max (ms) | target | met |",
            "| --- | ---: | ---: | ---: | ---: | --- | --- |",
            f"| drag-click on the front canvas to the updated 3D preview | {result['median']:.1f} | "
            f"{result['p90']:.1f} | {result['min']:.1f} | {result['max']:.1f} | < {TARGET_MS:.0f} ms (median) | "
            f"{met} |",
        ]
    )


def main() -> None:
    from playwright.sync_api import sync_playwright

    if not CHROMIUM.exists():
        raise SystemExit(f"needs Chromium at {CHROMIUM} (Debian: apt-get install chromium)")
    with tempfile.TemporaryDirectory(prefix="ortho-browser-bench-") as folder:
        base = Path(folder)
        server = JupyterServer(base / "jupyter")
        try:
            with sync_playwright() as playwright:
                context = playwright.chromium.launch_persistent_context(
                    str(base / "profile"),
                    executable_path=str(CHROMIUM),
                    headless=True,
                    args=CHROMIUM_ARGS,
                    viewport={"width": 1400, "height": 1000},
                )
                context.set_default_timeout(TIMEOUT * 1000)
                artifacts = ROOT / "test-artifacts" / "browser" / "benchmark"
                artifacts.mkdir(parents=True, exist_ok=True)
                result = measure(Lab(context.new_page(), server, artifacts))
                context.close()
        finally:
            server.stop()
    text = markdown(result)
    print(text)
    print(f"wrote {write_section('browser', text)}")


if __name__ == "__main__":
    main()
