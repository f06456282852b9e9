"""The paper's local refinement: addition and erosion strokes, marks, occlusion, Eq. 5."""


def refine_boundaries(doc, parts, cameras, fields, skeletons, boundaries) -> list:
    """Adjust the boundary samples in place from annotations; returns warnings."""
    return []


def refine_meshes(doc, parts, cameras, fields, skeletons, boundaries, result) -> None:
    """Adjust the part meshes in place (end caps, Eq. 5 fit)."""
