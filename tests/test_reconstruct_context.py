"""One part reconstructed alone, with the others as context, comes out as in a full reconstruction."""

import numpy as np
import pytest

from ortho_widgets import reconstruct
from ortho_widgets.data import sample_document


@pytest.fixture(scope="module")
def doc():
    return sample_document()


@pytest.fixture(scope="module")
def full(doc):
    return reconstruct(doc, samples=24, ring=16)


def test_each_part_alone_with_context_equals_the_full_run(doc, full):
    for name in doc.part_names:
        alone = reconstruct(doc, samples=24, ring=16, parts=[name], context=full)
        assert list(alone.parts) == [name]
        # equal up to round-off: a batch of one part and a batch of eight group the arithmetic differently
        np.testing.assert_allclose(alone.parts[name].vertices, full.parts[name].vertices, rtol=0, atol=1e-12)
        for view in ("front", "side"):
            np.testing.assert_array_equal(alone.geometry[name].sources[view], full.geometry[name].sources[view])


def test_without_context_the_torso_is_not_the_full_runs(doc, full):
    # in the side view the near arm covers the torso: alone, the torso cannot tell the arm's outline from its own
    alone = reconstruct(doc, samples=24, ring=16, parts=["torso"])
    assert np.abs(alone.parts["torso"].vertices - full.parts["torso"].vertices).max() > 0.01


def test_context_at_another_resolution_is_ignored(doc, full):
    alone = reconstruct(doc, samples=30, ring=16, parts=["torso"], context=full)
    reference = reconstruct(doc, samples=30, ring=16, parts=["torso"])
    np.testing.assert_array_equal(alone.parts["torso"].vertices, reference.parts["torso"].vertices)
