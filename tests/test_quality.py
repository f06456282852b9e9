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

from ortho_widgets.document import Document

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import quality  # noqa: E402

#: (case, document) -> floors: silhouette IoU front, side, volume IoU, and a ceiling on Chamfer distance, each
#: just under what benchmarks/quality.py measured (docs/quality.md; set again with the refined search's dip pass,
#: the hand-placed strokes of quality2, quality3 and sessions 3 to 6, the outline bound, and session 13's edge
#: threshold above the blur's corner weight and rings that enclose their ellipses): a smooth human in T-pose, a
#: smooth quadruped, a low-poly toy (not closed: voxel volume IoU), and the penguin's refined document (edge marks
#: and erosion strokes on its feet, background marks on its wings' creases); the whole pipeline (``refine=True``)
#: on the document with alignment strokes only and on the one with refinement strokes
FLOORS = {
    ("human_man", "doc.json"): {"front": 0.955, "side": 0.96, "volume": 0.828, "chamfer": 0.0043},
    ("human_man", "doc_refined.json"): {"front": 0.964, "side": 0.968, "volume": 0.85, "chamfer": 0.004},
    ("spot", "doc.json"): {"front": 0.96, "side": 0.947, "volume": 0.839, "chamfer": 0.01},
    ("spot", "doc_refined.json"): {"front": 0.95, "side": 0.968, "volume": 0.878, "chamfer": 0.0081},
    ("platformer", "doc.json"): {"front": 0.971, "side": 0.985, "volume": 0.88, "chamfer": 0.0102},
    ("platformer", "doc_refined.json"): {"front": 0.964, "side": 0.983, "volume": 0.864, "chamfer": 0.01},
    ("penguin", "doc_refined.json"): {"front": 0.972, "side": 0.97, "volume": 0.912, "chamfer": 0.006},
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


def test_a_case_on_pencil_keeps_its_calibration_and_strokes():
    doc = Document.load(BENCHMARKS / "cases" / "chick" / "doc.json")
    truth = quality.load_truth("chick")
    drawings = quality.pencil_drawings(doc, truth)
    pencil = quality.on_pencil(doc, drawings)
    for view in ("front", "side"):
        ink, drawn = doc.views[view], pencil.views[view]
        assert drawn.origin == ink.origin and drawn.pixels_per_unit == ink.pixels_per_unit
        assert drawn.pixels.shape == ink.pixels.shape
        assert 180 < np.median(drawn.pixels) < 250  # grey paper, not the ink drawing's white
    assert pencil.parts == doc.parts
    score, result, _ = quality.score(pencil, truth, refine=True, repeat=1)
    assert set(result.parts) == set(doc.part_names) and score.volume > 0.8
    moved = doc.copy()
    moved.views["side"].pixels_per_unit *= 1.1
    with pytest.raises(ValueError, match="side: the pencil drawing's calibration"):
        quality.on_pencil(moved, drawings)
