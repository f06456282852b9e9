"""Quality of the reconstruction on real character meshes, and how its cost scales.

For every case in ``benchmarks/cases/`` (made by ``make_cases.py``, strokes placed by hand): reconstruct
``doc.json`` (alignment strokes only) as the base mesh alone (``refine=False``) and with the whole pipeline
(``refine=True``: regions and occlusion need no stroke), and ``doc_refined.json`` (with refinement strokes),
compare each with ``truth.ply`` and write ``docs/quality.md`` with one picture per case under
``docs/images/quality/``; for the two settings held to the targets, where each case's volume IoU falls short
(``metrics.volume_losses``) and the same documents on pencil drawings of the truth (``synth``, one fixed seed,
the same calibration), which measure what a sketchy drawing costs. Then time the reconstruction against the
number of parts and the resolution and write the plot and a linear fit into ``docs/benchmarks.md`` (section
"scaling"). Run from the repository root:

    python benchmarks/quality.py [--only NAME ...] [--no-scaling]
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parent))
from report import DOCS, best_of_rounds_ms, machine, median_ms, write_section  # noqa: E402

from ortho_widgets import reconstruct  # noqa: E402
from ortho_widgets.document import Document, Part, ViewSpec  # noqa: E402
from ortho_widgets.geometry.cameras import VIEW_NAMES  # noqa: E402
from ortho_widgets.geometry.raster import mesh_silhouette, outline  # noqa: E402
from ortho_widgets.metrics import VolumeLosses, chamfer_distance, silhouette_iou, volume_iou, volume_losses  # noqa: E402
from ortho_widgets.synth import draw_views  # noqa: E402
from ortho_widgets.synth.render import PALETTE, shaded_view  # noqa: E402

CASES = Path(__file__).resolve().parent / "cases"
IMAGES = DOCS / "images" / "quality"
#: the issue's targets: mean silhouette IoU per view and mean volume IoU
TARGETS = {"silhouette": 0.95, "volume": 0.85}
#: voxels along the longest side when a shape is not a closed volume (exact booleans otherwise), and of the
#: grid on which the volume IoU's shortfall is attributed (``metrics.volume_losses``)
VOXELS = 256
#: the settings every case is scored in: (label, document file, refine); the targets are for the last two
SETTINGS = (
    ("base mesh only", "doc.json", False),
    ("alignment strokes only", "doc.json", True),
    ("with refinement strokes", "doc_refined.json", True),
)
#: the settings whose means are held to the targets
TARGETED = ("alignment strokes only", "with refinement strokes")
#: the seed of the pencil drawings (``synth.draw_views(style="pencil")``): one fixed draw of the paper and the
#: wobble, so that the figures repeat
PENCIL_SEED = 1
#: the CC BY meshes, whose authors are credited under every picture of them
CREDIT_KEYS = ("CC BY",)


@dataclass
class Score:
    """The figures of one reconstruction of one case.

    Attributes
    ----------
    parts, strokes : how many parts and strokes (alignment strokes count one per view, plus every
        addition, erosion and mark)
    silhouette : {view: IoU of the reconstruction's silhouette with the truth's}
    volume : volume IoU with the truth
    chamfer : symmetric Chamfer distance / the truth's bounding-box diagonal
    time_ms : median reconstruction time (edges cached, as in the widgets after the first run)
    losses : where the volume IoU falls short (``metrics.VolumeLosses``), for the settings held to the targets
    worst_part : (name, share of the union) of the part that alone holds the most of the volume the truth lacks
        (``VolumeLosses.extra_by_part``), with ``losses``
    pencil : the same document's figures on pencil drawings of the truth (:func:`on_pencil`), for the settings
        held to the targets
    """

    parts: int
    strokes: int
    silhouette: dict
    volume: float
    chamfer: float
    time_ms: float
    losses: VolumeLosses | None = None
    worst_part: tuple[str, float] | None = None
    pencil: Score | None = None


def case_names() -> list[str]:
    """The case folders that hold a ``doc.json``, sorted."""
    return sorted(p.parent.name for p in CASES.glob("*/doc.json"))


def load_truth(name: str) -> trimesh.Trimesh:
    """A case's ground-truth mesh, in its documents' world coordinates."""
    return trimesh.load(CASES / name / "truth.ply", process=False)


def count_strokes(doc: Document) -> int:
    """Alignment strokes (one per view) plus additions, erosions and marks."""
    return sum(2 + len(p.additions) + len(p.erosions) + len(p.marks) for p in doc.parts)


def surface_union(meshes: list) -> list:
    """The outer surface of overlapping closed parts (their boolean union), else the parts themselves.

    Chamfer distance samples every face it is given; faces buried inside another part are no surface a user
    sees, so the parts are unioned first when every one is a closed volume.
    """
    if all(m.is_volume for m in meshes):
        union = meshes[0] if len(meshes) == 1 else trimesh.boolean.union(meshes, engine="manifold")
        if len(union.faces):
            return [union]
    return meshes


def score(doc: Document, truth: trimesh.Trimesh, *, refine: bool, repeat: int = 5):
    """Reconstruct ``doc`` and compare it with ``truth``; returns ``(Score, Reconstruction, targets)``.

    ``targets`` is ``{view: (H, W) bool}``, the truth's silhouettes, the same pixels as the drawings'
    (one rasteriser for both).
    """
    result = reconstruct(doc, refine=refine)
    time_ms = median_ms(lambda: reconstruct(doc, refine=refine), repeat=repeat, warmup=1)
    meshes = list(result.parts.values())
    cameras = doc.cameras
    targets = {v: mesh_silhouette(truth, cameras[v], doc.views[v].pixels.shape[:2]) for v in VIEW_NAMES}
    silhouette = {v: silhouette_iou(meshes, cameras[v], targets[v]) for v in VIEW_NAMES}
    volume = volume_iou(meshes, truth, resolution=VOXELS)
    chamfer = chamfer_distance(surface_union(meshes), truth)
    figures = Score(len(doc.parts), count_strokes(doc), silhouette, volume, chamfer, time_ms)
    return figures, result, targets


def pencil_drawings(doc: Document, truth: trimesh.Trimesh):
    """``synth``'s pencil drawings of ``truth`` at the size of ``doc``'s drawings (:data:`PENCIL_SEED`)."""
    shapes = {view: doc.views[view].pixels.shape[:2] for view in VIEW_NAMES}
    return draw_views(truth, size=shapes, style="pencil", seed=PENCIL_SEED)


def on_pencil(doc: Document, drawings) -> Document:
    """``doc`` with its two drawings replaced by :func:`pencil_drawings` of its truth.

    The cases' drawings are ``synth``'s ink drawings of the same mesh at the same size, so the pencil ones share
    their calibration and every stroke applies as placed; a ValueError says so if they do not.
    """
    pencil = doc.copy()
    for view in VIEW_NAMES:
        spec = doc.views[view]
        camera = drawings.cameras[view]
        if not (np.allclose(camera.origin, spec.origin) and np.isclose(camera.pixels_per_unit, spec.pixels_per_unit)):
            raise ValueError(
                f"{view}: the pencil drawing's calibration ({camera.origin}, {camera.pixels_per_unit} px per unit) "
                f"is not the document's ({spec.origin}, {spec.pixels_per_unit})"
            )
        pencil.views[view] = ViewSpec.from_array(
            drawings.image(view), spec.origin, spec.pixels_per_unit, flip=spec.flip, what=f"pencil {view}"
        )
    return pencil


def overlay(drawing: np.ndarray, target: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8: the drawing, the truth's outline in grey-blue and the reconstruction's outline in red."""
    picture = drawing.copy()
    picture[outline(target, 1)] = (120, 150, 220)
    picture[outline(mask, 1)] = (220, 30, 30)
    return picture


def side_by_side(meshes: list, truth: trimesh.Trimesh, *, azimuth: float = 35.0, elevation: float = 15.0):
    """(512, 1024, 3) uint8: the parts (palette colours) and the truth (grey) in one picture, at one scale."""
    a = np.radians(azimuth)
    screen_x = np.array([np.cos(a), 0.0, -np.sin(a)])  # the picture's horizontal axis, in world coordinates
    width = np.ptp(truth.vertices @ screen_x)
    shifted = truth.copy()
    shifted.apply_translation(1.25 * width * screen_x)
    colors = np.vstack([PALETTE[np.arange(len(meshes)) % len(PALETTE)], [[170.0, 170.0, 170.0]]])
    return shaded_view([*meshes, shifted], azimuth=azimuth, elevation=elevation, size=(512, 1024), colors=colors)


def case_picture(doc: Document, truth, results: dict, targets: dict, path: Path) -> None:
    """One row per setting: front and side drawings with the reprojected outline, the 3D result and the truth."""
    rows = []
    for result in results.values():
        meshes = list(result.parts.values())
        tiles = []
        for view in VIEW_NAMES:
            camera = doc.cameras[view]
            drawing = np.asarray(doc.views[view].pixels)
            mask = mesh_silhouette(trimesh.util.concatenate(meshes), camera, drawing.shape[:2])
            tiles.append(overlay(drawing, targets[view], mask))
        tiles.append(side_by_side(meshes, truth))
        rows.append(np.hstack([np.pad(t, ((4, 4), (4, 4), (0, 0)), constant_values=255) for t in tiles]))
    picture = np.vstack(rows)
    picture = cv2.resize(picture, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))


def case_source(name: str) -> dict:
    """``{"licence": ..., "credit": ...}`` from a case's SOURCES.md."""
    found = {}
    for line in (CASES / name / "SOURCES.md").read_text(encoding="utf-8").splitlines():
        for key in ("licence", "credit", "what"):
            if line.startswith(f"- {key}: "):
                found[key] = line.split(": ", 1)[1]
    return found


def run_cases(names: list[str], *, pictures: bool = True) -> dict:
    """``{case: {setting label: Score}}`` for the named cases (a setting whose document is missing is skipped)."""
    scores = {}
    for name in names:
        truth = load_truth(name)
        results, per_case, targets, pencil = {}, {}, None, None
        for label, file, refine in SETTINGS:
            path = CASES / name / file
            if not path.exists():
                continue
            doc = Document.load(path)
            figures, result, targets = score(doc, truth, refine=refine)
            if label in TARGETED:
                shapes = {view: doc.views[view].pixels.shape[:2] for view in VIEW_NAMES}
                figures.losses = volume_losses(
                    list(result.parts.values()), truth, doc.cameras, shapes, resolution=VOXELS
                )
                by_part = zip(result.parts, figures.losses.extra_by_part, strict=True)
                figures.worst_part = max(by_part, key=lambda item: item[1])
                pencil = pencil_drawings(doc, truth) if pencil is None else pencil  # one drawing for both documents
                figures.pencil = score(on_pencil(doc, pencil), truth, refine=refine, repeat=1)[0]
            per_case[label], results[label] = figures, result
            print(f"{name:12s} {label:24s} {format_row(figures)}")
            if figures.pencil is not None:
                print(f"{name:12s} {'  on pencil':24s} {format_row(figures.pencil)}")
        if pictures and results:
            case_picture(doc, truth, results, targets, IMAGES / f"{name}.png")
        scores[name] = per_case
    return scores


def format_row(s: Score) -> str:
    return (
        f"parts {s.parts:2d} strokes {s.strokes:3d} sil front {s.silhouette['front']:.3f} side "
        f"{s.silhouette['side']:.3f} vol {s.volume:.3f} chamfer {s.chamfer:.4f} time {s.time_ms:.1f} ms"
    )


def means(scores: dict, label: str, *, pencil: bool = False) -> dict:
    """Mean figures of one setting over the cases that have it (with ``pencil``, their figures on pencil)."""
    rows = [per_case[label] for per_case in scores.values() if label in per_case]
    if pencil:
        rows = [row.pencil for row in rows if row.pencil is not None]
    return {
        "n": len(rows),
        "front": float(np.mean([r.silhouette["front"] for r in rows])),
        "side": float(np.mean([r.silhouette["side"] for r in rows])),
        "volume": float(np.mean([r.volume for r in rows])),
        "chamfer": float(np.mean([r.chamfer for r in rows])),
        "time_ms": float(np.mean([r.time_ms for r in rows])),
    }


def quality_markdown(scores: dict) -> str:
    """The tables, the means against the targets, and the pictures with their credits."""
    lines = [
        f"`python benchmarks/quality.py` on {machine()}. Each case is a shared mesh drawn by "
        "`benchmarks/make_cases.py` (512 x 512 ink, front and side); its parts and strokes were placed by hand "
        "on those drawings. Silhouette IoU compares the reconstruction's silhouette with the truth's in each "
        "view; volume IoU is exact (booleans) where both shapes are closed, else on a 256-voxel grid; Chamfer is "
        "the symmetric mean distance of the parts' union to the truth over the truth's bounding-box diagonal; "
        "time is the median of 5 reconstructions with the drawings' edges cached.",
        "",
    ]
    for label, file, refine in SETTINGS:
        lines += [
            f"### {label[0].upper() + label[1:]} (`{file}`, `reconstruct(doc, refine={refine})`)",
            "",
            "| case | parts | strokes | silhouette IoU front | silhouette IoU side | volume IoU | Chamfer "
            "| time (ms) |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
        ]
        for name, per_case in scores.items():
            if label in per_case:
                s = per_case[label]
                lines.append(
                    f"| {name} | {s.parts} | {s.strokes} | {s.silhouette['front']:.3f} | {s.silhouette['side']:.3f}"
                    f" | {s.volume:.3f} | {s.chamfer:.4f} | {s.time_ms:.1f} |"
                )
        m = means(scores, label)
        lines.append(
            f"| **mean** ({m['n']} cases) | | | **{m['front']:.3f}** | **{m['side']:.3f}** | **{m['volume']:.3f}** "
            f"| {m['chamfer']:.4f} | {m['time_ms']:.1f} |"
        )
        ok = {
            "front": m["front"] >= TARGETS["silhouette"],
            "side": m["side"] >= TARGETS["silhouette"],
            "volume": m["volume"] >= TARGETS["volume"],
        }
        if label not in TARGETED:
            lines += ["", "The paper's global step alone, for reference (no target).", ""]
            continue
        lines += [
            "",
            # (the means to four places here: the table's three can round a miss up to the target)
            f"Targets: mean silhouette IoU >= {TARGETS['silhouette']} in both views (front {m['front']:.4f} "
            f"{'met' if ok['front'] else 'MISSED'}, side {m['side']:.4f} {'met' if ok['side'] else 'MISSED'}), "
            f"mean volume IoU >= {TARGETS['volume']} ({m['volume']:.4f} {'met' if ok['volume'] else 'MISSED'}).",
            "",
            *losses_table(scores, label),
        ]
    lines += pencil_table(scores)
    lines += [
        "### Pictures",
        "",
        "Per case, one row per setting (top to bottom: base mesh only, alignment strokes only, with refinement "
        "strokes): the front and side drawings with "
        "the truth's outline (blue) and the reconstruction's reprojected outline (red), the reconstruction "
        "(one colour per part) and the ground truth, both from azimuth 35, elevation 15.",
        "",
    ]
    for name in scores:
        source = case_source(name)
        credit = source.get("credit", "")
        licence = source.get("licence", "")
        lines += [
            f"**{name}** ({source.get('what', '')}). Mesh: {credit}; licence {licence}.",
            "",
            f"![{name}](images/quality/{name}.png)",
            "",
        ]
    return "\n".join(lines)


def pencil_table(scores: dict) -> list[str]:
    """Markdown lines: the targeted settings' figures on pencil drawings of the truths, against those on ink."""
    lines = [
        "### On pencil drawings",
        "",
        "The same documents with their drawings replaced by pencil drawings of the same meshes "
        f'(`synth.draw_views(style="pencil", seed={PENCIL_SEED})`: grey wobbly strokes drawn twice on uneven '
        "paper, the same calibration, so every stroke applies as placed): what a sketchy drawing costs. The "
        "wobble moves the lines off the truth's outline by 1.2 px (standard deviation), and the models follow "
        "the lines. No target.",
        "",
        "| case | " + " | ".join(f"{label}: front | side | volume" for label in TARGETED) + " |",
        "| --- |" + " ---: | ---: | ---: |" * len(TARGETED),
    ]
    for name, per_case in scores.items():
        cells = []
        for label in TARGETED:
            pencil = per_case[label].pencil if label in per_case else None
            cells += (
                ["", "", ""]
                if pencil is None
                else [f"{pencil.silhouette['front']:.3f}", f"{pencil.silhouette['side']:.3f}", f"{pencil.volume:.3f}"]
            )
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    for heading, pencil in (("**mean on pencil**", True), ("mean on ink (above)", False)):
        cells = []
        for label in TARGETED:
            m = means(scores, label, pencil=pencil)
            cells += [f"{m['front']:.4f}", f"{m['side']:.4f}", f"{m['volume']:.4f}"]
        lines.append(f"| {heading} | " + " | ".join(cells) + " |")
    return lines + [""]


def losses_table(scores: dict, label: str) -> list[str]:
    """Markdown lines: where each case's volume IoU falls short in one setting (``VolumeLosses``), and the means."""
    rows = {
        name: per_case[label]
        for name, per_case in scores.items()
        if label in per_case and per_case[label].losses is not None
    }
    if not rows:
        return []
    fields = ("iou", "extra_inside", "extra_outside", "missed_sections", "missed_junctions", "missed_outside")
    lines = [
        f"Where the volume IoU falls short, as fractions of the union with the truth on a {VOXELS}-cell "
        "grid (the five add up to 1 - IoU there): volume the truth lacks, inside its visual hull (both its "
        "silhouettes: a section's shape or a hidden extent, which two views cannot show) or outside it; truth "
        "missed inside one part's own visual hull (the sections' shape, the ends), between parts (inside the "
        "reconstruction's visual hull but no single part's), or outside the reconstruction's silhouettes. The "
        "last column names the part that alone fills the most of the volume the truth lacks: where a stroke "
        "would help most.",
        "",
        "| case | volume IoU (grid) | extra, inside the truth's hull | extra, outside | missed, in a part's hull "
        "| missed, between parts | missed, outside the silhouettes | most extra in one part |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for name, figures in rows.items():
        part, share = figures.worst_part
        shares = " | ".join(f"{getattr(figures.losses, f):.3f}" for f in fields)
        lines.append(f"| {name} | {shares} | {part} {share:.3f} |")
    mean = [np.mean([getattr(figures.losses, f) for figures in rows.values()]) for f in fields]
    lines += ["| **mean** | " + " | ".join(f"**{v:.3f}**" for v in mean) + " | |", ""]
    return lines


# -- scaling -------------------------------------------------------------------------------------------------
def scaling_document(base: Document, parts: int) -> Document:
    """A crowd: copies of ``base``'s character side by side in wider drawings, ``parts`` parts in all.

    Copy k stands k drawing-widths to the right in both views (so its parts overlap only each other, as in
    one character), its parts renamed; the last copy may be partial.
    """
    copies = -(-parts // len(base.parts))
    views = {}
    for name, view in base.views.items():
        views[name] = np.hstack([view.pixels] * copies)
    doc = Document.from_images(
        views["front"],
        views["side"],
        origin={name: base.views[name].origin for name in views},
        pixels_per_unit={name: base.views[name].pixels_per_unit for name in views},
    )
    width = {name: base.views[name].shape[1] for name in views}
    for i in range(parts):
        part = base.parts[i % len(base.parts)]
        shift = (i // len(base.parts)) * np.array([[1.0, 0.0]])
        doc.parts.append(
            Part(
                f"p{i}",
                {name: part.alignment[name] + shift * width[name] for name in views},
                part.additions,
                part.erosions,
                part.marks,
            )
        )
    return doc


def fit_line(x, y) -> dict:
    """Least-squares line and power law through (x, y): slope, intercept, R^2 and the log-log exponent."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (slope * x + intercept)
    r2 = 1.0 - residual.var() / y.var()
    exponent = np.polyfit(np.log(x), np.log(y), 1)[0]
    return {"slope": float(slope), "intercept": float(intercept), "r2": float(r2), "exponent": float(exponent)}


def scaling(case: str = "makehuman") -> str:
    """Time against parts (1..64) and against resolution; writes the plot, returns the markdown section."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = Document.load(CASES / case / "doc.json")
    reconstruct(base, refine=False)  # edges once
    part_counts = [1, 2, 4, 8, 16, 32, 48, 64]
    documents = [scaling_document(base, n) for n in part_counts]
    samples = [20, 40, 80, 160, 320, 640]
    rings = [16, 32, 64, 128, 256, 512]
    runs = (
        [lambda d=d: reconstruct(d, refine=False) for d in documents]
        + [lambda d=d: reconstruct(d, refine=True) for d in documents]
        + [lambda s=s: reconstruct(base, samples=s, refine=False) for s in samples]
        + [lambda r=r: reconstruct(base, ring=r, refine=False) for r in rings]
    )
    times = best_of_rounds_ms(runs)
    n = len(part_counts)
    by_parts = {False: times[:n], True: times[n : 2 * n]}
    by_samples, by_ring = times[2 * n : 2 * n + len(samples)], times[2 * n + len(samples) :]
    fits = {
        "parts, base mesh": fit_line(part_counts, by_parts[False]),
        "parts, refined": fit_line(part_counts, by_parts[True]),
        "sections per part": fit_line(samples, by_samples),
        "vertices per section": fit_line(rings, by_ring),
    }

    figure, axes = plt.subplots(1, 2, figsize=(10, 4))
    axes[0].plot(part_counts, by_parts[False], "o-", label="base mesh (refine=False)")
    axes[0].plot(part_counts, by_parts[True], "s-", label="refined (refine=True)")
    axes[0].set(xlabel="parts", ylabel="reconstruction time (ms)", title="Time against parts (40 x 32 per part)")
    axes[1].plot(samples, by_samples, "o-", label="sections per part (ring 32)")
    axes[1].plot(rings, by_ring, "s-", label="vertices per section (40 sections)")
    axes[1].set(xlabel="resolution", ylabel="reconstruction time (ms)", title=f"Time against resolution ({case})")
    axes[1].set_xscale("log", base=2)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
    figure.tight_layout()
    path = DOCS / "images" / "scaling.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)

    n_base = len(base.parts)
    lines = [
        "## Scaling",
        "",
        f"`python benchmarks/quality.py` on {machine()}; each point the fastest of 9 rounds in which every point "
        f"is timed once (the machine is shared, and its bursts of other load last seconds). Left: the `{case}` "
        f"case's {n_base}-part character repeated side by side (a crowd in wider drawings) to 1..64 parts "
        "(default resolution). Right: its document at other "
        "resolutions, one knob at a time. Drawings' edges cached.",
        "",
        "![scaling](images/scaling.png)",
        "",
        "| series | x | time (ms) | linear fit: ms per unit + intercept | R^2 | log-log exponent |",
        "| --- | --- | --- | --- | ---: | ---: |",
    ]
    series = {
        "parts, base mesh": (part_counts, by_parts[False]),
        "parts, refined": (part_counts, by_parts[True]),
        "sections per part": (samples, by_samples),
        "vertices per section": (rings, by_ring),
    }
    for name, (x, y) in series.items():
        f = fits[name]
        lines.append(
            f"| {name} | {', '.join(map(str, x))} | {', '.join(f'{v:.1f}' for v in y)} | "
            f"{f['slope']:.3f} x + {f['intercept']:.2f} | {f['r2']:.4f} | {f['exponent']:.2f} |"
        )
    verdicts = []
    for name, f in fits.items():
        linear = f["r2"] >= 0.98 and f["exponent"] <= 1.15
        verdict = "linear" if linear else "NOT linear"
        verdicts.append(f"{name}: {verdict} (R^2 {f['r2']:.3f}, exponent {f['exponent']:.2f})")
    lines += [
        "",
        "Linear means R^2 >= 0.98 of the straight-line fit and a log-log slope <= 1.15 (an exponent below 1 is "
        "the fixed cost per call being amortised). " + "; ".join(verdicts) + ".",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="case names (default: all)")
    parser.add_argument("--no-scaling", action="store_true")
    args = parser.parse_args()
    names = [n for n in case_names() if not args.only or n in args.only]
    start = time.perf_counter()
    scores = run_cases(names)
    if not args.only:
        path = write_section("quality", quality_markdown(scores), document="quality.md", title="Quality")
        print(f"wrote {path}")
    if not args.no_scaling:
        path = write_section("scaling", scaling())
        print(f"wrote {path}")
    print(f"{time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
