"""Put a character mesh into the world frame of the drawings: Y up, facing +Z, feet on Y = 0."""

from __future__ import annotations

import numpy as np
import trimesh

#: rotation about +Y, in degrees, that turns a character facing along each axis to face +Z
_FACING = {"Z": 0.0, "-Z": 180.0, "X": -90.0, "-X": 90.0}


def normalize_mesh(mesh: trimesh.Trimesh, *, front_axis: str = "Z", height: float = 1.0) -> trimesh.Trimesh:
    """A copy of a Y-up character mesh in world coordinates.

    The copy faces +Z (toward the front camera), stands with its lowest point on Y = 0, has its bounding box
    centred on X = 0 and Z = 0, and is scaled uniformly to ``height`` along Y. Unreferenced vertices are
    dropped (they would distort the bounding box).

    Parameters
    ----------
    mesh : trimesh.Trimesh, Y up (``trimesh.load(path, force="mesh")``)
    front_axis : ``"Z"``, ``"-Z"``, ``"X"`` or ``"-X"``: the axis the character faces along in the file
    height : float, the character's height in world units (> 0)

    Returns
    -------
    trimesh.Trimesh
    """
    if not isinstance(mesh, trimesh.Trimesh):
        raise TypeError(
            f"mesh must be a trimesh.Trimesh, got {type(mesh).__name__}; load files with "
            "trimesh.load(path, force='mesh')"
        )
    if front_axis not in _FACING:
        raise ValueError(f"front_axis must be one of {sorted(_FACING)}, got {front_axis!r}")
    height = float(height)
    if not np.isfinite(height) or height <= 0:
        raise ValueError(f"height must be a positive number, got {height}")
    result = mesh.copy()
    result.remove_unreferenced_vertices()
    if len(result.faces) == 0:
        raise ValueError("mesh has no faces")
    result.apply_transform(trimesh.transformations.rotation_matrix(np.radians(_FACING[front_axis]), [0, 1, 0]))
    low, high = result.bounds
    if high[1] - low[1] <= 0:
        raise ValueError("mesh has no extent along Y: is it Y up?")
    scale = height / (high[1] - low[1])
    shift = -np.array([(low[0] + high[0]) / 2, low[1], (low[2] + high[2]) / 2])
    transform = np.diag([scale, scale, scale, 1.0])
    transform[:3, 3] = shift * scale
    result.apply_transform(transform)
    return result
