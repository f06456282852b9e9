"""Defaults and thresholds of the local refinement, in one place (pixels unless said otherwise)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RefinementSettings:
    """The few numbers the refinement step depends on; ``docs/method.md`` says how each was chosen.

    Region-based boundary extraction (:mod:`~ortho_widgets.refinement.regions`)

    Attributes
    ----------
    region_share : a connected area of paper belongs to a part's region when at least this share of the
        part's skeleton samples lie in it
    region_min_seeds : ... and at least this many samples
    max_crossings : a ray passes at most this many ignored lines (stray lines, occluders' outlines)

    Occlusion (:mod:`~ortho_widgets.refinement.occlusion`)

    outline_tolerance_px : a ray's hit this close to another part's boundary lies on that part's outline
    depth_margin_px : a part is nearer to the camera than another where its skeleton is nearer by more
        than this (converted to world units with the view's scale)
    twin_distance_px : two parts are twins in a view (left and right limbs seen from the side) when one's
        projected skeleton stays this close to the other's ...
    twin_width_ratio : ... and their widths in the other view differ by at most this factor
    passed_reach : past an occluder or a stray line (a line inside the part) a ray searches at most this
        many times the part's visible boundary distance around its sample on that side

    dip_span : share of a part's samples over which each side's boundary profile is closed (grey-level
        closing along the skeleton): a narrowing shorter than that is a dip candidate, a longer one is kept
    dip_ratio : a hit shorter than this times the closed profile is a dip (a line crossing the part), and
        its ray reads on to a line near the profile ...
    dip_tolerance : ... whose centre lies within this share of the profile (plus 3 px)

    Addition strokes (:mod:`~ortho_widgets.refinement.additions`)

    addition_window : a ray's crossing with an addition stroke counts for its skeleton sample when the
        crossing's nearest skeleton sample is at most this many samples away

    Eq. 5 fit (:mod:`~ortho_widgets.refinement.fit`, :mod:`~ortho_widgets.refinement.sections`)

    weight_edge, weight_addition : least-squares weights of a boundary sample found on an edge or an edge
        mark, and on an addition stroke (a sample with no boundary weighs nothing)
    prior_weight : weight of the base mesh's radii at every sample (keeps the fit determined where
        nothing was measured)
    end_hold : weight of the base mesh's radii past a profile's first and last measured samples, where
        the spline would otherwise carry on its trend
    smoothing : weight of the B-spline's second differences (pixels squared per coefficient)
    fit_sweeps : at most this many Gauss-Newton sweeps of the fit (the side support is linearised in each;
        later sweeps only for parts whose a and b are coupled or whose hidden samples need their bound)

    End caps (:mod:`~ortho_widgets.refinement.erosion`)

    cap_rings_min, cap_rings_max : rings of a deformed cap between its rim and its apex
    cap_margin_rings : tube rings above the deepest cut that the Laplacian editing may still move
    erosion_reach : an erosion stroke shapes the end it is nearest to only when it comes within this many of
        that end's half-widths in the stroke's view (its outline there) of the end's centre, and its cap
        reaches at most this many of them out of the end (a view that sees the end nearly end-on magnifies a
        stroke's heights)
    """

    region_share: float = 0.2
    region_min_seeds: int = 3
    max_crossings: int = 6
    outline_tolerance_px: float = 2.5
    depth_margin_px: float = 1.0
    twin_distance_px: float = 4.0
    twin_width_ratio: float = 1.3
    passed_reach: float = 1.5
    dip_span: float = 0.5
    dip_ratio: float = 0.8
    dip_tolerance: float = 0.2
    addition_window: int = 2
    weight_edge: float = 1.0
    weight_addition: float = 4.0
    prior_weight: float = 1e-3
    end_hold: float = 0.2
    smoothing: float = 2.0
    fit_sweeps: int = 3
    cap_rings_min: int = 3
    cap_rings_max: int = 24
    cap_margin_rings: int = 2
    erosion_reach: float = 3.0

    def __post_init__(self) -> None:
        if not 0.0 < self.region_share <= 1.0:
            raise ValueError(f"region_share must be in (0, 1], got {self.region_share}")
        for name in ("max_crossings", "region_min_seeds", "fit_sweeps", "cap_rings_min", "cap_margin_rings"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        if self.cap_rings_max < self.cap_rings_min:
            raise ValueError(
                f"cap_rings_max ({self.cap_rings_max}) must not be below cap_rings_min ({self.cap_rings_min})"
            )


#: the refinement's thresholds as the reconstruction uses them (measured choices: ``docs/method.md``)
SETTINGS = RefinementSettings()
