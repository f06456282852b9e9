"""One part reconstructed alone, with the others as context, comes out as in a full reconstruction."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ortho_widgets import Document, reconstruct
from ortho_widgets.base_mesh.cross_sections import end_on_samples
from ortho_widgets.data import sample_document

DATA = Path(__file__).parent / "data"
CASES = sorted((Path(__file__).parent.parent / "benchmarks" / "cases").glob("*/doc_refined.json"))


@pytest.fixture(scope="module")
def doc():
    return sample_document()


@pytest.fixture(scope="module")
def full(doc):
    return reconstruct(doc, samples=24, ring=16)


def assert_each_part_alone_equals(doc, full, **resolution):
    for name in doc.part_names:
        alone = reconstruct(doc, parts=[name], context=full, **resolution)
        assert list(alone.parts) == [name]
        # equal up to round-off: a batch of one part and a batch of eight group the arithmetic differently
        np.testing.assert_allclose(
            alone.parts[name].vertices, full.parts[name].vertices, rtol=0, atol=1e-12, err_msg=name
        )
        for view in ("front", "side"):
            np.testing.assert_array_equal(alone.geometry[name].sources[view], full.geometry[name].sources[view])


def test_each_part_alone_with_context_equals_the_full_run(doc, full):
    assert_each_part_alone_equals(doc, full, samples=24, ring=16)


@pytest.mark.parametrize("path", CASES, ids=lambda path: path.parent.name)
def test_each_part_of_an_annotated_case_alone_equals_the_full_run(path):
    # ten characters with addition and erosion strokes and marks: parts hidden behind parts refined
    # later, parts seen end-on on a whole pixel, limbs that twin
    case = Document.load(path)
    assert_each_part_alone_equals(case, reconstruct(case, samples=24, ring=16), samples=24, ring=16)


def test_parts_copied_and_mirrored_come_out_alone_as_together():
    # thirteen parts left by a random run of edits (tests/test_model.py): copies of parts with the same
    # strokes lie at one depth and on each other's silhouettes, so round-off in a batch of one must
    # neither reorder them nor uncover one; a part refined later than another still hides it
    crowd = Document.load(DATA / "duplicated_parts.json")
    assert len(crowd.parts) == 13
    assert_each_part_alone_equals(crowd, reconstruct(crowd, samples=8, ring=8), samples=8, ring=8)


def test_copies_moved_by_whole_pixels_come_out_in_any_batch_as_together():
    # nine parts, copies of two arms moved by whole pixels (one depth margin apart) and two heads, left by a
    # random run of edits: whatever the batch, depths compare alike
    crowd = Document.load(DATA / "moved_copies.json")
    full = reconstruct(crowd, samples=8, ring=8)
    for left_out in crowd.part_names:
        batch = [name for name in crowd.part_names if name != left_out]
        some = reconstruct(crowd, parts=batch, context=full, samples=8, ring=8)
        for name in batch:
            np.testing.assert_allclose(
                some.parts[name].vertices, full.parts[name].vertices, rtol=0, atol=1e-12, err_msg=name
            )


def test_without_context_the_torso_is_not_the_full_runs(doc, full):
    # in the side view the near arm covers the torso: alone, the torso cannot tell the arm's outline from its own
    alone = reconstruct(doc, samples=24, ring=16, parts=["torso"])
    assert np.abs(alone.parts["torso"].vertices - full.parts["torso"].vertices).max() > 0.01


def test_context_at_another_resolution_is_ignored(doc, full):
    alone = reconstruct(doc, samples=30, ring=16, parts=["torso"], context=full)
    reference = reconstruct(doc, samples=30, ring=16, parts=["torso"])
    np.testing.assert_array_equal(alone.parts["torso"].vertices, reference.parts["torso"].vertices)


def test_copies_on_pixel_edges_are_bounded_alike_in_any_batch():
    # eight parts, copies and mirrors of a torso and an arm, left by a random run of edits: their ring
    # vertices fall on pixel edges, where a batch's round-off (1e-16) once decided which side of the
    # outline a vertex lay on, and so whether the outline bound pulled it in (0.003 off)
    crowd = Document.load(DATA / "bounded_copies.json")
    full = reconstruct(crowd, samples=8, ring=8)
    for left_out in crowd.part_names:
        batch = [name for name in crowd.part_names if name != left_out]
        for parts in (batch, [left_out]):
            some = reconstruct(crowd, parts=parts, context=full, samples=8, ring=8)
            for name in parts:
                np.testing.assert_allclose(
                    some.parts[name].vertices, full.parts[name].vertices, rtol=0, atol=1e-12, err_msg=name
                )


def test_a_part_seen_nearly_end_on_comes_out_alone_as_together(doc):
    # across the sample's body, mostly along X: the side view sees it nearly end-on (projected tangent 0.2), so
    # its rays there run along its short projected skeleton, and its sections are read from the envelope they meet
    data = doc.to_dict()
    data["parts"].append(
        {"name": "wand", "alignment": {"front": [[150, 300], [250, 310]], "side": [[300, 300], [318, 310]]}}
    )
    oblique = Document.from_dict(data, base_dir=doc.base_dir)
    full = reconstruct(oblique, samples=24, ring=16)
    assert end_on_samples(full.geometry["wand"].tangents)[1].all()
    assert_each_part_alone_equals(oblique, full, samples=24, ring=16)
