"""ortho_widgets.app: the notebook ``ortho-widgets studio`` serves and the Voila command line (no browser here;
tests/browser/test_voila.py opens the served app in Chromium)."""

from __future__ import annotations

import json
import sys

import nbformat
import pytest
from notebook_runner import execute_notebook

from ortho_widgets.app import studio_notebook, voila_command
from ortho_widgets.cli import main
from ortho_widgets.data import sample_path


def test_the_studio_notebook_opens_the_sample_and_saves_in_the_current_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    notebook = studio_notebook()
    code = notebook.cells[1].source
    assert "Model.sample()" in code
    assert repr(str(tmp_path / "ortho-document.json")) in code
    nbformat.validate(notebook)


def test_the_studio_notebook_of_a_document_runs_and_saves_back_to_it(tmp_path):
    notebook = studio_notebook(sample_path())
    assert repr(str(sample_path().resolve())) in notebook.cells[1].source
    source = tmp_path / "studio.ipynb"
    nbformat.write(notebook, source)
    executed = execute_notebook(source, folder=tmp_path, target=tmp_path / "executed.ipynb", timeout=300)
    assert "Studio(" in executed.cells[1].outputs[0]["data"]["text/plain"]


def test_a_missing_document_is_refused_before_voila_starts(tmp_path, capsys):
    with pytest.raises(ValueError, match="document: no such file"):
        studio_notebook(tmp_path / "missing.json")
    assert main(["studio", str(tmp_path / "missing.json"), "--no-browser"]) == 2
    assert "no such file" in capsys.readouterr().err


@pytest.mark.parametrize("port", [0, 70000, "8866"])
def test_the_port_must_be_a_tcp_port(tmp_path, port):
    with pytest.raises(ValueError, match="port"):
        voila_command(tmp_path / "studio.ipynb", port=port, open_browser=False)


def test_the_voila_command_uses_this_python_and_the_browser_flag(tmp_path):
    command = voila_command(tmp_path / "studio.ipynb", port=8899, open_browser=False)
    assert command[:3] == [sys.executable, "-m", "voila"]
    assert "--port=8899" in command and "--no-browser" in command
    assert "--no-browser" not in voila_command(tmp_path / "studio.ipynb", port=8899, open_browser=True)


def test_an_invalid_document_is_refused_before_voila_starts(tmp_path, capsys, monkeypatch):
    # it used to start Voila, and the problem showed as a traceback in the browser page
    import ortho_widgets.cli as cli

    monkeypatch.setattr("ortho_widgets.app.serve_studio", lambda *a, **k: pytest.fail("Voila was started"))
    broken = tmp_path / "broken.json"
    broken.write_text("{bad")
    twice = json.loads(sample_path().read_text())
    twice["parts"][1]["name"] = twice["parts"][0]["name"]
    repeated = tmp_path / "repeated.json"
    repeated.write_text(json.dumps(twice))
    for path, problem in ((broken, "is not valid JSON"), (repeated, '"head" is used twice')):
        assert cli.main(["studio", str(path), "--no-browser"]) == 1
        err = capsys.readouterr().err
        assert f"{path.name} cannot be opened" in err and problem in err, err


def test_the_studio_notebook_can_allow_images_outside_the_documents_folder():
    assert "allow_outside=True" in studio_notebook(sample_path(), allow_outside=True).cells[1].source
    assert "allow_outside" not in studio_notebook(sample_path()).cells[1].source
