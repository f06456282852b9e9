"""The errors of the document package: every problem names its field path."""

from __future__ import annotations


class DocumentError(ValueError):
    """A document is invalid; ``problems`` lists what is wrong, one ``"field.path: problem"`` string each.

    ``str(error)`` is the problems, one per line.
    """

    def __init__(self, problems: list[str] | str):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__(self.problems)

    def __str__(self) -> str:
        return "\n".join(self.problems)


class UnknownPartError(DocumentError, KeyError):
    """:meth:`Document.part` was asked for a name no part has (also a ``KeyError``)."""
