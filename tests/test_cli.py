"""The ortho-widgets command line, run as a user would (a subprocess) and in-process."""

import json
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest
import trimesh

from ortho_widgets.cli import main
from ortho_widgets.data import sample_path
from ortho_widgets.geometry.edges import extract_edges


def _sample_copy(folder, image_folder=None):
    """The sample's JSON (a dict) and its images copied to ``image_folder`` (default ``folder``)."""
    image_folder = image_folder or folder
    image_folder.mkdir(parents=True, exist_ok=True)
    for name in ("front.png", "side.png"):
        shutil.copy(sample_path().parent / name, image_folder / name)
    return json.loads(sample_path().read_text())


def _write_json(path, data):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))
    return str(path)


def _drawing():
    """A small (H, W) uint8 drawing: black outlines on white paper."""
    image = np.full((120, 160), 255, np.uint8)
    cv2.circle(image, (60, 60), 35, 0, 3)
    cv2.rectangle(image, (105, 20), (145, 100), 40, 2)
    return image


def _edges_written(path):
    return cv2.imread(str(path), cv2.IMREAD_GRAYSCALE) == 0


@pytest.mark.parametrize("extension", [".glb", ".obj", ".stl", ".ply"])
def test_reconstruct_sample_writes_each_format(tmp_path, extension, capsys):
    out = tmp_path / f"sample{extension}"
    assert main(["reconstruct", "--sample", "-o", str(out), "--samples", "12", "--ring", "8"]) == 0
    mesh = trimesh.load(out, force="mesh")
    assert len(mesh.faces) == 8 * 2 * 12 * 8  # 8 parts of 12 sections x 8 vertices, both caps
    assert "8 parts" in capsys.readouterr().out


def test_reconstruct_a_document_file(tmp_path):
    out = tmp_path / "pip.obj"
    assert main(["reconstruct", str(sample_path()), "-o", str(out), "--no-refine"]) == 0
    mesh = trimesh.load(out, force="mesh")
    assert len(mesh.faces) == 8 * 2 * 40 * 32  # default resolution: 40 sections x 32 vertices per part


def test_reconstruct_refuses_an_unknown_format(tmp_path, capsys):
    assert main(["reconstruct", "--sample", "-o", str(tmp_path / "x.fbx")]) == 2
    assert ".glb" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("option", "message"),
    [("--samples", "samples must be at least 2, got 0"), ("--ring", "ring must be at least 3, got 0")],
)
def test_reconstruct_refuses_zero_samples_or_ring(tmp_path, capsys, option, message):
    out = tmp_path / "x.glb"
    assert main(["reconstruct", "--sample", "-o", str(out), "--no-refine", option, "0"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_validate_lists_every_problem_and_exits_1(tmp_path, capsys):
    data = json.loads(sample_path().read_text())
    data["parts"][1]["alignment"]["side"] = data["parts"][1]["alignment"]["side"][:2]
    data["views"]["front"]["pixels_per_unit"] = -3
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    assert main(["validate", str(bad)]) == 1
    out = capsys.readouterr().out
    assert "views.front.pixels_per_unit" in out
    assert "parts[1].alignment.side: 2 key points, front has 3" in out


def test_validate_a_good_document(capsys):
    assert main(["validate", str(sample_path())]) == 0
    assert "valid" in capsys.readouterr().out


def test_validate_allow_outside_accepts_images_outside_the_folder(tmp_path, capsys):
    data = _sample_copy(tmp_path, tmp_path / "images")
    for view in data["views"].values():
        view["image"] = "../images/" + view["image"]
    doc = _write_json(tmp_path / "doc" / "doc.json", data)
    assert main(["validate", doc]) == 1
    out = capsys.readouterr().out
    assert "leaves the document's folder" in out and "use --allow-outside to allow it" in out
    assert main(["validate", doc, "--allow-outside"]) == 0
    assert capsys.readouterr().out == f"{doc}: valid\n"


def test_reconstruct_points_to_allow_outside(tmp_path, capsys):
    data = _sample_copy(tmp_path, tmp_path / "images")
    data["views"]["front"]["image"] = "../images/front.png"
    doc = _write_json(tmp_path / "doc" / "doc.json", data)
    assert main(["reconstruct", doc, "-o", str(tmp_path / "x.glb")]) == 2
    assert "use --allow-outside to allow it" in capsys.readouterr().err


def test_validate_names_an_image_that_does_not_decode(tmp_path, capsys):
    doc = _write_json(tmp_path / "doc.json", _sample_copy(tmp_path))
    (tmp_path / "front.png").write_bytes(b"not a png")
    assert main(["validate", doc]) == 1
    out = capsys.readouterr().out
    assert out.startswith(f"{doc}: not valid\n")
    assert "views.front.image: cannot decode the image" in out


def test_validate_names_a_point_outside_its_image(tmp_path, capsys):
    data = _sample_copy(tmp_path)
    data["parts"][0]["alignment"]["front"][2][0] = 5000
    doc = _write_json(tmp_path / "doc.json", data)
    assert main(["validate", doc]) == 1
    out = capsys.readouterr().out
    assert "parts[0].alignment.front: point 2 (5000, 46) lies outside the front image" in out


def test_validate_help_says_it_checks_the_images(capsys):
    with pytest.raises(SystemExit):
        main(["validate", "--help"])
    assert "decode both images" in " ".join(capsys.readouterr().out.split())


def test_edges_writes_black_lines_on_white(tmp_path):
    out = tmp_path / "edges.png"
    front = sample_path().parent / "front.png"
    assert main(["edges", str(front), "-o", str(out)]) == 0
    image = cv2.imread(str(out), cv2.IMREAD_GRAYSCALE)
    assert image.shape == (560, 560)
    assert set(np.unique(image)) <= {0, 255} and (image == 0).mean() > 0.005


def test_edges_names_an_unreadable_image(tmp_path, capsys):
    assert main(["edges", str(tmp_path / "missing.png"), "-o", str(tmp_path / "o.png")]) == 2
    assert "missing.png" in capsys.readouterr().err


def test_edges_refuses_an_output_that_is_not_png(tmp_path, capsys):
    front = sample_path().parent / "front.png"
    assert main(["edges", str(front), "-o", str(tmp_path / "e.txt")]) == 2
    assert "--output must end in .png" in capsys.readouterr().err
    assert not (tmp_path / "e.txt").exists()


def test_edges_creates_missing_folders(tmp_path, capsys):
    out = tmp_path / "new" / "folder" / "e.png"
    assert main(["edges", str(sample_path().parent / "front.png"), "-o", str(out)]) == 0
    assert out.is_file() and f"wrote {out}" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("output", "reason"), [("taken.png", "Is a directory"), ("afile/e.png", "afile is a file, not a folder")]
)
def test_edges_says_why_it_cannot_write(tmp_path, capsys, output, reason):
    (tmp_path / "taken.png").mkdir()
    (tmp_path / "afile").write_text("")
    front = sample_path().parent / "front.png"
    assert main(["edges", str(front), "-o", str(tmp_path / output)]) == 2
    err = capsys.readouterr().err
    assert f"cannot write {tmp_path / output}: " in err and reason in err
    assert "use a .png name" not in err


def test_edges_reads_a_16_bit_image_as_documents_do(tmp_path, capsys):
    drawing = _drawing()
    cv2.imwrite(str(tmp_path / "8.png"), drawing)
    cv2.imwrite(str(tmp_path / "16.png"), drawing.astype(np.uint16) * 257)
    for bits in ("8", "16"):
        assert main(["edges", str(tmp_path / f"{bits}.png"), "-o", str(tmp_path / f"e{bits}.png")]) == 0
    assert "uint8" not in capsys.readouterr().err
    assert np.array_equal(_edges_written(tmp_path / "e16.png"), _edges_written(tmp_path / "e8.png"))
    assert _edges_written(tmp_path / "e8.png").sum() > 300


@pytest.mark.parametrize("alpha", [False, True])
def test_edges_of_8_bit_rgb_and_rgba_as_before(tmp_path, alpha):
    rgb = np.repeat(_drawing()[:, :, None], 3, axis=2)
    rgb[:, :80, 0] = 200  # a red-free left half: the darkest channel counts
    image = rgb
    if alpha:
        image = np.dstack([rgb, np.tile(np.linspace(40, 255, rgb.shape[1]).astype(np.uint8), (rgb.shape[0], 1))])
    bgr = image[:, :, [2, 1, 0, 3] if alpha else [2, 1, 0]]
    cv2.imwrite(str(tmp_path / "drawing.png"), bgr)
    assert main(["edges", str(tmp_path / "drawing.png"), "-o", str(tmp_path / "e.png")]) == 0
    assert np.array_equal(_edges_written(tmp_path / "e.png"), extract_edges(image))


@pytest.mark.parametrize("command", [[], ["reconstruct"], ["validate"], ["edges"], ["studio"]])
def test_help_on_every_command(command):
    run = subprocess.run([sys.executable, "-m", "ortho_widgets", *command, "--help"], capture_output=True, text=True)
    assert run.returncode == 0
    assert "usage: ortho-widgets" in run.stdout


def test_validate_checks_the_points_even_when_other_fields_are_wrong(tmp_path, capsys):
    # a point outside its image used to be reported only once every other problem was mended, and one
    # missing image stopped the other view's points being checked
    data = _sample_copy(tmp_path)
    data["parts"][0]["alignment"]["front"][0][0] = 900.0
    data["parts"][1]["name"] = data["parts"][0]["name"]
    data["parts"][2]["marks"] = [{"view": "front", "kind": "bogus", "points": [[1, 1], [2, 2]]}]
    data["views"]["side"]["image"] = "missing.png"
    assert main(["validate", _write_json(tmp_path / "doc.json", data)]) == 1
    lines = capsys.readouterr().out.splitlines()[1:]
    assert len(lines) == 4, lines
    for expected in (
        "views.side.image: file not found",
        'parts[2].marks[0].kind: expected "edge" or "background"',
        'parts[1].name: "head" is used twice',
        "parts[0].alignment.front: point 0 (900, 154) lies outside the front image",
    ):
        assert any(expected in line for line in lines), (expected, lines)


def test_validate_gives_advice_in_the_command_lines_words(tmp_path, capsys):
    data = _sample_copy(tmp_path)
    data["colour"] = "blue"
    assert main(["validate", _write_json(tmp_path / "doc.json", data), "--strict"]) == 1
    out = capsys.readouterr().out
    assert "colour: unknown key (--strict)" in out and "strict=True" not in out


def test_validate_of_what_is_not_a_document(tmp_path, capsys):
    broken = tmp_path / "broken.json"
    broken.write_text("{bad")
    assert main(["validate", str(broken)]) == 1
    assert "is not valid JSON" in capsys.readouterr().out
    assert main(["validate", str(tmp_path / "missing.json")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_reconstruct_counts_one_part_in_the_singular(tmp_path, capsys):
    data = _sample_copy(tmp_path)
    data["parts"] = data["parts"][:1]
    assert main(["reconstruct", _write_json(tmp_path / "one.json", data), "-o", str(tmp_path / "one.glb")]) == 0
    assert "(1 part, " in capsys.readouterr().out


def test_version(capsys):
    from ortho_widgets import __version__

    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out == f"ortho-widgets {__version__}\n"
