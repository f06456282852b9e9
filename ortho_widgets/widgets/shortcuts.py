"""Keep single-key shortcuts pressed on the studio's canvases away from JupyterLab's and Notebook 7's commands.

ipycanvas already calls ``preventDefault()`` and ``stopPropagation()`` on a canvas's keydown. JupyterLab 4 handles
keydown on the document in the bubbling phase and skips a prevented event, so that is enough there. Notebook 7
handles keydown in the capture phase, before the canvas sees it; there the Lumino shortcut matcher skips an event
whose target carries the ``data-lm-suppress-shortcuts`` attribute. The matcher tests the target itself first, and
the command-mode selectors (``.jp-Notebook.jp-mod-commandMode ... :focus``) match the focused canvas, so the
attribute must be on the canvas element, not on a container. :class:`ShortcutGuard` is a hidden anywidget that
sets it on every ``<canvas>`` inside its studio, and gives the keyboard focus back to the last canvas after a
click on one of the studio's buttons, so that the next key goes to the canvas (``docs/design.md``).
"""

from __future__ import annotations

import anywidget
from traitlets import Unicode

_ESM = """
function render({ model, el }) {
  el.style.display = "none";
  const attribute = "data-lm-suppress-shortcuts";
  const mark = (root) => {
    for (const canvas of root.querySelectorAll("canvas")) {
      if (!canvas.hasAttribute(attribute)) canvas.setAttribute(attribute, "true");
    }
  };
  let root = null;
  let observer = null;
  let lastCanvas = null;
  let frames = 0;
  let stopped = false;
  const onFocus = (event) => {
    if (event.target instanceof HTMLCanvasElement && event.target.tabIndex >= 0) lastCanvas = event.target;
  };
  // after a toolbar button takes the focus, give it back to the canvas so the next key still acts there
  const onClick = (event) => {
    if (lastCanvas !== null && event.target.closest("button") !== null) lastCanvas.focus({ preventScroll: true });
  };
  const attach = () => {
    if (stopped) return;
    root = el.closest(model.get("selector"));
    if (root === null) {
      if (frames++ < 600) requestAnimationFrame(attach);
      return;
    }
    mark(root);
    observer = new MutationObserver(() => mark(root));
    observer.observe(root, { childList: true, subtree: true });
    root.addEventListener("focusin", onFocus);
    root.addEventListener("click", onClick);
  };
  attach();
  return () => {
    stopped = true;
    if (observer !== null) observer.disconnect();
    if (root !== null) {
      root.removeEventListener("focusin", onFocus);
      root.removeEventListener("click", onClick);
    }
  };
}
export default { render };
"""


class ShortcutGuard(anywidget.AnyWidget):
    """A hidden widget that marks the canvases of its nearest ``selector`` ancestor so no notebook shortcut sees
    their keys. Put it inside the container (the studio adds one to itself)."""

    _esm = _ESM
    #: (str) CSS selector of the container whose canvases are guarded
    selector = Unicode(".ortho-studio").tag(sync=True)
