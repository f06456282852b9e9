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

DEGREE = 3


@dataclass(frozen=True)
class SplineBasis:
    """A clamped cubic B-spline basis on [0, 1] evaluated at a skeleton's samples.

    Attributes
    ----------
    t : (s,) float, the sample parameters (``np.linspace(0, 1, s)``)
    knots : (n + 4,) float, clamped uniform knots
    design : (s, n) float, basis function j at sample i
    penalty : (n, n) float, the roughness penalty: ``c @ penalty @ c`` is the spline's squared second
        derivative integrated over [0, 1], in units of the knot spacing (see :func:`spline_basis`)
    """

    t: np.ndarray
    knots: np.ndarray
    design: np.ndarray
    penalty: np.ndarray

    @property
    def size(self) -> int:
        """n, the number of coefficients."""
        return self.design.shape[1]

    def fit(self, values, weights, smoothing: float) -> np.ndarray:
        """Penalised least-squares coefficients of b profiles at once.

        Minimises ``sum_i w_i (B c - v)_i^2 + smoothing * c @ penalty @ c`` for each profile.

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
        values = np.where(weights > 0, values, 0.0)
        weighted = self.design.T[None, :, :] * weights[:, None, :]  # (b, n, s)
        normal = weighted @ self.design + smoothing * self.penalty
        return np.linalg.solve(normal, weighted @ values[:, :, None])[..., 0]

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
    for array in (t, knots, design, penalty):
        array.setflags(write=False)
    return SplineBasis(t, knots, design, penalty)
