"""The ``ortho-widgets`` command line: reconstruct, validate, edges, studio."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .document.images import OUTSIDE_ADVICE

MESH_FORMATS = (".glb", ".obj", ".stl", ".ply")
#: what a shell user does instead of the library's advice on image paths outside the document's folder
ALLOW_OUTSIDE_HINT = "use --allow-outside to allow it"
ALLOW_OUTSIDE_HELP = "allow image paths outside the document's folder"


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ortho-widgets",
        description="Turn a front and a side drawing of a character into a 3D model.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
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
    rec.add_argument("--allow-outside", action="store_true", help=ALLOW_OUTSIDE_HELP)

    val = commands.add_parser(
        "validate",
        help="check a document against the format",
        description=(
            "Check a document against the format, decode both images and check that every point lies inside "
            "its image; exit 1 and list every problem if it is not valid."
        ),
    )
    val.add_argument("document", help="the document (.json)")
    val.add_argument("--strict", action="store_true", help="unknown keys are errors too")
    val.add_argument("--allow-outside", action="store_true", help=ALLOW_OUTSIDE_HELP)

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
    stu.add_argument("--allow-outside", action="store_true", help=ALLOW_OUTSIDE_HELP)
    return parser


def _version() -> str:
    from . import __version__

    return __version__


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        return {"reconstruct": _reconstruct, "validate": _validate, "edges": _edges, "studio": _studio}[args.command](
            args
        )
    except (OSError, ValueError) as error:
        sys.stderr.write(f"ortho-widgets {args.command}: {_in_shell_words(str(error))}\n")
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
        samples=Resolution.samples if args.samples is None else args.samples,
        ring=Resolution.ring if args.ring is None else args.ring,
        refine=not args.no_refine,
    )
    for warning in result.warnings:
        sys.stderr.write(f"warning: {warning}\n")
    if not result.parts:
        raise ValueError("the document has no parts: nothing to write")
    output.parent.mkdir(parents=True, exist_ok=True)
    result.mesh.export(output)
    sys.stdout.write(
        f"wrote {output} ({_count(len(result.parts), 'part')}, {len(result.mesh.vertices)} vertices, "
        f"{result.timings['total']:.1f} ms)\n"
    )
    return 0


def _count(n: int, noun: str) -> str:
    """``"1 part"``, ``"3 parts"``."""
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _validate(args) -> int:
    from .document import Document

    problems = Document.check(args.document, strict=args.strict, allow_outside=args.allow_outside)
    if problems:
        sys.stdout.write(f"{args.document}: not valid\n")
        for problem in problems:
            sys.stdout.write(f"  {_in_shell_words(problem)}\n")
        return 1
    sys.stdout.write(f"{args.document}: valid\n")
    return 0


def _in_shell_words(problem: str) -> str:
    """A library problem with its advice in the command line's words (its flags, not keyword arguments)."""
    return problem.replace(OUTSIDE_ADVICE, ALLOW_OUTSIDE_HINT).replace("(strict=True)", "(--strict)")


def _edges(args) -> int:
    import cv2

    from .document.images import decode
    from .geometry.edges import edges_image, extract_edges

    output = Path(args.output)
    if output.suffix.lower() != ".png":
        raise ValueError(f"--output must end in .png (the edges are written as a PNG image), got {output.name!r}")
    nearest = next(folder for folder in output.parents if folder.exists())  # '.' or '/' at the latest
    if not nearest.is_dir():
        raise ValueError(f"cannot write {output}: {nearest} is a file, not a folder")
    try:
        data = Path(args.image).read_bytes()
    except OSError as error:
        raise OSError(f"cannot read {args.image}: {error.strerror}") from None
    mask = extract_edges(decode(data, args.image))  # the pixels a document's view decodes to
    _, png = cv2.imencode(".png", edges_image(mask))  # black and white: the channel order does not matter
    try:
        output.parent.mkdir(parents=True, exist_ok=True)
        output.write_bytes(png.tobytes())
    except OSError as error:
        raise OSError(f"cannot write {output}: {error.strerror}") from None
    sys.stdout.write(f"wrote {output} ({int(mask.sum())} edge pixels)\n")
    return 0


def _studio(args) -> int:
    from .app import serve_studio
    from .document import Document

    if args.document is not None:
        # refused here, before Voila starts, rather than as a traceback in the browser page
        problems = Document.check(args.document, allow_outside=args.allow_outside)
        if problems:
            sys.stderr.write(f"ortho-widgets studio: {args.document} cannot be opened:\n")
            for problem in problems:
                sys.stderr.write(f"  {_in_shell_words(problem)}\n")
            return 1
    return serve_studio(
        args.document, port=args.port, open_browser=not args.no_browser, allow_outside=args.allow_outside
    )
