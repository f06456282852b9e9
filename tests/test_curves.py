"""Skeleton curves: Catmull-Rom through the key points, arc-length sampling, rotation-minimising frames."""

import numpy as np
import pytest

from ortho_widgets.geometry.curves import (
    SkeletonCurve,
    SkeletonCurves,
    remove_coincident,
    rotation_minimizing_frames,
)


def perpendicular(vectors: np.ndarray) -> np.ndarray:
    """(c, 3) unit vectors -> (c, 3) unit vectors perpendicular to them."""
    helper = np.where(np.abs(vectors[:, 1:2]) < 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    normal = np.cross(vectors, helper)
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)


def test_curve_passes_through_its_key_points():
    keys = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [3.0, 2.5, -1.0], [4.0, 0.0, 0.0]])
    curve = SkeletonCurve(keys)
    positions, _ = curve.evaluate(curve.key_point_fractions())
    np.testing.assert_allclose(positions, keys, atol=1e-9)


def test_samples_are_evenly_spaced_by_arc_length():
    keys = np.array([[0.0, 0.0, 0.0], [0.1, 1.0, 0.0], [3.0, 1.2, 0.0]])  # very uneven key spacing
    curve = SkeletonCurve(keys)
    positions, _ = curve.evaluate(np.linspace(0, 1, 60))
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    assert steps.std() / steps.mean() < 0.01
    assert steps.sum() == pytest.approx(curve.length, rel=1e-3)


def test_straight_key_points_give_a_straight_curve_with_constant_tangent():
    keys = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 3.0, 0.0]])
    positions, tangents = SkeletonCurve(keys).evaluate(np.linspace(0, 1, 20))
    np.testing.assert_allclose(positions[:, [0, 2]], 0.0, atol=1e-12)
    np.testing.assert_allclose(tangents, [[0.0, 1.0, 0.0]] * 20, atol=1e-9)


def test_tangents_are_unit_and_match_finite_differences():
    keys = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 0.0, 1.0]])
    curve = SkeletonCurve(keys)
    t = np.linspace(0, 1, 400)
    positions, tangents = curve.evaluate(t)
    np.testing.assert_allclose(np.linalg.norm(tangents, axis=1), 1.0)
    secant = np.diff(positions, axis=0)
    secant /= np.linalg.norm(secant, axis=1, keepdims=True)
    assert np.min(np.sum(secant * tangents[:-1], axis=1)) > 0.99


def test_a_curve_samples_the_same_bit_for_bit_alone_and_anywhere_in_a_batch():
    # the reactive model re-runs one part alone and promises a full run's result: a curve's samples may not
    # depend on the curves before it (their arc lengths, its index). The turn-back's middle sample lies on the
    # turn, where the tangent's sign is round-off
    rng = np.random.default_rng(3)
    turn = np.array([[0.66, 1.35, 0.59], [0.6574, 1.35, 0.59], [0.66, 1.35, 0.59]])
    others = [np.cumsum(rng.normal(size=(n, 3)) * 7.0, axis=0) for n in rng.integers(2, 9, size=20)]
    t = np.linspace(0.0, 1.0, 5)
    alone = SkeletonCurves([turn]).evaluate(t)
    for place in (0, 3, 8, 20):
        batch = SkeletonCurves(others[:place] + [turn] + others[place:]).evaluate(t)
        for got, want in zip(batch, alone, strict=True):
            assert np.array_equal(got[place], want[0])
    batch = SkeletonCurves(others).evaluate(t)
    for index, points in enumerate(others):
        for got, want in zip(batch, SkeletonCurve(points).evaluate(t), strict=True):
            assert np.array_equal(got[index], want)


def test_coincident_key_points_are_dropped_and_refused_when_left():
    keys = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    assert len(remove_coincident(keys, 1e-9)) == 2
    with pytest.raises(ValueError, match="coincide"):
        SkeletonCurve(keys)


def test_frames_do_not_twist_on_a_helix():
    # on a helix a Frenet frame spins; a rotation-minimising frame's twist rate about the tangent is ~0
    angle = np.linspace(0, 4 * np.pi, 40)
    keys = np.column_stack((np.cos(angle), angle * 0.3, np.sin(angle)))
    curve = SkeletonCurve(keys)
    _, tangents = curve.evaluate(np.linspace(0, 1, 400))
    normals, binormals = rotation_minimizing_frames(tangents[None], perpendicular(tangents[:1]))
    normals, binormals = normals[0], binormals[0]
    np.testing.assert_allclose(np.sum(normals * tangents, axis=1), 0.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    np.testing.assert_allclose(np.cross(tangents, normals), binormals, atol=1e-12)
    # twist: the binormal's change has no component along the previous normal beyond round-off of the step
    twist = np.sum(np.diff(normals, axis=0) * binormals[:-1], axis=1)
    assert np.abs(twist).max() < 1e-3


def test_frames_do_not_flip_on_a_u_turn():
    angle = np.linspace(0, np.pi, 30)
    keys = np.column_stack((np.cos(angle), np.sin(angle), np.zeros_like(angle)))
    _, tangents = SkeletonCurve(keys).evaluate(np.linspace(0, 1, 80))
    normals, _ = rotation_minimizing_frames(tangents[None], perpendicular(tangents[:1]))
    # consecutive normals stay close: no sudden flip anywhere
    assert np.min(np.sum(normals[0, 1:] * normals[0, :-1], axis=1)) > 0.99
