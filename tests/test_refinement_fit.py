"""Eq. 5 and the cubic B-spline sections: residuals reported per part and view, interpolation between constraints."""

import numpy as np
import pytest
from refinement_scenes import capped_tube, document, part, polygon_mask
from shapes import cameras

from ortho_widgets import reconstruct
from ortho_widgets.data import sample_document
from ortho_widgets.refinement.sections import spline_basis


def test_residuals_per_part_and_view():
    doc = sample_document()
    result = reconstruct(doc)
    assert set(result.fit) == set(doc.part_names)
    for name, per_view in result.fit.items():
        assert set(per_view) == {"front", "side"}
        assert all(0.0 <= value < 2.0 for value in per_view.values()), name  # pixels
    assert all(mesh.is_volume for mesh in result.parts.values())
    assert reconstruct(doc, refine=False).fit == {}


def test_clean_tube_contours_lie_on_its_edges():
    pair = cameras()
    masks = {
        view: polygon_mask(capped_tube(half, 0.3, 1.7, 0.0), pair[view])
        for view, half in (("front", 0.3), ("side", 0.2))
    }
    result = reconstruct(document(masks, [part("p", [[0.0, 0.3, 0.0], [0.0, 1.7, 0.0]])]))
    assert result.parts["p"].is_volume
    assert max(result.fit["p"].values()) < 0.75
    np.testing.assert_allclose(result.geometry["p"].radii[2:-2], np.repeat([[0.3, 0.3, 0.2, 0.2]], 36, 0), rtol=0.02)


def test_spline_reproduces_a_line_across_a_gap():
    basis = spline_basis(40)
    t = basis.t
    values = np.stack((0.2 + 0.1 * t, 0.3 - 0.05 * t))
    weights = np.ones_like(values)
    weights[:, 12:25] = 0.0  # nothing measured here: the penalty alone decides
    fitted = basis.evaluate(basis.fit(values, weights, 2.0))
    np.testing.assert_allclose(fitted, values, atol=1e-9)


def test_spline_bridges_a_gap_smoothly():
    basis = spline_basis(40)
    t = basis.t
    truth = 0.2 + 0.05 * np.sin(2.0 * np.pi * t)
    weights = np.ones(40)
    weights[15:22] = 0.0
    fitted = basis.evaluate(basis.fit(truth[None], weights[None], 2.0))[0]
    np.testing.assert_allclose(fitted, truth, atol=0.004)
    # C2 cubic pieces: the second differences stay as small as the truth's
    assert np.abs(np.diff(fitted, 2)).max() < 2.0 * np.abs(np.diff(truth, 2)).max()


def test_one_view_with_nothing_gives_circular_sections():
    pair = cameras()
    front = polygon_mask(capped_tube(0.3, 0.3, 1.7, 0.0), pair.front)
    masks = {"front": front, "side": np.zeros_like(front)}
    result = reconstruct(document(masks, [part("p", [[0.0, 0.3, 0.0], [0.0, 1.7, 0.0]])]))
    radii = result.geometry["p"].radii[2:-2]
    np.testing.assert_allclose(radii, 0.3, rtol=0.02)
    assert any("'p'" in w and "side" in w for w in result.warnings)
    assert result.parts["p"].is_volume


@pytest.mark.parametrize("samples, ring", [(12, 8), (40, 32), (3, 5)])
def test_refinement_works_at_any_resolution(samples, ring):
    doc = sample_document()
    result = reconstruct(doc, samples=samples, ring=ring)
    assert all(mesh.is_volume for mesh in result.parts.values())


def test_gauss_newton_sweeps_settle_on_a_strongly_coupled_part(monkeypatch):
    """The penguin's beak, seen obliquely by the side view (its a and b both shape the side contour): with
    the residual given whole to a and to b the sweeps overshot and moved its sections 20 px apiece; shared
    between them by their slopes, three sweeps are within a tenth of a pixel of eight."""
    import dataclasses
    from pathlib import Path

    import ortho_widgets.refinement as refinement
    from ortho_widgets.document import Document
    from ortho_widgets.refinement import SETTINGS
    from ortho_widgets.refinement.fit import fit_radii

    calls = []

    def recording(*args, **kwargs):
        calls.append((args, kwargs))
        return fit_radii(*args, **kwargs)

    monkeypatch.setattr(refinement, "fit_radii", recording)
    case = Path(__file__).resolve().parents[1] / "benchmarks" / "cases" / "penguin" / "doc_refined.json"
    reconstruct(Document.load(case))
    (skeletons, boundaries, radii), options = calls[0]
    beak = skeletons.names.index("beak")
    fitted = {
        sweeps: fit_radii(
            skeletons, boundaries, radii, **{**options, "settings": dataclasses.replace(SETTINGS, fit_sweeps=sweeps)}
        )
        for sweeps in (3, 8)
    }
    change_px = np.abs(fitted[3][beak] - fitted[8][beak]).max() * options["scale"]
    assert change_px < 0.1


def test_banded_spline_fit_equals_the_dense_normal_equations():
    basis = spline_basis(40)
    n = basis.size
    penalty = np.zeros((n, n))  # the band storage (upper, LAPACK's) back to the symmetric matrix
    for offset in range(4):
        diagonal = basis.penalty[3 - offset, offset:]
        penalty += np.diag(diagonal, offset) + (np.diag(diagonal, -offset) if offset else 0.0)
    rng = np.random.default_rng(5)
    values, weights = rng.normal(size=(6, 40)), rng.uniform(0.0, 2.0, size=(6, 40))
    weights[:, 10:20] = 0.0
    weighted = basis.design.T[None] * weights[:, None, :]
    dense = np.linalg.solve(weighted @ basis.design + 2.0 * penalty, (weighted @ values[:, :, None]))[..., 0]
    np.testing.assert_allclose(basis.fit(values, weights, 2.0), dense, rtol=1e-9, atol=1e-9)
    # the penalty is the integrated squared second derivative: zero on a line (its coefficients, the Greville
    # abscissae, are the knots' running means), positive on a bend
    line = np.convolve(basis.knots[1:-1], np.ones(3) / 3.0, mode="valid")
    bend = line**2
    assert abs(line @ penalty @ line) < 1e-9 < bend @ penalty @ bend
