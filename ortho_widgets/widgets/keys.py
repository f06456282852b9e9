"""The studio's actions, their keyboard shortcuts and their tooltips: one table for the canvases and the toolbar.

Keys are the browser's ``KeyboardEvent.key`` values that ipycanvas forwards (``"z"``, ``"Z"`` with Shift,
``"Enter"``, ``"Delete"``...). The paper's keys are Z (undo), S (save), L (load), B (addition) and E
(erosion); the rest are ours (``docs/design.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

#: the annotation tools, in toolbar order (paper, "User interface": local mode, addition, erosion; edit; eraser)
TOOLS = ("alignment", "edge", "background", "addition", "erosion", "edit", "eraser", "pan")
#: tools that draw a stroke by clicking key points (Enter or a double click ends it)
CLICK_TOOLS = ("alignment", "addition", "erosion")
#: tools that draw a mark by dragging
DRAG_TOOLS = ("edge", "background")
#: what the studio shows: one view, the other, the 3D preview, or everything
VIEW_MODES = ("V1", "V2", "V3D", "all")
#: how annotations are drawn (paper: "drawing as segments, drawing as curve and drawing as generated cylinder")
RENDER_MODES = ("segments", "curves", "cylinders")


@dataclass(frozen=True)
class Action:
    """One thing a user can do, with its keys and its tooltip text.

    Attributes
    ----------
    name : the action's id (a tool name, ``"undo"``, ``"view:V1"``...)
    label : short button text
    help : what it does (the tooltip, before the keys)
    keys : key chords that trigger it: ``"z"``, ``"Shift+z"``, ``"Delete"``
    """

    name: str
    label: str
    help: str
    keys: tuple = ()

    @property
    def tooltip(self) -> str:
        """The help text followed by the keys, e.g. ``"Undo (Z)"``."""
        if not self.keys:
            return self.help
        return f"{self.help} ({' or '.join(_show(key) for key in self.keys)})"


#: action name -> :class:`Action` (its button label, tooltip and keys): one table for keys, buttons and tooltips
ACTIONS = {
    action.name: action
    for action in (
        Action(
            "alignment",
            "Align",
            "Alignment tool: click key points of a part's skeleton; Enter or a double "
            "click ends the stroke and makes the part",
            ("a",),
        ),
        Action("edge", "Edge", "Edge mark: drag over lines the drawing lacks, for the selected part", ("m",)),
        Action("background", "Bkgnd", "Background mark: drag over lines to ignore, for the selected part", ("n",)),
        Action(
            "addition", "Add", "Addition stroke: click points of a boundary of the selected part; Enter ends", ("b",)
        ),
        Action(
            "erosion", "Erode", "Erosion stroke: click points of the outline an end cap should have; Enter ends", ("e",)
        ),
        Action("edit", "Edit", "Edit tool: drag any visible vertex; with the lock on, along its epipolar row", ("v",)),
        Action("eraser", "Erase", "Eraser: click a stroke to delete it", ("x",)),
        Action("pan", "Pan", "Pan tool: drag the view; the wheel zooms at the cursor", ("h",)),
        Action("undo", "Undo", "Undo", ("z",)),
        Action("redo", "Redo", "Redo", ("y", "Shift+z")),
        Action("save", "Save", "Save the annotations to the document file", ("s",)),
        Action("load", "Load", "Load the annotations from the document file", ("l",)),
        Action("delete", "Delete", "Delete the selected stroke, or else the selected part", ("Delete", "Backspace")),
        Action("finish", "Finish", "End the stroke being drawn", ("Enter",)),
        Action("cancel", "Cancel", "Drop the stroke being drawn", ("Escape",)),
        Action("relocate", "Relocate", "Move the selected stroke to the other view (V1 <-> V2)", ("r",)),
        Action("mirror", "Mirror", "Add the mirror image of the selected part across the symmetry plane", ()),
        Action("lock", "Lock", "Epipolar lock: edited vertices keep their row (their epipolar line)", ("k",)),
        Action("zoom_in", "+", "Zoom in", ("+", "=")),
        Action("zoom_out", "-", "Zoom out", ("-",)),
        Action("zoom_reset", "Fit", "Fit the drawing in the canvas", ("0",)),
        Action("pan_left", "Left", "Pan left", ("ArrowLeft",)),
        Action("pan_right", "Right", "Pan right", ("ArrowRight",)),
        Action("pan_up", "Up", "Pan up", ("ArrowUp",)),
        Action("pan_down", "Down", "Pan down", ("ArrowDown",)),
        Action("view:V1", "V1", "Front view only", ("1",)),
        Action("view:V2", "V2", "Side view only", ("2",)),
        Action("view:V3D", "V3D", "3D view only", ("3",)),
        Action("view:all", "All", "Both views and the 3D view", ("4",)),
    )
}


def _chord(key: str, shift: bool) -> str:
    """The table's spelling of a key press: letters lower case, ``Shift+`` from the Shift flag alone (with Caps
    Lock on, the browser sends "Z" without Shift, which is still undo)."""
    if len(key) == 1 and key.isalpha():
        return f"Shift+{key.lower()}" if shift else key.lower()
    return key


def _build_keymap() -> dict:
    keymap = {}
    for action in ACTIONS.values():
        for key in action.keys:
            if key in keymap:
                raise ValueError(f"key {key!r} is bound to both {keymap[key]!r} and {action.name!r}")
            keymap[key] = action.name
    return keymap


#: key chord -> action name
KEYMAP = _build_keymap()
#: actions that Ctrl or Cmd chords also trigger (Ctrl+Z undoes as in every editor)
_MODIFIED = {"z": "undo", "Shift+z": "redo", "y": "redo", "s": "save"}


def action_for(key: str, shift: bool = False, ctrl: bool = False, meta: bool = False) -> str | None:
    """The action a key press triggers, or None.

    Parameters
    ----------
    key : ``KeyboardEvent.key`` as ipycanvas sends it
    shift, ctrl, meta : the modifier flags of the event
    """
    if not isinstance(key, str) or not key:
        return None
    chord = _chord(key, shift)
    if ctrl or meta:
        return _MODIFIED.get(chord)
    if chord in KEYMAP:
        return KEYMAP[chord]
    # Shift changes no other action: "Shift+b" is "b", and "Shift+=" arrives as "+"
    return KEYMAP.get(chord.removeprefix("Shift+"))


def _show(key: str) -> str:
    if key.startswith("Shift+"):
        return "Shift+" + _show(key.removeprefix("Shift+"))
    return key.upper() if len(key) == 1 else key
