"""Speed of the headless core: reconstruction, one part, edges, and trimesh's sweep_polygon as the peer.

Prints the figures and writes them into docs/benchmarks.md (section "core"). Run from the repository root:

    python benchmarks/core.py
"""

from __future__ import annotations

import numpy as np
import trimesh
from report import machine, median_ms, paired_median_ms, write_section  # noqa: E402  (benchmarks/ is on sys.path when run as a script)
from shapely.geometry import Polygon

from ortho_widgets import reconstruct
from ortho_widgets.config import Resolution
from ortho_widgets.data import sample_document, sample_truth
from ortho_widgets.document import Document
from ortho_widgets.geometry.edges import extract_edges
from ortho_widgets.synth import draw_views, normalize_mesh

TARGETS = {
    "base_ms": 15.0,
    "base_vs_sweep": 2.0,
    "part_ms": 2.0,
    "edges_ms": 20.0,
    "refine_vs_base": 3.0,
    "document_ms": 10.0,
    "drawings_ms": 1000.0,
}


def sweep_polygon_peer(doc, resolution: Resolution):
    """The same tubes swept with ``trimesh.creation.sweep_polygon``: a ring-gon along each skeleton."""
    result = reconstruct(doc, samples=resolution.samples, ring=resolution.ring, refine=False)
    angles = np.linspace(0.0, 2.0 * np.pi, resolution.ring, endpoint=False)
    jobs = []
    for geometry in result.geometry.values():
        a, b = geometry.radii[:, :2].mean(), geometry.radii[:, 2:].mean()
        jobs.append((Polygon(np.column_stack((a * np.cos(angles), b * np.sin(angles)))), geometry.positions))
    return lambda: [trimesh.creation.sweep_polygon(polygon, path) for polygon, path in jobs]


def main() -> None:
    resolution = Resolution()
    doc = sample_document()
    n_parts = len(doc.parts)
    # each comparison is timed alternately (the ratio is fair even when the shared machine's speed drifts)
    base, sweep = paired_median_ms(lambda: reconstruct(doc, refine=False), sweep_polygon_peer(doc, resolution))
    refined, base_again = paired_median_ms(
        lambda: reconstruct(doc, refine=True), lambda: reconstruct(doc, refine=False)
    )
    one = median_ms(lambda: reconstruct(doc, parts=["torso"], refine=False), repeat=200)
    drawing = draw_views(sample_truth(), size=(1024, 1024)).front
    pencil = draw_views(sample_truth(), size=(1024, 1024), style="pencil").front
    edges = median_ms(lambda: extract_edges(drawing), repeat=30)
    edges_pencil = median_ms(lambda: extract_edges(pencil), repeat=30)
    data = doc.to_dict()  # 64 parts: the sample's 8, eight times over
    data["parts"] = [{**part, "name": f"{part['name']}_{k}"} for k in range(8) for part in data["parts"]]
    read = median_ms(lambda: Document.from_dict(data, base_dir=doc.base_dir), repeat=30)
    big = Document.from_dict(data, base_dir=doc.base_dir)
    written = median_ms(big.to_dict, repeat=30)
    sphere = normalize_mesh(trimesh.creation.icosphere(subdivisions=5, radius=0.5))  # 20480 triangles
    drawings = median_ms(lambda: draw_views(sphere, size=(512, 512), style="pencil"), repeat=5)

    rows = [
        (
            "full reconstruction, base mesh",
            f"{n_parts} parts",
            base,
            f"< {TARGETS['base_ms']:.0f} ms and <= {TARGETS['base_vs_sweep']:.0f}x sweep_polygon ({base / sweep:.2f}x)",
            base < TARGETS["base_ms"] and base <= TARGETS["base_vs_sweep"] * sweep,
        ),
        (
            "full reconstruction, with refinement",
            f"{n_parts} parts",
            refined,
            f"<= {TARGETS['refine_vs_base']:.0f}x base ({refined / base_again:.2f}x)",
            refined <= TARGETS["refine_vs_base"] * base_again,
        ),
        ("one part alone (torso)", "1 part", one, f"< {TARGETS['part_ms']:.0f} ms", one < TARGETS["part_ms"]),
        (
            "trimesh.creation.sweep_polygon, same tubes",
            f"{n_parts} tubes",
            sweep,
            "(the peer: sweeping only)",
            True,
        ),
        (
            "edge extraction, ink drawing",
            "1024 x 1024",
            edges,
            f"< {TARGETS['edges_ms']:.0f} ms",
            edges < TARGETS["edges_ms"],
        ),
        (
            "edge extraction, pencil drawing",
            "1024 x 1024",
            edges_pencil,
            f"< {TARGETS['edges_ms']:.0f} ms",
            edges_pencil < TARGETS["edges_ms"],
        ),
        (
            "document read (from_dict, validated)",
            "64 parts",
            read,
            f"< {TARGETS['document_ms']:.0f} ms",
            read < TARGETS["document_ms"],
        ),
        (
            "document written (to_dict)",
            "64 parts",
            written,
            f"< {TARGETS['document_ms']:.0f} ms",
            written < TARGETS["document_ms"],
        ),
        (
            "synthetic drawings, pencil (synth.draw_views)",
            "20480 triangles, 512 x 512",
            drawings,
            f"< {TARGETS['drawings_ms']:.0f} ms",
            drawings < TARGETS["drawings_ms"],
        ),
    ]
    lines = [
        "## The headless core",
        "",
        f"`python benchmarks/core.py` on {machine()}; medians; the bundled sample character (Pip, 560 x 560 "
        f"drawings) at the default resolution ({resolution.samples} sections x {resolution.ring} vertices per "
        "part). Edges are computed once per drawing and cached, so the reconstruction figures exclude them.",
        "",
        "| what | size | median (ms) | target | met |",
        "| --- | --- | ---: | --- | --- |",
    ]
    for what, size, value, target, met in rows:
        lines.append(f"| {what} | {size} | {value:.2f} | {target} | {'yes' if met else 'NO'} |")
        print(f"{what:45s} {size:12s} {value:8.2f} ms   {target}   {'ok' if met else 'MISSED'}")
    path = write_section("core", "\n".join(lines))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
