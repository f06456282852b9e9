"""The ortho-widgets command line, run as a user would (a subprocess) and in-process."""

import json
import subprocess
import sys

import numpy as np
import pytest
import trimesh

from ortho_widgets.cli import main
from ortho_widgets.data import sample_path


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


def test_edges_writes_black_lines_on_white(tmp_path):
    out = tmp_path / "edges.png"
    front = sample_path().parent / "front.png"
    assert main(["edges", str(front), "-o", str(out)]) == 0
    import cv2

    image = cv2.imread(str(out), cv2.IMREAD_GRAYSCALE)
    assert image.shape == (560, 560)
    assert set(np.unique(image)) <= {0, 255} and (image == 0).mean() > 0.005


def test_edges_names_an_unreadable_image(tmp_path, capsys):
    assert main(["edges", str(tmp_path / "missing.png"), "-o", str(tmp_path / "o.png")]) == 2
    assert "missing.png" in capsys.readouterr().err


@pytest.mark.parametrize("command", [[], ["reconstruct"], ["validate"], ["edges"], ["studio"]])
def test_help_on_every_command(command):
    run = subprocess.run([sys.executable, "-m", "ortho_widgets", *command, "--help"], capture_output=True, text=True)
    assert run.returncode == 0
    assert "usage: ortho-widgets" in run.stdout
