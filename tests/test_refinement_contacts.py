"""What a part's refinement reads of another, and when that changes (refinement/contacts.py)."""

import numpy as np

from ortho_widgets.refinement.contacts import Contacts, occluder_matrix, readers, turn_order
from ortho_widgets.refinement.occlusion import Silhouettes
from ortho_widgets.refinement.settings import SETTINGS

MARGIN = 0.01  # world units: the refinement's depth margin in these tests


def vertical_part(x: float, depth: float, *, half_width: float = 5.0, probes=()) -> Contacts:
    """A part whose skeleton runs down column ``x`` (rows 0 to 100), its silhouette ``half_width`` px
    either side, at one ``depth``; ``probes`` are the (k, 2) pixels where its rays asked."""
    rows = np.linspace(0.0, 100.0, 11)
    origins = np.column_stack((np.full_like(rows, x), rows))
    corners = [
        [[x - half_width, a], [x + half_width, a], [x + half_width, b], [x - half_width, b]]
        for a, b in zip(rows[:-1], rows[1:], strict=True)
    ]
    silhouette = Silhouettes.from_corners(corners, np.zeros(10, int), np.full(10, depth))
    probes = np.asarray(probes, dtype=np.float64).reshape(-1, 2)
    return Contacts(
        origins,
        np.full(len(rows), depth),
        1.0,
        np.array([x - half_width, 0.0]),
        np.array([x + half_width, 100.0]),
        silhouette,
        silhouette,
        probes,
        np.full(len(probes), depth),
    )


def test_a_part_reads_a_nearer_part_only_where_its_probes_change_sides():
    # the far part's ray stopped at column 46, inside the near part's silhouette (columns 45 to 55)
    far = vertical_part(40.0, 0.0, probes=[[46.0, 50.0]])
    near = vertical_part(50.0, 1.0)
    nudged = vertical_part(50.5, 1.0)  # the probe stays inside
    moved = vertical_part(56.0, 1.0)  # the probe is now outside (beyond the 2.5 px tolerance)
    assert readers([far], [0.0], (near, 1.0), (nudged, 1.0), SETTINGS, margin=MARGIN).tolist() == [False]
    assert readers([far], [0.0], (near, 1.0), (moved, 1.0), SETTINGS, margin=MARGIN).tolist() == [True]
    # a part removed, or added, changes what covered the probe
    assert readers([far], [0.0], (near, 1.0), (None, 1.0), SETTINGS, margin=MARGIN).tolist() == [True]
    assert readers([far], [0.0], (None, 1.0), (near, 1.0), SETTINGS, margin=MARGIN).tolist() == [True]


def test_a_part_behind_the_reader_is_never_read():
    # the same overlap, but the other part lies farther from the camera: it hides nothing
    reader = vertical_part(40.0, 1.0, probes=[[46.0, 50.0]])
    behind = vertical_part(50.0, 0.0)
    moved = vertical_part(56.0, 0.0)
    assert readers([reader], [0.0], (behind, 1.0), (moved, 1.0), SETTINGS, margin=MARGIN).tolist() == [False]


def test_twins_read_each_other_whatever_their_depth():
    # two limbs on one projected skeleton are twins: a probe on the twin's silhouette keeps its hit
    limb = vertical_part(40.0, 1.0, probes=[[44.0, 50.0]])
    twin = vertical_part(40.0, 0.0)
    apart = vertical_part(40.0 + 2.0 * SETTINGS.twin_distance_px, 0.0)  # no longer a twin
    assert readers([limb], [0.0], (twin, 1.0), (twin, 1.0), SETTINGS, margin=MARGIN).tolist() == [False]
    assert readers([limb], [0.0], (twin, 1.0), (apart, 1.0), SETTINGS, margin=MARGIN).tolist() == [True]


def test_turns_go_nearest_first_and_ties_in_document_order():
    depth = np.array([0.0, 2.0, 2.0 + 1e-13, 1.0])
    assert turn_order(depth).tolist() == [1, 2, 3, 0]
    assert turn_order(depth, index=np.array([0, 5, 4, 1])).tolist() == [2, 1, 3, 0]


def test_an_occluder_is_nearer_by_the_margin_and_overlaps():
    lo = np.array([[0.0, 0.0], [8.0, 0.0], [100.0, 0.0]])
    hi = lo + 5.0
    occluders = occluder_matrix(
        lo, hi, np.array([0.0, 1.0, 1.0]), np.array([0.0, 1.0, 1.0]), np.zeros((3, 3), bool), tolerance=2.5, margin=0.5
    )
    # part 1 (3 px beyond part 0's box, within twice the tolerance, and nearer) may hide part 0; part 2 is far
    assert occluders.tolist() == [[False, True, False], [False, False, False], [False, False, False]]
