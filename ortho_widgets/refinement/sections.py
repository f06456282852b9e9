"""Cross-sections along a skeleton as cubic B-splines: the paper's interpolation between constrained sections.

The paper (section "Cross-section modeling"): a cross-section with at most four constraint points is the
ellipse through them as poles (one point: a circle), and where constrained cross-sections exist, "the
cross-sections between them are calculated with cubic B-spline interpolation". Here each of a section's
four semi-axes (:func:`~ortho_widgets.base_mesh.cross_sections.quadrant_radii`) is a function of the
skeleton parameter t, written as a clamped cubic B-spline with one coefficient per skeleton sample. The
coefficients are fitted to the samples that have a constraint (an edge, a mark, an addition stroke)
with a penalty on the spline's squared second derivative (O'Sullivan's penalised spline; with
equally spaced knots it is the second-difference penalty of Eilers and Marx, "Flexible smoothing with
B-splines and penalties", 1996). Between constrained samples the penalty alone decides, which makes the
fit the smoothest cubic spline through them; where constraints start or stop (an addition stroke that
ends a little off the drawn outline) the profile bends over a few samples instead of kinking.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import BSpline
from scipy.linalg.lapack import dpbsv as _solve_banded

DEGREE = 3


@dataclass(frozen=True)
class SplineBasis:
    """A clamped cubic B-spline basis on [0, 1] evaluated at a skeleton's samples.

    Attributes
    ----------
    t : (s,) float, the sample parameters (``np.linspace(0, 1, s)``)
    knots : (n + 4,) float, clamped uniform knots
    design : (s, n) float, basis function j at sample i
    products : (s, (DEGREE + 1) n) float, per sample the products of the basis functions that overlap there,
        laid out as the upper band of an (n, n) matrix in LAPACK's storage (a cubic's normal matrix has
        DEGREE diagonals above the main one): ``weights @ products`` is the band of ``design.T diag(w) design``
    penalty : (DEGREE + 1, n) float, the roughness penalty in that storage: ``c @ P @ c`` for its (n, n) matrix P
        is the spline's squared second derivative integrated over [0, 1], in units of the knot spacing (see
        :func:`spline_basis`)
    """

    t: np.ndarray
    knots: np.ndarray
    design: np.ndarray
    products: np.ndarray
    penalty: np.ndarray

    @property
    def size(self) -> int:
        """n, the number of coefficients."""
        return self.design.shape[1]

    def fit(self, values, weights, smoothing: float) -> np.ndarray:
        """Penalised least-squares coefficients of b profiles at once.

        Minimises ``sum_i w_i (B c - v)_i^2 + smoothing * c @ P @ c`` for each profile (P: :attr:`penalty`).

        Parameters
        ----------
        values : (b, s) float, the targets (anything where the weight is 0)
        weights : (b, s) float >= 0
        smoothing : float > 0

        Returns
        -------
        coefficients : (b, n) float
        """
        values = np.asarray(values, dtype=np.float64)
        weights = np.asarray(weights, dtype=np.float64)
        n = self.size
        # the normal equations are banded and positive definite (the penalty vanishes only on lines, which
        # two weighted samples fix): a banded Cholesky solve per profile, the bands of all the profiles made in
        # one product (several times faster than dense solves of (b, n, n))
        bands = (weights @ self.products).reshape(len(weights), DEGREE + 1, n)
        bands += smoothing * self.penalty
        right_sides = (np.where(weights > 0, values, 0.0) * weights) @ self.design  # (b, n)
        coefficients = np.empty((len(weights), n))
        for profile, (band, right_side) in enumerate(zip(bands, right_sides, strict=True)):
            _, coefficients[profile], info = _solve_banded(band, right_side, overwrite_ab=True, overwrite_b=True)
            if info != 0:
                raise np.linalg.LinAlgError(f"spline fit: the normal equations are singular (LAPACK info {info})")
        return coefficients

    def evaluate(self, coefficients) -> np.ndarray:
        """(b, n) coefficients -> (b, s) values at the samples."""
        return np.asarray(coefficients) @ self.design.T


@lru_cache(maxsize=16)
def spline_basis(samples: int) -> SplineBasis:
    """The :class:`SplineBasis` for ``samples`` skeleton samples at ``np.linspace(0, 1, samples)``.

    One coefficient per sample (at least the four a cubic needs), so the fit can follow the drawing as
    closely as the samples do and the smoothing comes from the penalty only. The penalty is the
    integral of the squared second derivative (O'Sullivan's), scaled by the cube of the knot spacing so
    that it equals the sum of squared second differences of the coefficients inside the spline: it
    vanishes on straight lines, so a linear profile is reproduced exactly, ends included.
    """
    if samples < 2:
        raise ValueError(f"samples must be at least 2, got {samples}")
    n = max(samples, DEGREE + 1)
    inner = np.linspace(0.0, 1.0, n - DEGREE + 1)
    knots = np.concatenate(([0.0] * DEGREE, inner, [1.0] * DEGREE))
    t = np.linspace(0.0, 1.0, samples)
    design = BSpline.design_matrix(t, knots, DEGREE).toarray()
    # B'' is linear on each knot interval: two Gauss points per interval integrate B''_i B''_j exactly
    h = inner[1] - inner[0]
    gauss = 0.5 * h * (1.0 + np.array([-1.0, 1.0]) / np.sqrt(3.0))
    points = (inner[:-1, None] + gauss[None, :]).ravel()
    curvature = BSpline(knots, np.eye(n), DEGREE).derivative(2)(points)  # (q, n)
    penalty = h**3 * (0.5 * h) * curvature.T @ curvature
    # upper band storage: entry (i, j), i <= j, at row DEGREE + i - j of column j
    products = np.zeros((samples, DEGREE + 1, n))
    band = np.zeros((DEGREE + 1, n))
    for offset in range(DEGREE + 1):
        products[:, DEGREE - offset, offset:] = design[:, : n - offset] * design[:, offset:]
        band[DEGREE - offset, offset:] = np.diagonal(penalty, offset)
    products = products.reshape(samples, -1)
    for array in (t, knots, design, products, band):
        array.setflags(write=False)
    return SplineBasis(t, knots, design, products, band)
