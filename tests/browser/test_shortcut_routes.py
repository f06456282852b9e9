"""Which route keeps single-key shortcuts on a focused canvas away from the notebook (docs/design.md).

Measures, in JupyterLab and in Notebook 7, the routes of ``notebooks/keys.ipynb``: a plain ipycanvas canvas, the
``data-lm-suppress-shortcuts`` attribute on a container, the same attribute on the focused canvas itself, and a
focused button as the control (a notebook shortcut must act there, or the measurement means nothing).
"""

from __future__ import annotations

from pathlib import Path

import pytest

NOTEBOOK = Path(__file__).parent / "notebooks" / "keys.ipynb"
#: pressed one after the other on the focused element: the studio's letters and the notebook's own shortcuts
KEYS = ("b", "z", "l", "y", "s", "e", "Delete", "d", "d", "m", "a", "x", "c", "v", "Shift+L", "Control+s")
#: what the keys in KEYS arrive as in Python (ipycanvas sends KeyboardEvent.key, modifiers on their own)
RECEIVED = ["b", "z", "l", "y", "s", "e", "Delete", "d", "d", "m", "a", "x", "c", "v", "Shift", "L", "Control", "s"]
#: route -> (the notebook is left untouched, Python receives the keys), per front end; measured, see the notes
EXPECTED = {
    "lab": {"plain": (True, True), "ancestor": (True, True), "focused": (True, True), "control": (False, False)},
    "notebook": {
        "plain": (False, False),
        "ancestor": (False, False),
        "focused": (True, True),
        "control": (False, False),
    },
}
SELECTORS = {
    "plain": "canvas.k-plain",
    "ancestor": "canvas.k-ancestor",
    "focused": "canvas.k-focused",
    "control": ".k-control",
}


def _open(lab, ui: str) -> None:
    path = lab.add_notebook(NOTEBOOK, f"browser-tests/keys-{ui}.ipynb")
    lab.open(path, ui=ui)
    lab.run_all()
    lab.wait_output("KEYS-READY")


@pytest.mark.parametrize("ui", ["lab", "notebook"])
def test_suppress_attribute_on_the_focused_canvas_is_the_route_that_works_everywhere(lab, ui):
    _open(lab, ui)
    lab.shot("ready")
    measured = {}
    for route, selector in SELECTORS.items():
        target = lab.panel.locator(selector).first
        target.click()
        lab.page.wait_for_timeout(200)
        before = lab.notebook_state()
        for key in KEYS:
            lab.page.keyboard.press(key)
        lab.page.wait_for_timeout(300)
        after = lab.notebook_state()
        received = lab.poll_kernel(f"keys[{route!r}]", lambda got: got == RECEIVED, timeout=2)
        lab.shot(route)
        measured[route] = (after == before, received == RECEIVED)
        if after != before:  # start the next route from the notebook as it was
            lab.server.shutdown_sessions()
            _open(lab, ui)
    assert measured == EXPECTED[ui]
