"""Undo and redo: two stacks of document snapshots, each labelled with the action that left it."""

from __future__ import annotations


class History:
    """The documents before each settled change (undo) and after each undone one (redo).

    A snapshot is the :class:`~ortho_widgets.document.Document` object itself: the model never edits a
    document it has published (see :mod:`ortho_widgets.model.edits`), so restoring a snapshot restores the
    document exactly. A new change clears the redo stack.
    """

    def __init__(self) -> None:
        self._undo: list[tuple[object, str]] = []
        self._redo: list[tuple[object, str]] = []

    def record(self, before, label: str) -> None:
        """A change labelled ``label`` left document ``before``."""
        self._undo.append((before, label))
        self._redo.clear()

    def undo_target(self):
        """The document an undo restores, or None when there is nothing to undo."""
        return self._undo[-1][0] if self._undo else None

    def redo_target(self):
        """The document a redo restores, or None when there is nothing to redo."""
        return self._redo[-1][0] if self._redo else None

    def back(self, current) -> None:
        """An undo from ``current`` happened: move the top entry to the redo stack."""
        _, label = self._undo.pop()
        self._redo.append((current, label))

    def forward(self, current) -> None:
        """A redo from ``current`` happened: move the top redo entry back to the undo stack."""
        _, label = self._redo.pop()
        self._undo.append((current, label))

    @property
    def undo_labels(self) -> list[str]:
        """The labels of the undoable changes, oldest first (the last one is what :meth:`Model.undo` undoes)."""
        return [label for _, label in self._undo]

    @property
    def redo_labels(self) -> list[str]:
        """The labels of the redoable changes, the next redo last."""
        return [label for _, label in self._redo]

    def __len__(self) -> int:
        return len(self._undo)
