"""Make the drawings, ground truth and empty document of every quality-benchmark case.

For each case below: load the shared mesh, turn it to face +Z (``normalize_mesh``, with the front axis
checked by eye, see ``docs/method.md``), draw the front and side views (512 x 512, ink) and write
``benchmarks/cases/<name>/``: ``front.png``, ``side.png``, ``truth.ply`` (the normalised mesh, in the document's
world coordinates), ``SOURCES.md`` (licence and credit) and ``skeleton.json``, a document with the two views
and no parts. It writes no strokes: those are placed by hand, from the drawings, in ``doc.json`` (alignment
strokes only) and ``doc_refined.json`` (with refinement strokes), which this script never touches.

Run from the repository root (``--mesh-dir`` defaults to ``../shared/data/meshes``)::

    python benchmarks/make_cases.py [--only NAME ...]
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import trimesh

from ortho_widgets.synth import draw_views, normalize_mesh

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "benchmarks" / "cases"
MESHES = ROOT.parent / "shared" / "data" / "meshes"
SIZE = (512, 512)


@dataclass(frozen=True)
class Case:
    """One benchmark case: a shared mesh, the axis it faces along, what it is and whose it is."""

    name: str
    file: str
    front_axis: str
    kind: str
    licence: str
    credit: str


CASE_LIST = (
    Case(
        "makehuman",
        "makehuman_base_body-only.obj",
        "Z",
        "human, smooth, A-pose",
        "CC0 1.0",
        "MakeHuman base mesh (body group only), MakeHuman team; no attribution required",
    ),
    Case(
        "human_man",
        "odedstein-meshes_human_man.obj",
        "Z",
        "human, smooth, T-pose",
        "CC BY 4.0",
        "human_man: Max Planck Society (SMPL body model), via odedstein/meshes objects/human",
    ),
    Case(
        "female",
        "FreeAssetsByKenneyNLandQuaternius_Female_Standing.obj",
        "Z",
        "human, low-poly, arms down",
        "CC0 1.0",
        "Female_Standing: Quaternius (Posed Background Characters, Aug 2018); no attribution required",
    ),
    Case(
        "platformer",
        "Starter-Kit-3D-Platformer_character.glb",
        "Z",
        "toy figure, low-poly, blocky",
        "CC0 1.0",
        "character.glb: Kenney (Starter Kit 3D Platformer); no attribution required",
    ),
    Case(
        "penguin",
        "odedstein-meshes_penguin.obj",
        "Z",
        "toy, smooth",
        "CC BY 4.0",
        "penguin: Oded Stein, via odedstein/meshes objects/penguin",
    ),
    Case(
        "koala",
        "odedstein-meshes_koala_low_resolution.obj",
        "Z",
        "animal, quadruped, smooth",
        "CC BY 3.0",
        "koala: YahooJAPAN (Thingiverse 182225), via odedstein/meshes objects/koala",
    ),
    Case(
        "stuffedtoy",
        "odedstein-meshes_stuffedtoy.obj",
        "Z",
        "toy, smooth",
        "MPL-2.0 (libigl's licence)",
        "stuffedtoy: Ilya Baran / Cosmic Blobs, via libigl and odedstein/meshes objects/stuffedtoy",
    ),
    Case(
        "chick",
        "FreeAssetsByKenneyNLandQuaternius_Chick.obj",
        "X",
        "animal, low-poly",
        "CC0 1.0",
        "Chick: Quaternius (Animals Pack, Oct 2016); no attribution required",
    ),
    Case(
        "dog",
        "FreeAssetsByKenneyNLandQuaternius_Dog.obj",
        "X",
        "animal, quadruped, low-poly",
        "CC0 1.0",
        "Dog: Quaternius (Animal Pack Vol.2, Jul 2017); no attribution required",
    ),
    Case(
        "spot",
        "common-3d-test-models_spot.obj",
        "-Z",
        "animal, quadruped, smooth",
        "Public domain",
        "Spot: Keenan Crane (released into the public domain)",
    ),
)


def load_mesh(path: Path) -> trimesh.Trimesh:
    """The mesh of a shared file as one ``trimesh.Trimesh``, vertices merged by position.

    A .glb scene is flattened with its transforms. Texture seams split vertices in the files; merging them
    (colours, normals and UVs dropped) makes the closed meshes watertight, so ``volume_iou`` can use exact
    booleans on them.
    """
    loaded = trimesh.load(path, force="mesh")
    return trimesh.Trimesh(loaded.vertices, loaded.faces, process=True)


def make_case(case: Case, mesh_dir: Path, out: Path) -> dict:
    """Write one case's drawings, truth, credit and empty document; return a summary."""
    mesh = normalize_mesh(load_mesh(mesh_dir / case.file), front_axis=case.front_axis, height=1.0)
    drawings = draw_views(mesh, size=SIZE, style="ink")
    folder = out / case.name
    document = drawings.save_images(folder)
    (folder / "skeleton.json").write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    mesh.export(folder / "truth.ply", encoding="binary")
    (folder / "SOURCES.md").write_text(
        f"# {case.name}\n\n"
        f"- mesh: `{case.file}` from `shared/data/meshes/` (see its SOURCES.md for the repository and commit)\n"
        f"- what: {case.kind}\n"
        f"- licence: {case.licence}\n"
        f"- credit: {case.credit}\n"
        f"- made by `benchmarks/make_cases.py`: `normalize_mesh(front_axis={case.front_axis!r}, height=1.0)`, "
        f"`draw_views(size={SIZE}, style='ink')`; `truth.ply` is that normalised mesh, not decimated "
        f"({len(mesh.faces)} triangles)\n"
        "- `doc.json` (alignment strokes) and `doc_refined.json` (plus refinement strokes): placed by hand "
        "on the drawings\n",
        encoding="utf-8",
    )
    return {"case": case.name, "triangles": len(mesh.faces), "pixels_per_unit": drawings.pixels_per_unit["front"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh-dir", type=Path, default=MESHES)
    parser.add_argument("--out", type=Path, default=CASES)
    parser.add_argument("--only", nargs="*", help="case names (default: all)")
    args = parser.parse_args()
    for case in CASE_LIST:
        if args.only and case.name not in args.only:
            continue
        print(make_case(case, args.mesh_dir, args.out))


if __name__ == "__main__":
    main()
