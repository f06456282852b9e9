"""Where along a part its shape departs from the truth: section IoU over the skeleton's ends and middle.

For each listed part of a benchmark case, the part's final mesh and the case's ``truth.ply`` are sliced by the
planes normal to the part's skeleton at each of its samples. The truth's slice is kept within the part's
own slice's box scaled by ``NEIGHBOURHOOD`` about the skeleton (so at a junction it holds the neighbour too).
The sections' IoU is averaged over the skeleton's first ``STRETCH``, its middle and its last ``STRETCH``, and
the part's false area (its slice outside the truth's) is split between them. Prints the tables and writes them into
``docs/quality-cases.md`` (section "sections"). Run from the repository root:

    python benchmarks/sections.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import shapely
import trimesh
from shapely.geometry import LineString, box
from shapely.ops import polygonize

sys.path.insert(0, str(Path(__file__).resolve().parent))
from quality import CASES, SETTINGS, TARGETED, load_truth  # noqa: E402
from report import write_section  # noqa: E402

from ortho_widgets import reconstruct  # noqa: E402
from ortho_widgets.document import Document  # noqa: E402

#: (case, part): the bodies and torsos that hold the most false volume (``docs/quality.md``)
PARTS = (
    ("dog", "body"),
    ("spot", "body"),
    ("human_man", "torso"),
    ("makehuman", "torso"),
    ("chick", "body"),
    ("koala", "body"),
    ("female", "torso"),
)
#: the share of the skeleton's samples that each end stretch holds
STRETCH = 0.2
#: the truth's slice is kept within this many times the part's own slice's box
NEIGHBOURHOOD = 1.6
#: the document each targeted setting reads
FILES = {label: file for label, file, _ in SETTINGS if label in TARGETED}
PERCENT = int(round(100 * STRETCH))


def plane_slice(mesh: trimesh.Trimesh, centre: np.ndarray, axes: np.ndarray, normal: np.ndarray):
    """The region where the plane through (3,) ``centre`` with (3,) ``normal`` cuts a closed mesh, in the plane's
    coordinates along the (2, 3) ``axes`` (a shapely geometry, empty where the plane misses the mesh). Its loops
    are united, so a loop inside another fills it: 18 of the 1120 slices of ``PARTS`` have nested or overlapping
    loops (the chick's body mesh, the female's truth)."""
    segments = trimesh.intersections.mesh_plane(mesh, normal, centre) - centre  # (n, 2, 3)
    planar = np.round(segments @ axes.T, 9)  # (n, 2, 2): ends that meet compare equal
    pieces = [piece for piece in polygonize([LineString(ends) for ends in planar]) if piece.area > 0]
    # a loop that touches itself (a pinched slice) polygonizes to an invalid piece, which GEOS cannot unite
    return shapely.union_all(shapely.make_valid(pieces)) if pieces else shapely.Polygon()


def section_profile(mesh: trimesh.Trimesh, geometry, truth: trimesh.Trimesh) -> np.ndarray:
    """(s, 2) float per skeleton sample: the section's IoU with the truth's nearby slice (NaN where the plane
    misses the part) and the part's slice area outside the truth's (world units squared)."""
    profile = np.full((len(geometry.positions), 2), np.nan)
    for i, (centre, normal, axes) in enumerate(zip(geometry.positions, geometry.tangents, geometry.axes, strict=True)):
        made = plane_slice(mesh, centre, axes, normal)
        if made.is_empty:
            continue
        low_u, low_v, high_u, high_v = NEIGHBOURHOOD * np.asarray(made.bounds)
        true = plane_slice(truth, centre, axes, normal).intersection(box(low_u, low_v, high_u, high_v))
        profile[i] = made.intersection(true).area / made.union(true).area, made.difference(true).area
    return profile


def stretches(profile: np.ndarray) -> dict:
    """Stretch name -> (mean section IoU, share of the false area) over the skeleton's ends and middle."""
    samples = len(profile)
    end = max(1, int(round(STRETCH * samples)))
    parts = {"first": slice(0, end), "middle": slice(end, samples - end), "last": slice(samples - end, samples)}
    false_area = np.nansum(profile[:, 1])
    return {
        name: (float(np.nanmean(profile[rows, 0])), float(np.nansum(profile[rows, 1]) / false_area))
        for name, rows in parts.items()
    }


def stretches_table(setting: str, figures: dict) -> list[str]:
    """Markdown lines: one row per part of ``figures`` ((case, part) -> :func:`stretches`)."""
    lines = [
        f"{setting.capitalize()}:",
        "",
        f"| part | first {PERCENT} % | middle | last {PERCENT} % | its false area in the ends |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    for (case, part), values in figures.items():
        ends = values["first"][1] + values["last"][1]
        iou = " | ".join(f"{values[name][0]:.2f}" for name in ("first", "middle", "last"))
        lines.append(f"| {case} {part} | {iou} | {100 * ends:.0f} % |")
    return lines + [""]


def main() -> None:
    lines = [
        f"`python benchmarks/sections.py`: mean section IoU over the skeleton's first {PERCENT} %, middle and last "
        f"{PERCENT} % (the truth's slice kept within the part's own slice's box scaled {NEIGHBOURHOOD} times about "
        "the skeleton), and the share of the part's false section area that lies in the two ends.",
        "",
    ]
    truths = {case: load_truth(case) for case, _ in PARTS}
    for setting, file in FILES.items():
        figures = {}
        for case, part in PARTS:
            result = reconstruct(Document.load(CASES / case / file))
            figures[case, part] = stretches(section_profile(result.parts[part], result.geometry[part], truths[case]))
        lines += stretches_table(setting, figures)
    markdown = "\n".join(lines)
    print(markdown)
    print(f"wrote {write_section('sections', markdown, document='quality-cases.md')}")


if __name__ == "__main__":
    main()
