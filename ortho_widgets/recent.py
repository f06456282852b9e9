"""Bounded caches of recent results: what an edit leaves alone is not computed again.

The pipeline's inputs are never edited in place (documents, their pixel arrays, a reconstruction's part
geometry), so a result can be looked up by the identity of the objects it came from; the objects are kept
with the result, so that no other object can take their ids while it is held.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any


class Recent:
    """The results of the last ``size`` distinct keys; the oldest goes first when a new one comes."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._entries: dict[Hashable, tuple[Any, tuple]] = {}

    def get(self, key: Hashable, compute: Callable[[], Any], keep: tuple = ()) -> Any:
        """The result stored under ``key``, else ``compute()``'s, stored with the objects ``keep`` (those
        whose ids the key holds, see :func:`ids`)."""
        entry = self._entries.get(key)
        if entry is not None:
            return entry[0]
        value = compute()
        if len(self._entries) >= self.size:
            self._entries.pop(next(iter(self._entries)))
        self._entries[key] = (value, keep)
        return value


def ids(objects) -> tuple[int, ...]:
    """The identities of ``objects``, as a key of :meth:`Recent.get` (pass the objects as ``keep``)."""
    return tuple(map(id, objects))
