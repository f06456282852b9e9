"""Build the bundled sample character "Pip": its 3D truth, its two ink drawings and its document.

Pip is drawn by this project (CC0): eight generalized cylinders with rounded ends in an A-pose
(head, torso, two arms, two legs, two feet pointing at the viewer). The drawings are made with
``ortho_widgets.synth`` from the truth mesh, and the alignment strokes are the parts' axes as a user
would click them: tip to tip, a few key points each. Run from the repository root:

    python scripts/make_sample.py
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import trimesh

from ortho_widgets.synth import draw_views

OUT = Path(__file__).resolve().parents[1] / "ortho_widgets" / "data" / "sample"
SIZE = (560, 560)
PIXELS_PER_UNIT = 360.0

# name: (key points (n, 3), half width seen in front, half depth seen in side)
PARTS = {
    "head": ([[0.0, 1.00, 0.0], [0.0, 1.13, 0.0], [0.0, 1.30, 0.0]], 0.125, 0.12),
    "torso": ([[0.0, 0.50, 0.0], [0.0, 0.72, 0.005], [0.0, 0.97, 0.0]], 0.15, 0.10),
    "arm_r": ([[-0.17, 0.92, 0.0], [-0.27, 0.74, 0.0], [-0.36, 0.55, 0.02]], 0.042, 0.045),
    "arm_l": ([[0.17, 0.92, 0.0], [0.27, 0.74, 0.0], [0.36, 0.55, 0.02]], 0.042, 0.045),
    "leg_r": ([[-0.075, 0.56, 0.0], [-0.085, 0.32, 0.0], [-0.09, 0.07, 0.0]], 0.055, 0.06),
    "leg_l": ([[0.075, 0.56, 0.0], [0.085, 0.32, 0.0], [0.09, 0.07, 0.0]], 0.055, 0.06),
    "foot_r": ([[-0.09, 0.04, -0.05], [-0.09, 0.04, 0.16]], 0.045, 0.04),
    "foot_l": ([[0.09, 0.04, -0.05], [0.09, 0.04, 0.16]], 0.045, 0.04),
}


def rounded_tube(keys, width: float, depth: float, samples: int = 96, ring: int = 64) -> trimesh.Trimesh:
    """A tube along the polyline through ``keys`` (smoothed) with elliptic sections and rounded ends."""
    keys = np.asarray(keys, dtype=np.float64)
    seg = np.linalg.norm(np.diff(keys, axis=0), axis=1)
    knots = np.concatenate(([0.0], np.cumsum(seg))) / seg.sum()
    t = np.linspace(0.0, 1.0, samples)
    centres = np.column_stack([np.interp(t, knots, keys[:, i]) for i in range(3)])
    for _ in range(20):  # smooth the polyline's corners, keeping the ends
        centres[1:-1] = 0.25 * centres[:-2] + 0.5 * centres[1:-1] + 0.25 * centres[2:]
    tangent = np.gradient(centres, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    # the section's width axis: perpendicular to the tangent, as horizontal as the tangent allows
    up = np.where(np.abs(tangent[:, 1:2]) > 0.7, [[0.0, 0.0, 1.0]], [[0.0, 1.0, 0.0]])
    across = np.cross(tangent, up)
    across /= np.linalg.norm(across, axis=1, keepdims=True)
    other = np.cross(tangent, across)
    profile = (1.0 - np.abs(2.0 * t - 1.0) ** 6) ** (1.0 / 6.0)  # flat along the part, rounded at the ends
    angle = np.linspace(0.0, 2.0 * np.pi, ring, endpoint=False)
    # the front view sees the X extent: width along whichever section axis is closer to X
    x_like = np.abs(across[:, 0:1]) >= np.abs(other[:, 0:1])
    a = np.where(x_like, width, depth) * profile[:, None]
    b = np.where(x_like, depth, width) * profile[:, None]
    offsets = (a * np.cos(angle))[..., None] * across[:, None] + (b * np.sin(angle))[..., None] * other[:, None]
    vertices = (centres[:, None] + offsets).reshape(-1, 3)
    faces = []
    for i in range(samples - 1):
        k = np.arange(ring)
        p, q = i * ring + k, i * ring + (k + 1) % ring
        faces.append(np.column_stack((p, q, p + ring)))
        faces.append(np.column_stack((q, q + ring, p + ring)))
    mesh = trimesh.Trimesh(vertices, np.concatenate(faces), process=True)  # merges the collapsed tips
    mesh.fix_normals()
    return mesh


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    parts = {name: rounded_tube(*spec) for name, spec in PARTS.items()}
    truth = trimesh.util.concatenate(list(parts.values()))
    drawings = draw_views(truth, size=SIZE, pixels_per_unit=PIXELS_PER_UNIT, line_width=2.0)
    document = drawings.save_images(OUT)
    cameras = drawings.cameras
    document["parts"] = [
        {
            "name": name,
            "alignment": {
                view: np.round(cameras[view].project(np.asarray(keys, dtype=np.float64)), 1).tolist()
                for view in ("front", "side")
            },
        }
        for name, (keys, _, _) in PARTS.items()
    ]
    (OUT / "sample.json").write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    truth.export(OUT / "truth.ply")
    print(f"wrote {OUT}: {len(parts)} parts, truth volume {sum(p.volume for p in parts.values()):.4f}")


if __name__ == "__main__":
    main()
