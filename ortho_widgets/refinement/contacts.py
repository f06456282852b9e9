"""Which parts' refinement reads which: what an incremental update must re-run, decided exactly.

In one view the refined search of part p (:func:`~ortho_widgets.refinement.search.refine_view`) reads
another part q only through three questions, asked at p's *probes* (every hit its rays made, and its
skeleton samples):

* may q hide p (:func:`occluder_matrix`: boxes of first hits overlapping, q nearer somewhere, not twins)?
* are p and q twins (:func:`~ortho_widgets.refinement.occlusion.twins`)?
* does a probe lie on or inside q's silhouette, and is q nearer there? The silhouette p sees is q's
  first hits' when p's turn (nearest part first) comes before q's, else q's refined one.

Part p's refined boundary is a function of its own inputs and of these answers, and each part's turn
follows from its own skeleton; so when an edit changes part q, p needs a re-run only where one of those
answers changes at one of p's probes (:func:`readers`). A part re-run that way changes the answers of
others only if its refined boundary moved. Re-running until no answer changes gives every part exactly
the boundary a full reconstruction gives it (by induction over the parts' turns).

Pixel ``(x, y)``: x right, y down. Depths are world units toward the camera, larger is nearer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .occlusion import Silhouettes, coverage, twins
from .settings import RefinementSettings

#: depths (world units) are compared to this many decimals when ordering the parts nearest first
DEPTH_DECIMALS = 9
#: (px) a skeleton sample this close to a nearer part's silhouette is covered by it: a sample exactly on
#: a silhouette's edge (parts drawn with one stroke) is then covered whatever the round-off
ROUND_OFF_PX = 1e-6


@dataclass(frozen=True)
class Contacts:
    """One part in one view, as the other parts' refinement sees it and as it sees them.

    Attributes
    ----------
    origins : (s, 2) float, its projected skeleton samples (pixels)
    depth : (s,) float, their depths (a part seen end-on: its nearest, throughout)
    width : its width in the other view (world units, NaN if unknown): the twin test's
    lo, hi : (2,) float, the pixel box of its skeleton samples and first hits
    first, final : its silhouettes from its first hits and from its refined boundary
    probes : (k, 2) float, where its rays asked whether another part hides them (pixels)
    probe_depth : (k,) float, the depth of each probe's skeleton sample
    """

    origins: np.ndarray
    depth: np.ndarray
    width: float
    lo: np.ndarray
    hi: np.ndarray
    first: Silhouettes
    final: Silhouettes
    probes: np.ndarray
    probe_depth: np.ndarray


def turn_order(depth, *, index=None) -> np.ndarray:
    """(c,) sort keys of c parts' turns, nearest first: ``argsort`` of it is the refinement's order.

    ``depth`` (c, s) or (c,) mean depths; parts at one depth (copies drawn with the same front stroke,
    seen from the side) go in document order (``index``, (c,) int; default their order here), also when
    their depths differ by round-off (a part reconstructed alone, the others from context).
    """
    depth = np.asarray(depth, dtype=np.float64)
    mean = depth.mean(axis=1) if depth.ndim == 2 else depth
    index = np.arange(len(mean)) if index is None else np.asarray(index)
    return np.lexsort((index, -np.round(mean, DEPTH_DECIMALS)))


def occluder_matrix(lo, hi, depth_low, depth_high, twin, *, tolerance: float, margin: float) -> np.ndarray:
    """(c, c) bool: ``[p, q]`` when part q may hide part p in a view.

    Parameters
    ----------
    lo, hi : (c, 2) float, each part's pixel box (skeleton samples and first hits)
    depth_low, depth_high : (c,) float, each part's least and greatest skeleton depth
    twin : (c, c) bool, twins never hide each other
    tolerance : pixels added to every box; margin : world units by which q must come nearer
    """
    lo, hi = np.asarray(lo) - tolerance, np.asarray(hi) + tolerance
    overlap = (lo[:, None] <= hi[None]).all(axis=-1) & (hi[:, None] >= lo[None]).all(axis=-1)
    nearer = np.asarray(depth_high)[None, :] > np.asarray(depth_low)[:, None] + margin
    occluders = nearer & overlap & ~twin
    np.fill_diagonal(occluders, False)
    return occluders


def readers(
    candidates: list[Contacts],
    positions: list[float],
    before: tuple[Contacts | None, float],
    after: tuple[Contacts | None, float],
    settings: RefinementSettings,
    *,
    margin: float,
) -> np.ndarray:
    """(n,) bool: which of the n ``candidates`` read something else of a part that changed from ``before``
    to ``after`` (each ``(contacts or None, its document position)``; None: the part did not exist).

    ``positions`` are the candidates' document positions (the tie-break of their turns); ``margin`` is
    the refinement's depth margin in world units for this view.
    """
    n = len(candidates)
    if n == 0:
        return np.zeros(0, bool)
    was, now = (_answers(candidates, tuple(positions), state, settings, margin) for state in (before, after))
    probe_owner, origin_owner = _owners(candidates)
    owner = np.concatenate((probe_owner, probe_owner, origin_owner))  # the layout of :func:`_answers`
    return np.bincount(owner[was != now], minlength=n) > 0


def _owners(candidates) -> tuple[np.ndarray, np.ndarray]:
    """The candidate each of their concatenated probes, and each of their concatenated skeleton samples,
    belongs to."""
    index = np.arange(len(candidates))
    return (
        np.repeat(index, [len(c.probes) for c in candidates]),
        np.repeat(index, [len(c.origins) for c in candidates]),
    )


#: answers of recent (candidates, part) states: the state before an edit was the state after the last one
_ANSWERS: dict[tuple, tuple] = {}


def _answers(candidates, positions: tuple, state, settings: RefinementSettings, margin: float) -> np.ndarray:
    """The three answers (see the module) at every probe of every candidate, for the part ``state``.

    Returns (k_all,) bool: the candidates' probes hidden by it, their probes on its silhouette as a
    twin's, their skeleton samples hidden by it (candidate by candidate within each group).
    """
    contacts, position = state
    key = (id(contacts), position, tuple(map(id, candidates)), positions, margin, id(settings))
    cached = _ANSWERS.get(key)
    if cached is not None:
        return cached[0]
    probes = np.concatenate([c.probes for c in candidates])
    origins = np.concatenate([c.origins for c in candidates])
    probe_owner, origin_owner = _owners(candidates)
    hidden, doubled, origin_hidden = (np.zeros(len(a), bool) for a in (probes, probes, origins))
    if contacts is not None:
        occluder, twin, sees_first = _relations(candidates, positions, state, settings, margin)
        involved = occluder | twin  # a candidate q may neither hide nor twin reads nothing of it
        probe_near = np.concatenate([c.probe_depth for c in candidates]) + margin
        origin_near = np.concatenate([c.depth for c in candidates]) + margin
        for first, silhouette in ((True, contacts.first), (False, contacts.final)):
            at = np.flatnonzero(involved[probe_owner] & (sees_first[probe_owner] == first))
            inside, nearer = coverage(
                probes[at], silhouette, tolerance=settings.outline_tolerance_px, nearer_than=probe_near[at]
            )
            hidden[at], doubled[at] = nearer & occluder[probe_owner[at]], inside & twin[probe_owner[at]]
            at = np.flatnonzero(occluder[origin_owner] & (sees_first[origin_owner] == first))
            origin_hidden[at] = coverage(origins[at], silhouette, tolerance=ROUND_OFF_PX, nearer_than=origin_near[at])[
                1
            ]
    answers = np.concatenate((hidden, doubled, origin_hidden))
    if len(_ANSWERS) >= 64:
        _ANSWERS.pop(next(iter(_ANSWERS)))
    _ANSWERS[key] = (answers, contacts, candidates)  # the objects are kept so that their ids stay theirs
    return answers


def _relations(candidates, positions, state, settings: RefinementSettings, margin: float):
    """(occluder, twin, sees_first), each (n,) bool, of the candidates and the part ``state`` (contacts,
    position): it may hide them, it is their twin, their turn comes before its. None if it is None."""
    contacts, position = state
    if contacts is None:
        return None
    n = len(candidates)
    batch = [*candidates, contacts]
    twin = twins(
        np.stack([c.origins for c in batch]),
        np.array([c.width for c in batch]),
        distance_px=settings.twin_distance_px,
        width_ratio=settings.twin_width_ratio,
        among=np.arange(n + 1) == n,
    )
    occluder = occluder_matrix(
        np.stack([c.lo for c in batch]),
        np.stack([c.hi for c in batch]),
        np.array([c.depth.min() for c in batch]),
        np.array([c.depth.max() for c in batch]),
        twin,
        tolerance=settings.outline_tolerance_px,
        margin=margin,
    )[:n, n]
    order = turn_order(np.array([c.depth.mean() for c in batch]), index=np.array([*positions, position]))
    rank = np.empty(n + 1, np.intp)
    rank[order] = np.arange(n + 1)
    return occluder, twin[:n, n], rank[:n] < rank[n]
