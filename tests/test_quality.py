"""Quality regression on four hand-annotated benchmark cases (``benchmarks/cases/``, ``docs/quality.md``).

Each case is reconstructed from its documents and compared with its ground-truth mesh by the same code that
writes ``docs/quality.md`` (``benchmarks/quality.py``). The floors sit just under what that benchmark measured,
so a change that makes the models worse fails here; one that makes them better should raise the floors.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from ortho_widgets.document import Document
from ortho_widgets.geometry.raster import mesh_silhouette

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import quality  # noqa: E402

#: (case, document) -> floors: silhouette IoU front, side, volume IoU, and a ceiling on Chamfer distance, each
#: just under what benchmarks/quality.py measured (docs/quality.md; raised with the refined search's dip pass,
#: the hand-placed strokes of quality2, quality3 and sessions 3 to 6, and the outline bound): a smooth human in
#: T-pose, a smooth quadruped, a low-poly toy (not closed: voxel volume IoU), and the penguin's refined document
#: (edge marks and erosion strokes on its feet, background marks on its wings' creases); the whole pipeline
#: (``refine=True``) on the document with alignment strokes only and on the one with refinement strokes
FLOORS = {
    ("human_man", "doc.json"): {"front": 0.96, "side": 0.953, "volume": 0.83, "chamfer": 0.0042},
    ("human_man", "doc_refined.json"): {"front": 0.964, "side": 0.96, "volume": 0.847, "chamfer": 0.0041},
    ("spot", "doc.json"): {"front": 0.963, "side": 0.945, "volume": 0.84, "chamfer": 0.01},
    ("spot", "doc_refined.json"): {"front": 0.945, "side": 0.967, "volume": 0.872, "chamfer": 0.0082},
    ("platformer", "doc.json"): {"front": 0.97, "side": 0.98, "volume": 0.868, "chamfer": 0.0105},
    ("platformer", "doc_refined.json"): {"front": 0.962, "side": 0.98, "volume": 0.86, "chamfer": 0.0102},
    ("penguin", "doc_refined.json"): {"front": 0.97, "side": 0.97, "volume": 0.908, "chamfer": 0.0062},
}


@pytest.mark.parametrize(("case", "document"), sorted(FLOORS), ids=lambda v: str(v))
def test_quality_stays_above_its_floor(case, document):
    floors = FLOORS[(case, document)]
    doc = Document.load(BENCHMARKS / "cases" / case / document)
    score, result, targets = quality.score(doc, quality.load_truth(case), refine=True, repeat=1)
    assert set(result.parts) == set(doc.part_names)
    assert all(mesh.is_volume for mesh in result.parts.values())
    assert score.silhouette["front"] >= floors["front"]
    assert score.silhouette["side"] >= floors["side"]
    assert score.volume >= floors["volume"]
    assert score.chamfer <= floors["chamfer"]


def test_cases_are_complete_and_credited():
    names = quality.case_names()
    assert len(names) >= 8
    for name in names:
        folder = BENCHMARKS / "cases" / name
        for file in ("doc.json", "doc_refined.json", "front.png", "side.png", "truth.ply", "SOURCES.md"):
            assert (folder / file).is_file(), f"{name}: {file} missing"
        source = quality.case_source(name)
        assert source.get("licence") and source.get("credit"), f"{name}: SOURCES.md lacks licence or credit"
        base = Document.load(folder / "doc.json")
        refined = Document.load(folder / "doc_refined.json")
        # the refined document adds strokes to the same parts and skeletons
        assert base.part_names == refined.part_names
        for a, b in zip(base.parts, refined.parts, strict=True):
            for view in ("front", "side"):
                assert (a.alignment[view] == b.alignment[view]).all()
        assert quality.count_strokes(refined) > quality.count_strokes(base)


def _shapes_in(doc):
    """Closed shapes in ``doc``'s world, 86 px across, about the drawings' centre: a box, the cylinder (along Y)
    inscribed in it, a box twice as wide in X, and the box's two halves split in X, each filling a half in Z."""
    half, centre = 0.1, [0.0, 0.5, 0.0]
    box = trimesh.creation.box(extents=[2 * half] * 3)
    cylinder = trimesh.creation.cylinder(radius=half, height=2 * half, sections=128)
    cylinder.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    wide = trimesh.creation.box(extents=[4 * half, 2 * half, 2 * half])
    halves = [trimesh.creation.box(extents=[half, 2 * half, half]) for _ in range(2)]
    halves[0].apply_translation([-half / 2, 0.0, -half / 2])
    halves[1].apply_translation([half / 2, 0.0, half / 2])
    shapes = {"box": box, "cylinder": cylinder, "wide": wide, "halves": halves}
    for mesh in (box, cylinder, wide, *halves):
        mesh.apply_translation(centre)
    return shapes


def _losses(doc, made, truth):
    targets = {v: mesh_silhouette(truth, doc.cameras[v], doc.views[v].pixels.shape[:2]) for v in ("front", "side")}
    losses = quality.volume_losses(doc, made if isinstance(made, list) else [made], truth, targets)
    parts = (losses.extra_inside, losses.extra_outside, losses.missed_sections, losses.missed_junctions)
    assert sum(parts) + losses.missed_outside == pytest.approx(1.0 - losses.iou, abs=1e-12)
    return losses


def test_volume_losses_put_each_shortfall_where_it_lies():
    doc = Document.load(BENCHMARKS / "cases" / "makehuman" / "doc.json")  # its cameras: 430 px per unit
    shapes = _shapes_in(doc)
    same = _losses(doc, shapes["box"], shapes["box"])
    assert same.iou == 1.0
    # a cylinder in a box: the same silhouettes, the corners missed inside the part's own hull (1 - pi / 4)
    corners = _losses(doc, shapes["cylinder"], shapes["box"])
    assert corners.missed_sections == pytest.approx(1 - np.pi / 4, abs=0.01)
    assert corners.missed_junctions + corners.missed_outside + corners.extra_inside + corners.extra_outside < 0.002
    # the box around a cylinder: the corners are extra volume inside the truth's visual hull
    hull = _losses(doc, shapes["box"], shapes["cylinder"])
    assert hull.extra_inside == pytest.approx(1 - np.pi / 4, abs=0.01)
    assert hull.extra_outside + hull.missed_sections + hull.missed_junctions + hull.missed_outside < 0.002
    # twice as wide: the extra half lies outside the truth's silhouette
    wide = _losses(doc, shapes["wide"], shapes["box"])
    assert wide.extra_outside == pytest.approx(0.5, abs=0.01)
    assert wide.extra_inside + wide.missed_sections + wide.missed_junctions + wide.missed_outside < 0.002
    # half as wide: the truth's other half lies outside the reconstruction's silhouette
    narrow = _losses(doc, shapes["box"], shapes["wide"])
    assert narrow.missed_outside == pytest.approx(0.5, abs=0.01)
    assert narrow.extra_inside + narrow.extra_outside + narrow.missed_sections + narrow.missed_junctions < 0.002
    # two parts whose silhouettes together cover the box's but whose own hulls do not: missed between parts
    junction = _losses(doc, shapes["halves"], shapes["box"])
    assert junction.missed_junctions == pytest.approx(0.5, abs=0.01)
    assert junction.extra_inside + junction.extra_outside + junction.missed_sections + junction.missed_outside < 0.002
