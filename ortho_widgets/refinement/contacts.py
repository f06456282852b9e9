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
from functools import lru_cache

import numpy as np

from ..recent import Recent, ids
from .occlusion import Silhouettes, coverage, twin_pairs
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
    """(c,) the c parts' indices in the refinement's order, nearest first.

    ``depth`` (c, s) or (c,) mean depths; parts at one depth (copies drawn with the same front stroke,
    seen from the side) go in document order (``index``, (c,) int; default their order here), also when
    their depths differ by round-off (a part reconstructed alone, the others from context).
    """
    depth = np.asarray(depth, dtype=np.float64)
    # the mean as ndarray.mean computes it (a sum, then a division), without its wrapper
    mean = np.add.reduce(depth, axis=1) / depth.shape[1] if depth.ndim == 2 else depth
    index = np.arange(len(mean)) if index is None else np.asarray(index)
    return np.lexsort((index, _turn_depth(mean)))


def turns_before(mean, index, other_mean, other_index: float) -> np.ndarray:
    """(n,) bool: whether each of n parts (mean depths and document positions, (n,) each) takes its turn
    before another part (its mean depth, a float or one per part, and its position), in :func:`turn_order`'s
    order."""
    key, other = _turn_depth(mean), _turn_depth(np.asarray(other_mean, dtype=np.float64))
    return (key < other) | ((key == other) & (np.asarray(index) < other_index))


def _turn_depth(mean):
    """The primary key of :func:`turn_order` (smaller goes first): minus the rounded mean depth."""
    return -np.asarray(mean).round(DEPTH_DECIMALS)


def occluder_matrix(lo, hi, depth_low, depth_high, twin, *, tolerance: float, margin: float) -> np.ndarray:
    """(c, c) bool: ``[p, q]`` when part q may hide part p in a view (:func:`may_hide`, twins and a part
    itself excepted).

    Parameters
    ----------
    lo, hi : (c, 2) float, each part's pixel box (skeleton samples and first hits)
    depth_low, depth_high : (c,) float, each part's least and greatest skeleton depth
    twin : (c, c) bool, twins never hide each other
    tolerance : pixels added to every box; margin : world units by which q must come nearer
    """
    lo, hi, depth_low, depth_high = (np.asarray(a) for a in (lo, hi, depth_low, depth_high))
    occluders = may_hide(  # p along the rows, q along the columns
        lo[:, None],
        hi[:, None],
        depth_low[:, None],
        lo[None],
        hi[None],
        depth_high[None],
        tolerance=tolerance,
        margin=margin,
    )
    occluders &= ~twin
    np.fill_diagonal(occluders, False)
    return occluders


def may_hide(lo, hi, depth_low, lo_by, hi_by, depth_high_by, *, tolerance: float, margin) -> np.ndarray:
    """bool, of the operands' broadcast shape: whether part q may hide part p: their pixel boxes (``lo``,
    ``hi`` of p and ``lo_by``, ``hi_by`` of q, (..., 2) float), widened by ``tolerance``, overlap and q comes
    nearer than p by more than ``margin`` somewhere (``depth_high_by`` of q against ``depth_low`` of p)."""
    # (logical_and.reduce: ndarray.all's wrapper costs more than the test)
    overlap = np.logical_and.reduce(lo - tolerance <= hi_by + tolerance, axis=-1)
    overlap &= np.logical_and.reduce(hi + tolerance >= lo_by - tolerance, axis=-1)
    return overlap & (depth_high_by > depth_low + margin)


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
    the refinement's depth margin in world units for this view. One view of :func:`readers_in_views`.
    """
    (was, was_at), (now, now_at) = before, after
    return readers_in_views(
        [candidates],
        positions,
        (None if was is None else (was,), was_at),
        (None if now is None else (now,), now_at),
        settings,
        margins=(margin,),
    )


def readers_in_views(candidates, positions, before, after, settings: RefinementSettings, *, margins) -> np.ndarray:
    """(n,) bool: which of n parts read something else, in any of V views, of a part that changed.

    ``candidates``: V lists of the n parts' :class:`Contacts`, one list per view (the parts in the same
    order); ``positions``: their n document positions; ``before``, ``after``: ``(V contacts of the changed
    part, or None if it did not exist; its document position)``; ``margins``: the V views' depth margins
    (world units). The views are asked together, in one batch.
    """
    n = len(candidates[0]) if candidates else 0
    if not n:
        return np.zeros(0, bool)
    flat = [c for view in candidates for c in view]
    rows = tuple(positions) * len(candidates)
    was, now = (_answers(flat, rows, state, settings, tuple(margins)) for state in (before, after))
    return np.bincount(_stacked(flat).answer_owner.compress(was != now) % n, minlength=n) > 0


@dataclass(frozen=True)
class _Stacked:
    """Candidates' contacts, concatenated (probes, skeleton samples) and stacked (one row per candidate)."""

    probes: np.ndarray
    probe_depth: np.ndarray
    probe_owner: np.ndarray
    origins: np.ndarray
    depth: np.ndarray
    origin_owner: np.ndarray
    answer_owner: np.ndarray  # the candidate of each of :func:`_answers`' answers
    rows: np.ndarray  # (n, s, 2) skeleton samples
    width: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    depth_low: np.ndarray
    depth_high: np.ndarray
    depth_mean: np.ndarray


#: recent candidate lists, stacked: an edit re-runs a part or two, the others' contacts stay the same objects
_STACKED = Recent(16)


def _stacked(candidates) -> _Stacked:
    return _STACKED.get(ids(candidates), lambda: _stack(candidates), keep=tuple(candidates))


def _stack(candidates) -> _Stacked:
    index = np.arange(len(candidates))
    probe_owner = np.repeat(index, [len(c.probes) for c in candidates])
    origin_owner = np.repeat(index, [len(c.origins) for c in candidates])
    rows = np.array([c.origins for c in candidates])
    depth = np.array([c.depth for c in candidates])  # (n, s)
    return _Stacked(
        np.concatenate([c.probes for c in candidates]),
        np.concatenate([c.probe_depth for c in candidates]),
        probe_owner,
        rows.reshape(-1, 2),
        depth.reshape(-1),
        origin_owner,
        np.concatenate((probe_owner, probe_owner, origin_owner)),
        rows,
        np.array([c.width for c in candidates]),
        np.array([c.lo for c in candidates]),
        np.array([c.hi for c in candidates]),
        # per row at once, as ndarray.min, max and mean compute each row (a mean: a sum, then a division)
        np.minimum.reduce(depth, axis=1),
        np.maximum.reduce(depth, axis=1),
        np.add.reduce(depth, axis=1) / depth.shape[1],
    )


#: answers of recent (candidates, part) states: the state before an edit was the state after the last one
_ANSWERS = Recent(64)


def _answers(candidates, positions: tuple, state, settings: RefinementSettings, margins: tuple) -> np.ndarray:
    """The three answers (see the module) at every probe of every candidate, for the part ``state``.

    ``candidates``: V lists of n contacts, one after the other (view by view); ``state``: (V contacts or
    None, position). Returns (k_all,) bool: the candidates' probes hidden by it, their probes on its
    silhouette as a twin's, their skeleton samples hidden by it (candidate by candidate within each group).
    """
    parts, position = state
    key = (None if parts is None else ids(parts), position, ids(candidates), positions, margins, id(settings))
    keep = (parts, tuple(candidates), settings)
    return _ANSWERS.get(key, lambda: _new_answers(candidates, positions, state, settings, margins), keep=keep)


def _new_answers(candidates, positions: tuple, state, settings: RefinementSettings, margins: tuple) -> np.ndarray:
    parts, position = state
    batch = _stacked(candidates)
    k = len(batch.probes)
    answers = np.zeros(2 * k + len(batch.origins), bool)
    if parts is None:
        return answers
    hidden, doubled, origin_hidden = answers[:k], answers[k : 2 * k], answers[2 * k :]  # (views: filled in place)
    view, margin = _layout(margins, len(candidates) // len(parts))
    occluder, twin, sees_first = _relations(batch, positions, parts, position, view, margin, settings)
    involved = occluder | twin  # a candidate q may neither hide nor twin reads nothing of it
    # in each view, a candidate whose turn comes first sees the part's first silhouette, the others its
    # final one: every question in one call, each hit against its view's and turn's group (2 view + final)
    pieces = [piece for c in parts for piece in (c.first, c.final)]
    silhouettes = Silhouettes.concatenate(pieces)
    starts = np.add.accumulate([0] + [len(piece) for piece in pieces])
    group = 2 * view + ~sees_first
    # (take: numpy's fancy indexing is slower)
    at = involved.take(batch.probe_owner).nonzero()[0]
    owner = batch.probe_owner.take(at)
    inside, nearer = coverage(
        batch.probes.take(at, axis=0),
        silhouettes,
        tolerance=settings.outline_tolerance_px,
        nearer_than=batch.probe_depth.take(at) + margin.take(owner),
        groups=(group.take(owner), starts),
    )
    hidden[at], doubled[at] = nearer & occluder.take(owner), inside & twin.take(owner)
    at = occluder.take(batch.origin_owner).nonzero()[0]
    owner = batch.origin_owner.take(at)
    origin_hidden[at] = coverage(
        batch.origins.take(at, axis=0),
        silhouettes,
        tolerance=ROUND_OFF_PX,
        nearer_than=batch.depth.take(at) + margin.take(owner),
        groups=(group.take(owner), starts),
    )[1]
    return answers


@lru_cache(maxsize=16)
def _layout(margins: tuple, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(view, margin), each (V n,): the view of each of n candidates per view (stacked view by view) and
    that view's depth margin, of the V views' ``margins`` (read-only, shared)."""
    view = np.arange(len(margins)).repeat(n)
    margin = np.array(margins, dtype=np.float64).take(view)
    view.flags.writeable = margin.flags.writeable = False
    return view, margin


def _relations(batch: _Stacked, positions, parts, position, view, margin, settings: RefinementSettings):
    """(occluder, twin, sees_first), each (k,) bool, of k stacked candidates and the part seen as ``parts``
    (its contacts per view) at document ``position``: in each candidate's ``view`` ((k,) int, with its depth
    ``margin`` (k,)) it may hide the candidate, it is the candidate's twin, the candidate's turn comes first."""
    depth = np.array([c.depth for c in parts])  # (V, s)
    twin = twin_pairs(
        batch.rows,
        batch.width,
        np.array([c.origins for c in parts]).take(view, axis=0),
        np.array([c.width for c in parts]).take(view),
        distance_px=settings.twin_distance_px,
        width_ratio=settings.twin_width_ratio,
    )
    hides = may_hide(
        batch.lo,
        batch.hi,
        batch.depth_low,
        np.array([c.lo for c in parts]).take(view, axis=0),
        np.array([c.hi for c in parts]).take(view, axis=0),
        np.maximum.reduce(depth, axis=1).take(view),
        tolerance=settings.outline_tolerance_px,
        margin=margin,
    )
    occluder = hides & ~twin
    # (as :func:`_stack` takes the candidates' means)
    means = (np.add.reduce(depth, axis=1) / depth.shape[1]).take(view)
    return occluder, twin, turns_before(batch.depth_mean, positions, means, position)
