"""Valid documents that once broke the reconstruction, found by fuzzing it on real drawings (random parts and
strokes within the format's rules): each now gives closed, outward, finite meshes and says what it ignored."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ortho_widgets import Document, reconstruct
from ortho_widgets.base_mesh.sweep import signed_volumes
from ortho_widgets.data import sample_path

CASES = Path(__file__).resolve().parents[1] / "benchmarks" / "cases"
DRAWINGS = {"sample": sample_path(), "dog": CASES / "dog" / "doc.json", "female": CASES / "female" / "doc.json"}


def on_drawings(name: str, front, side, erosions=()) -> Document:
    """The drawings of ``name`` with one part ``fz`` (its key points, erosion strokes as (view, points))."""
    data = Document.load(DRAWINGS[name]).to_dict()
    part = {"name": "fz", "alignment": {"front": front, "side": side}}
    part["erosions"] = [{"view": view, "points": points} for view, points in erosions]
    data["parts"] = [part]
    doc = Document.from_dict(data, base_dir=DRAWINGS[name].parent)
    assert doc.validate() == [] and doc.image_problems() == []
    return doc


def closed_outward_finite(result) -> bool:
    mesh = result.parts["fz"]
    return bool(np.isfinite(mesh.vertices).all()) and mesh.is_volume and mesh.volume > 0


def test_a_skeleton_folding_back_on_itself_is_not_swept_inside_out():
    # two nearly coincident key points, then a turn: the tube came out with inward normals (volume < 0)
    doc = on_drawings("sample", [[356, 56], [356, 56], [356, 57]], [[323, 57], [322, 56], [305, 56]])
    for refine in (False, True):
        assert closed_outward_finite(reconstruct(doc, refine=refine))


def test_a_skeleton_that_stops_and_turns_back_has_finite_frames():
    # first and last key points equal: the tangent vanishes at the turn, where an odd sample count lands
    doc = on_drawings("dog", [[253, 65], [217, 31], [253, 65]], [[449, 65], [449, 31], [449, 65]])
    for samples, ring in ((5, 4), (40, 32)):
        assert closed_outward_finite(reconstruct(doc, samples=samples, ring=ring))


@pytest.mark.parametrize(
    "drawings, front, side, stroke, samples, ring, why",
    [
        # the cap's lateral and outward axes are parallel in the side view: the frame was singular (LinAlgError)
        (
            "sample",
            [[23, 83], [198, 83], [158, 83]],
            [[263, 83], [265, 83], [311, 83]],
            [[270, 113], [235, 83]],
            40,
            32,
            "that view sees the end end-on or edge-on",
        ),
        # a stroke along the end's axis has no half on either side (TypeError)
        (
            "dog",
            [[80, 512], [293, 512], [344, 512]],
            [[295, 512], [257, 512], [255, 512]],
            [[262, 512], [292, 512]],
            4,
            6,
            "it reaches neither side of the end's axis",
        ),
    ],
)
def test_an_erosion_stroke_that_cannot_shape_its_cap_is_ignored_with_a_warning(
    drawings, front, side, stroke, samples, ring, why
):
    result = reconstruct(on_drawings(drawings, front, side, [("side", stroke)]), samples=samples, ring=ring)
    assert closed_outward_finite(result)
    assert any(f"erosion stroke in the side view is ignored: {why}" in w for w in result.warnings)


@pytest.mark.parametrize("samples, ring", [(5, 6), (40, 32)])
def test_an_erosion_stroke_magnified_by_an_end_on_view_is_held_to_the_parts_size(samples, ring):
    # the front view sees the end nearly end-on, which magnified the stroke's heights: the cap reached 3.4 units
    # out in depth, on drawings 1.2 units across
    doc = on_drawings("female", [[108, 61], [55, 0]], [[415, 61], [44, 0]], [("front", [[332, 279], [139, 190]])])
    eroded = reconstruct(doc, samples=samples, ring=ring)
    assert closed_outward_finite(eroded)
    assert any("its heights are scaled down" in w for w in eroded.warnings)
    assert np.abs(eroded.parts["fz"].vertices).max() < 2.0


def test_an_erosion_stroke_is_held_to_its_ends_half_width_in_its_view_not_to_its_depth():
    # the part recedes in depth, and its first end ring is 0.22 units from its centre in the front view but 1.31 in
    # depth: 3 radii counted in that depth let the stroke, drawn across the page, raise a cap 3.7 units high
    # (drawings 1.2 units across)
    stroke = [[42, 447], [206, 433], [258, 372], [420, 317]]
    doc = on_drawings("female", [[338, 132], [414, 72]], [[20, 132], [328, 72]], [("front", stroke)])
    result = reconstruct(doc)
    assert closed_outward_finite(result)
    assert any("its heights are scaled down" in w for w in result.warnings)
    assert np.abs(result.parts["fz"].vertices).max() < 2.0


def test_an_erosion_stroke_far_from_both_ends_is_ignored_with_a_warning():
    doc = on_drawings("sample", [[280, 100], [280, 60]], [[287, 100], [287, 60]], [("front", [[60, 500], [100, 480]])])
    result = reconstruct(doc)
    assert closed_outward_finite(result)
    assert any("is ignored: it passes no nearer than" in w for w in result.warnings)


def test_an_erosion_dab_is_ignored_so_the_model_matches_a_full_run():
    # five clicks on one pixel: a profile of round-off, which the Laplacian editing amplified 10^14 times. In the
    # fuzzer's document (with eleven parts) the model's update and a full run came out 10 px apart; with the
    # sample's own parts the round-off happens to agree, so the warning is what fails without the fix
    from ortho_widgets.model import Model

    doc = Document.load(DRAWINGS["sample"])
    dab = [[177.5022966329767, 504.19856913785185]] * 5
    outline = [[287.9, 523.1], [239.9, 535.8], [206.4, 511.2], [217.0, 468.9]]
    data = doc.to_dict()
    foot = next(part for part in data["parts"] if part["name"] == "foot_r")
    foot["erosions"] = [{"view": "side", "points": dab}, {"view": "front", "points": outline}]
    doc = Document.from_dict(data, base_dir=DRAWINGS["sample"].parent)
    result = reconstruct(doc)
    assert any("is 0.0 px long, too short to outline a cap" in w for w in result.warnings)
    model = Model(doc)
    assert model.move_point("foot_l", "side", 1, (168.79136959383592, 499.6))
    full = reconstruct(model.document)
    for name, mesh in full.parts.items():
        np.testing.assert_allclose(model.parts[name].vertices, mesh.vertices, atol=1e-9, err_msg=name)


def test_a_one_part_update_of_the_model_equals_a_full_run_at_a_coarse_resolution():
    # a skeleton that stops and turns back, with its turn on the middle one of 5 samples: where the sample fell
    # (a hair before or after the turn) depended on the part's place among the others, which rounded its arc
    # fractions, so the section there faced the other way when the model re-ran the part alone (0.16 units)
    from ortho_widgets.model import Model

    case = json.loads((Path(__file__).parent / "data" / "fuzz_model_mismatch.json").read_text())
    data = Document.load(DRAWINGS[case["drawings"]]).to_dict()
    data["parts"] = case["parts"]
    doc = Document.from_dict(data, base_dir=DRAWINGS[case["drawings"]].parent)
    model = Model(doc, **case["options"])
    _, name, view, index, point, _ = case["edit"]
    assert model.move_point(name, view, index, tuple(point))
    full = reconstruct(model.document, **case["options"])
    for part, mesh in full.parts.items():
        np.testing.assert_allclose(model.parts[part].vertices, mesh.vertices, atol=1e-9, err_msg=part)


def test_an_erosion_stroke_where_the_skeleton_turns_back_is_ignored_with_a_warning():
    # the skeleton turns back at both ends, so the tube rings next to each end lie beyond it: re-spacing them up to
    # the stroke divided by their span, floored at 1e-12, and put them 10^15 units out (the cap then fell back to
    # planar, after an overflow in the cotangent weights)
    front = [[417, 172], [417, 173], [405, 187], [417, 172], [437, 177]]
    side = [[410, 172], [410, 174], [410, 188], [410, 173], [410, 176]]
    strokes = [
        ("side", [[442, 144], [454, 162], [452, 191], [455, 211], [431, 216], [413, 225], [394, 226], [374, 208]]),
        ("front", [[56, 350], [109, 319], [99, 348], [78, 320], [92, 348], [144, 327]]),
    ]
    result = reconstruct(on_drawings("female", front, side, strokes))
    assert closed_outward_finite(result)
    assert any("the tube does not run inward from that end" in w for w in result.warnings)


def test_an_erosion_stroke_where_the_skeleton_turns_back_sizes_no_absurd_array():
    # the same on a three-sample skeleton that doubles back in the front view: the re-spaced tube, 10^9 units out,
    # passed the fold check here (by round-off), and the outline bound then asked for 1.92 TiB (MemoryError)
    case = json.loads((Path(__file__).parent / "data" / "fuzz_erosion_turning_back.json").read_text())
    data = Document.load(DRAWINGS[case["drawings"]]).to_dict()
    data["parts"] = case["parts"]
    result = reconstruct(Document.from_dict(data, base_dir=DRAWINGS[case["drawings"]].parent), **case["options"])
    assert closed_outward_finite(result)
    assert any("the tube does not run inward from that end" in w for w in result.warnings)


def test_a_hidden_samples_floor_seen_obliquely_does_not_blow_up_the_tube():
    # found as a "runaway cap", but the cap is left planar (its editing folds) and it is the tube: the skeleton
    # doubles back across the paper, 17 of its 40 samples near the stroke count as cap and lose their front edges,
    # and there the side view's floors behind the other part met the semi-axis that view sees at cos 0.13 while the
    # other sat near zero; the Gauss-Newton step, its slopes read at that zero, gave the whole residual to the
    # first: 7.7 times the floor, and the mesh reached 4.1 units out (1.6 without the stroke)
    data = Document.load(DRAWINGS["sample"]).to_dict()
    stroke = [[239, 196], [295, 203], [252, 188], [249, 207], [220, 256], [248, 217], [289, 223], [274, 224]]
    paper = {"view": "front", "kind": "background", "points": [[560, 0], [402, 222], [218, 510], [125, 560]]}
    data["parts"] = [
        {
            "name": "fz",
            "alignment": {
                "front": [[470, 499], [497, 23], [173, 541], [74, 336]],
                "side": [[470, 499], [245, 23], [2, 541], [51, 336]],
            },
            "erosions": [{"view": "front", "points": stroke}],
            "marks": [{**paper, "width": 47.1}],
        },
        {
            "name": "other",
            "alignment": {
                "front": [[183, 262], [177, 364], [183, 262], [177, 364], [183, 262]],
                "side": [[498, 262], [484, 364], [13, 262], [20, 364], [331, 262]],
            },
        },
    ]
    result = reconstruct(Document.from_dict(data, base_dir=DRAWINGS["sample"].parent))
    assert closed_outward_finite(result)
    assert np.abs(result.parts["fz"].vertices).max() < 2.0


def test_a_tube_that_encloses_no_volume_is_named_in_a_warning():
    # a skeleton that runs down and comes back to within 0.05 px of where it began: sampled at its two ends only,
    # its tube is two coincident rings facing opposite ways, a closed surface around nothing (the fuzzer's
    # zero-volume parts, all at 2 or 3 samples)
    doc = on_drawings("sample", [[300, 200], [300, 230], [300, 200.05]], [[287, 200], [287, 230], [287, 200.05]])
    coarse = reconstruct(doc, refine=False, samples=2, ring=5)
    mesh = coarse.parts["fz"]
    assert abs(signed_volumes(mesh.vertices[None], mesh.faces)[0]) < 1e-12
    assert any("'fz': its tube encloses no volume" in w for w in coarse.warnings)
    default = reconstruct(doc, refine=False)
    assert closed_outward_finite(default) and default.parts["fz"].volume > 1e-5
    assert not any("encloses no volume" in w for w in default.warnings)


@pytest.mark.parametrize("refine", [False, True])
def test_a_part_over_blank_paper_nearly_end_on_in_one_view_stays_inside_the_drawings(refine):
    # fuzzer seed 64491: along the sample's top edge, mostly along X, over blank paper; the side view sees it
    # almost end-on (projected tangent 0.33, |sin| 0.37 between the measured directions), and its tube reached
    # 4.07 units in depth on drawings 1.6 units wide (refined: Y = 2.45 above the image's top, 1.43)
    doc = on_drawings("sample", [[534.0, 15.6], [41.7, 77.6]], [[354.6, 15.6], [520.4, 77.6]])
    result = reconstruct(doc, refine=refine)
    assert any("no edge found" in warning for warning in result.warnings)
    assert_inside_the_images(doc, result.parts["fz"])


def assert_inside_the_images(doc, mesh):
    """The mesh lies in the world box the two images span (neither drawing's side view is flipped)."""
    low, high = mesh.bounds
    front, side = doc.views["front"], doc.views["side"]
    assert not side.flip  # Z = -(x - origin) / scale
    x = (np.array([0, front.shape[1]]) - front.origin[0]) / front.pixels_per_unit
    z = -(np.array([side.shape[1], 0]) - side.origin[0]) / side.pixels_per_unit
    y = (front.origin[1] - np.array([front.shape[0], 0])) / front.pixels_per_unit
    eps = 1e-9  # vertices the bound stops on a wall lie there to round-off
    assert x[0] - eps <= low[0] and high[0] <= x[1] + eps, (low, high, x)
    assert z[0] - eps <= low[2] and high[2] <= z[1] + eps, (low, high, z)
    assert y[0] - eps <= low[1] and high[1] <= y[1] + eps, (low, high, y)


def test_a_tube_the_image_box_flattens_is_told_to_lie_inside_the_drawing():
    # fuzzer seeds 66799 and 66811: two sections from corner to corner of both images, each on a corner of
    # the box; the box presses them flat, and the warning had blamed a skeleton that runs back on itself
    doc = on_drawings("dog", [[512.0, 19.0], [0.0, 120.0]], [[512.0, 19.0], [0.0, 120.0]])
    for refine in (False, True):
        flat = reconstruct(doc, refine=refine, samples=2, ring=5)
        mesh = flat.parts["fz"]
        assert abs(signed_volumes(mesh.vertices[None], mesh.faces)[0]) < 1e-12
        assert any(
            "'fz': its tube encloses no volume (it lies along the edge of the drawing" in w for w in flat.warnings
        )
        assert not any("runs back along itself" in w for w in flat.warnings)
        default = reconstruct(doc, refine=refine)
        assert closed_outward_finite(default) and not any("encloses no volume" in w for w in default.warnings)
        assert_inside_the_images(doc, default.parts["fz"])


@pytest.mark.parametrize("refine", [False, True])
def test_a_part_of_one_point_in_a_corner_of_the_images_stays_inside_them(refine):
    # coincident key points get a short vertical skeleton through the point, 10 px each way: at the images' top
    # corner its upper half stood outside, and 641 vertices with it, up to 10 px (a helper's review)
    doc = on_drawings("sample", [[0.0, 0.0], [0.0, 0.0]], [[560.0, 0.0], [560.0, 0.0]])
    result = reconstruct(doc, refine=refine)
    assert any("'fz': its key points coincide" in warning for warning in result.warnings)
    assert closed_outward_finite(result)  # a quarter of a tube along the corner, closed
    assert_inside_the_images(doc, result.parts["fz"])
