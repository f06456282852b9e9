"""Data shipped with the package: the sample character "Pip" (drawn by this project, CC0)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def sample_path() -> Path:
    """The bundled sample document (``sample.json``, its drawings ``front.png`` and ``side.png`` beside it)."""
    return Path(str(resources.files(__package__).joinpath("sample", "sample.json")))


def sample_document():
    """The bundled sample character as a :class:`~ortho_widgets.document.Document` (8 parts, A-pose)."""
    from ..document import Document

    return Document.load(sample_path())


def sample_truth():
    """The 3D mesh the sample's drawings were drawn from (``trimesh.Trimesh``, document world coordinates)."""
    import trimesh

    return trimesh.load(Path(str(resources.files(__package__).joinpath("sample", "truth.ply"))), process=False)
