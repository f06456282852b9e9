"""ortho_widgets.app: the notebook ``ortho-widgets studio`` serves and the Voila command line (no browser here;
tests/browser/test_voila.py opens the served app in Chromium)."""

from __future__ import annotations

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
