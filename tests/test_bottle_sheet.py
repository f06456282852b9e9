"""A real pencil drawing: the Dust3D bottle reference sheet, split, annotated by hand, reconstructed."""

from pathlib import Path

import cv2
import numpy as np

from ortho_widgets import Document, reconstruct
from ortho_widgets.document import Part
from ortho_widgets.geometry.edges import extract_edges
from ortho_widgets.geometry.raster import iou, mesh_silhouette

SHEET = Path(__file__).parent / "data" / "dust3d-bottle-reference-sheet.png"

# clicked along the bottle's middle in each view, bottom to cap (pixels of each half)
FRONT = [[196.0, 700.0], [194.5, 600.0], [191.5, 480.0], [187.0, 400.0], [178.5, 330.0], [176.0, 260.0], [175.5, 215.0]]
SIDE = [[192.0, 700.0], [190.5, 600.0], [187.5, 480.0], [183.0, 400.0], [174.5, 330.0], [172.0, 260.0], [171.5, 215.0]]


def drawn_region(image: np.ndarray) -> np.ndarray:
    """(H, W) bool: the bottle as drawn, bounded by the middle of its pencil lines."""
    lines = extract_edges(image).astype(np.uint8) * 255
    lines = cv2.morphologyEx(lines, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))  # close pencil gaps
    centre_lines = cv2.ximgproc.thinning(lines)
    outside = centre_lines.copy()
    cv2.floodFill(outside, np.zeros((lines.shape[0] + 2, lines.shape[1] + 2), np.uint8), (0, 0), 128)
    return outside != 128


def test_bottle_reconstructs_into_one_closed_mesh_matching_the_drawing():
    doc = Document.from_sheet(SHEET)
    doc.parts.append(Part("bottle", {"front": FRONT, "side": SIDE}))
    result = reconstruct(doc)
    mesh = result.parts["bottle"]
    assert mesh.is_volume
    front = doc.views["front"]
    region = drawn_region(front.pixels)
    region[:, 400:] = False  # nothing of the bottle lies there; keeps any caption out
    silhouette = mesh_silhouette(mesh, doc.cameras["front"], front.shape)
    assert iou(silhouette, region) >= 0.9
