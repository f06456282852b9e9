"""Region-based boundary extraction: the paper around a part's skeleton, bounded by the drawing's lines.

The paper (section "Overview") lets a user "add extra edge information ... with the help of our
region-based boundary extraction" without saying how regions are found. Here a drawing's edge mask is
split into connected components: ink with 8-connectivity, paper with 4-connectivity, so that a line one
pixel wide separates the paper on its two sides. With a strip of paper added around the image, the
adjacency graph of these components is a tree (Rosenfeld, "Adjacency in digital pictures", 1974) whose
root is the paper outside the drawing: each component lies inside exactly one other.

A part's *region* is the paper components that hold a good share of its skeleton samples. An ink
component is *enclosed* by the region when one of its ancestors in the tree belongs to the region: it is
a line drawn inside the part (a seam, a pocket, a button, an eye) that reaches nowhere else. The
boundary search ignores such a line unless the part's own rays meet it on both sides of the skeleton
(then it surrounds the skeleton: an outline, not a stray line). Lines that touch the part's outline (a
belt drawn across) are not enclosed and still count; a background mark over their junction makes them so.

Pixel ``(x, y)``: x right, y down; pixel ``(row, col)`` covers ``[col, col + 1) x [row, row + 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order

from ..recent import Recent

#: pixel classes of :attr:`RegionMap.classes`
PAPER, INK, OUTSIDE = 0, 1, 2


@dataclass(frozen=True)
class RegionMap:
    """The component tree of one edge mask.

    Attributes
    ----------
    ink : (H + 2, W + 2) int32, ink component labels (1 ..), 0 on paper; the mask padded by one pixel
    paper : (H + 2, W + 2) int32, paper component labels (1 ..), 0 on ink
    n_paper : number of paper labels (including the unused label 0)
    root : the paper label of the outside (the padding strip and everything it touches)
    ancestors : (n_ink, depth) int, for each ink label its ancestors in the tree, nearest first, as node
        ids (paper label p is node p, ink label e is node ``n_paper + e``), -1 past the root
    """

    ink: np.ndarray
    paper: np.ndarray
    n_paper: int
    root: int
    ancestors: np.ndarray

    @classmethod
    def from_mask(cls, mask) -> RegionMap:
        mask = np.asarray(mask, dtype=bool)
        if mask.ndim != 2:
            raise ValueError(f"mask must have shape (H, W), got {mask.shape}")
        padded = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2), np.uint8)
        padded[1:-1, 1:-1] = mask
        n_ink, ink = cv2.connectedComponents(padded, connectivity=8, ltype=cv2.CV_32S)
        n_paper, paper = cv2.connectedComponents(1 - padded, connectivity=4, ltype=cv2.CV_32S)
        root = int(paper[0, 0])
        # ink-paper adjacency, looked up around the ink pixels only (the padding keeps +-1 in range)
        rows, cols = np.divmod(np.flatnonzero(padded), padded.shape[1])
        own = ink[rows, cols]
        neighbours = np.concatenate([paper[rows + dy, cols + dx] for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0))])
        owners = np.tile(own, 4)
        touching = neighbours > 0
        keys = np.unique(owners[touching].astype(np.int64) * n_paper + neighbours[touching])
        nodes = n_paper + n_ink
        ink_nodes, paper_nodes = n_paper + keys // n_paper, keys % n_paper
        graph = coo_matrix((np.ones(len(keys)), (ink_nodes, paper_nodes)), shape=(nodes, nodes)).tocsr()
        _, predecessors = breadth_first_order(graph, root, directed=False, return_predecessors=True)
        predecessors = np.where(predecessors < 0, -1, predecessors)
        chain = [predecessors[n_paper + np.arange(n_ink)]]
        chain[0][0] = -1  # label 0 is paper, not an ink component
        while (chain[-1] >= 0).any():
            previous = chain[-1]
            chain.append(np.where(previous >= 0, predecessors[np.maximum(previous, 0)], -1))
        return cls(ink, paper, int(n_paper), root, np.stack(chain[:-1] or chain, axis=1))

    def _pixels(self, points) -> np.ndarray:
        """Flat indices into the (raveled) padded label images of (..., 2) pixel points (or of a pair (x, y) of (...)
        arrays).

        A point off the image or NaN is clamped into the padding strip (``fmax`` ignores NaN), whose
        labels are the answers there: ink 0, paper ``root``.
        """
        if isinstance(points, tuple):
            x, y = points
        else:
            points = np.asarray(points, dtype=np.float64)
            x, y = points[..., 0], points[..., 1]
        h, w = self.ink.shape
        col = np.floor(np.fmin(np.fmax(x, -1.0), w - 2.0)).astype(np.intp)
        row = np.floor(np.fmin(np.fmax(y, -1.0), h - 2.0)).astype(np.intp)
        return row * w + col + (w + 1)

    def ink_at(self, points) -> np.ndarray:
        """(...) ink labels under (..., 2) pixel points (or (x, y)); 0 on paper, off the image or at NaN points."""
        return self.ink.ravel().take(self._pixels(points))  # (take: fancy indexing is slower)

    def paper_at(self, points) -> np.ndarray:
        """(...) paper labels under (..., 2) pixel points; the outside off the image, 0 on ink."""
        return self.paper.ravel().take(self._pixels(points))

    @cached_property
    def classes(self) -> np.ndarray:
        """(H + 2, W + 2) uint8, each pixel's class: :data:`PAPER` (inside the drawing), :data:`INK` or
        :data:`OUTSIDE` (the paper the image border reaches, the padding strip included)."""
        classes = (self.ink > 0).view(np.uint8)
        classes[self.paper == self.root] = OUTSIDE
        return classes

    def classes_at(self, points) -> np.ndarray:
        """(...) :attr:`classes` under (..., 2) pixel points (or (x, y)); :data:`OUTSIDE` off the image."""
        return self.classes.ravel().take(self._pixels(points))

    def part_regions(self, origins, *, share: float, min_seeds: int) -> np.ndarray:
        """Which paper components make up each part's region.

        Parameters
        ----------
        origins : (c, s, 2) float, pixels of the parts' skeleton samples
        share, min_seeds : a component is in a part's region when it holds at least
            ``max(min_seeds, share * s)`` of the part's samples; the outside never is

        Returns
        -------
        region : (c, n_paper) bool
        """
        return self.regions_of(self.paper_at(np.asarray(origins, dtype=np.float64)), share=share, min_seeds=min_seeds)

    def regions_of(self, labels, *, share: float, min_seeds: int) -> np.ndarray:
        """:meth:`part_regions` from the (c, s) paper labels of the parts' skeleton samples (:meth:`paper_at`)."""
        c, s = labels.shape
        counts = np.bincount(
            (np.arange(c)[:, None] * self.n_paper + labels).ravel(), minlength=c * self.n_paper
        ).reshape(c, self.n_paper)
        region = counts >= max(min_seeds, share * s)
        region[:, 0] = False
        region[:, self.root] = False
        return region

    def enclosed(self, region: np.ndarray) -> np.ndarray:
        """(c, n_ink) bool: the ink components inside each part's (c, n_paper) region (see the module)."""
        c = len(region)
        n_ink = len(self.ancestors)
        indicator = np.concatenate((region, np.zeros((c, n_ink + 1), bool)), axis=1)
        # -1 (past the root) indexes the last, always False, column
        return indicator[:, self.ancestors].any(axis=-1)


_MAPS = Recent(32)


def region_map(mask: np.ndarray) -> RegionMap:
    """:class:`RegionMap` of an edge mask, computed once per mask object (masks are never edited in place)."""
    return _MAPS.get(id(mask), lambda: RegionMap.from_mask(mask), keep=(mask,))
