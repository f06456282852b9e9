"""The ``ortho-widgets`` command line: reconstruct, validate, edges, studio."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

MESH_FORMATS = (".glb", ".obj", ".stl", ".ply")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ortho-widgets",
        description="Turn a front and a side drawing of a character into a 3D model.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    rec = commands.add_parser(
        "reconstruct",
        help="reconstruct a document into a mesh file",
        description="Reconstruct every part of a document and write one mesh (.glb, .obj, .stl or .ply).",
    )
    source = rec.add_mutually_exclusive_group(required=True)
    source.add_argument("document", nargs="?", help="the document (.json, format ortho-widgets v1)")
    source.add_argument("--sample", action="store_true", help="use the bundled sample character")
    rec.add_argument("-o", "--output", required=True, help="mesh file to write; the format follows the extension")
    rec.add_argument("--samples", type=int, default=None, help="cross-sections along each skeleton")
    rec.add_argument("--ring", type=int, default=None, help="vertices per cross-section")
    rec.add_argument("--no-refine", action="store_true", help="base mesh only (skip the local refinement)")
    rec.add_argument("--allow-outside", action="store_true", help="allow image paths outside the document's folder")

    val = commands.add_parser(
        "validate",
        help="check a document against the format",
        description="Check a document; exit 1 and list every problem if it is not valid.",
    )
    val.add_argument("document", help="the document (.json)")
    val.add_argument("--strict", action="store_true", help="unknown keys are errors too")

    edg = commands.add_parser(
        "edges",
        help="show the edges the reconstruction sees in a drawing",
        description="Extract the drawn lines of an image and write them as black on white.",
    )
    edg.add_argument("image", help="a drawing (.png, .jpg)")
    edg.add_argument("-o", "--output", required=True, help="the image to write (.png)")

    stu = commands.add_parser(
        "studio",
        help="open the studio as a Voila app (for teaching without code)",
        description="Start Voila on the studio notebook, on the bundled sample or on a document.",
    )
    stu.add_argument("document", nargs="?", help="a document to open (default: the bundled sample)")
    stu.add_argument("--port", type=int, default=8866, help="port to serve on (default 8866)")
    stu.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    return parser


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        return {"reconstruct": _reconstruct, "validate": _validate, "edges": _edges, "studio": _studio}[args.command](
            args
        )
    except (OSError, ValueError) as error:
        sys.stderr.write(f"ortho-widgets {args.command}: {error}\n")
        return 2


def _reconstruct(args) -> int:
    from .config import Resolution
    from .document import Document
    from .reconstruct import reconstruct

    output = Path(args.output)
    if output.suffix.lower() not in MESH_FORMATS:
        raise ValueError(f"--output must end in one of {', '.join(MESH_FORMATS)}, got {output.name!r}")
    if args.sample:
        from .data import sample_document

        doc = sample_document()
    else:
        doc = Document.load(args.document, allow_outside=args.allow_outside)
    result = reconstruct(
        doc,
        samples=args.samples or Resolution.samples,
        ring=args.ring or Resolution.ring,
        refine=not args.no_refine,
    )
    for warning in result.warnings:
        sys.stderr.write(f"warning: {warning}\n")
    if not result.parts:
        raise ValueError("the document has no parts: nothing to write")
    output.parent.mkdir(parents=True, exist_ok=True)
    result.mesh.export(output)
    sys.stdout.write(
        f"wrote {output} ({len(result.parts)} parts, {len(result.mesh.vertices)} vertices, "
        f"{result.timings['total']:.1f} ms)\n"
    )
    return 0


def _validate(args) -> int:
    from .document import Document, DocumentError

    try:
        Document.load(args.document, strict=args.strict)
    except DocumentError as error:
        sys.stdout.write(f"{args.document}: not valid\n")
        for problem in error.problems:
            sys.stdout.write(f"  {problem}\n")
        return 1
    sys.stdout.write(f"{args.document}: valid\n")
    return 0


def _edges(args) -> int:
    import cv2

    from .geometry.edges import edges_image, extract_edges

    image = cv2.imread(args.image, cv2.IMREAD_UNCHANGED)
    if image is None:
        raise ValueError(f"cannot read an image from {args.image!r}")
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2RGBA if image.shape[2] == 4 else cv2.COLOR_BGR2RGB)
    mask = extract_edges(image)
    if not cv2.imwrite(args.output, cv2.cvtColor(edges_image(mask), cv2.COLOR_RGB2BGR)):
        raise ValueError(f"cannot write {args.output!r} (use a .png name)")
    sys.stdout.write(f"wrote {args.output} ({int(mask.sum())} edge pixels)\n")
    return 0


def _studio(args) -> int:
    from .app import serve_studio

    return serve_studio(args.document, port=args.port, open_browser=not args.no_browser)
