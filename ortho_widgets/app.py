"""The studio as a web app with no code in sight: a one-cell notebook served by Voila (``ortho-widgets studio``)."""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
from pathlib import Path

#: where the sample's annotations are saved when the app opens the bundled sample (relative to the current folder)
SAMPLE_SAVE_NAME = "ortho-document.json"
#: the notebook's file name, which Voila shows as the page title
NOTEBOOK_NAME = "ortho-widgets-studio.ipynb"


def studio_notebook(document=None, *, save_path=None, allow_outside: bool = False):
    """The notebook Voila runs: a title and one code cell that shows a :class:`~ortho_widgets.widgets.Studio`.

    Parameters
    ----------
    document : path of a document file (``.json``, format ortho-widgets v1), or None for the bundled sample
    save_path : the file the studio's Save (S) writes and Load (L) reads; default: ``document`` itself, or
        ``ortho-document.json`` in the current folder for the sample
    allow_outside : open a document whose image paths leave its folder (``..``, absolute)

    Returns an ``nbformat`` notebook (v4). Paths are made absolute, since Voila runs the notebook elsewhere.
    """
    import nbformat.v4 as nbf

    if document is None:
        source = "model = Model.sample()"
        title = "the bundled sample character"
        save = Path(save_path) if save_path is not None else Path.cwd() / SAMPLE_SAVE_NAME
    else:
        path = Path(document).expanduser().resolve()
        if not path.is_file():
            raise ValueError(f"document: no such file {str(document)!r}")
        source = f"model = Model.load({str(path)!r}{', allow_outside=True' if allow_outside else ''})"
        title = path.name
        save = Path(save_path) if save_path is not None else path
    code = (
        "from ortho_widgets.model import Model\n"
        "from ortho_widgets.widgets import Studio\n\n"
        f"{source}\n"
        f"studio = Studio(model, path={str(save.expanduser().resolve())!r})\n"
        "studio"
    )
    return nbf.new_notebook(
        cells=[nbf.new_markdown_cell(f"# ortho-widgets studio: {title}"), nbf.new_code_cell(code)],
        metadata={"kernelspec": {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}},
    )


def voila_command(notebook: Path, *, port: int, open_browser: bool) -> list:
    """The command line that serves ``notebook`` with Voila on ``port`` (localhost), with this Python."""
    if not isinstance(port, int) or not 0 < port < 65536:
        raise ValueError(f"port: expected an integer from 1 to 65535, got {port!r}")
    command = [sys.executable, "-m", "voila", str(notebook), f"--port={port}", "--show_tracebacks=True"]
    if not open_browser:
        command.append("--no-browser")
    return command


def serve_studio(document=None, *, port: int = 8866, open_browser: bool = True, allow_outside: bool = False) -> int:
    """Serve the studio on ``document`` (a path, or None for the bundled sample) as a Voila app until stopped
    (``allow_outside`` as :func:`studio_notebook`).

    Writes :func:`studio_notebook` to a temporary folder, runs Voila on it (``http://localhost:<port>/``) and
    returns Voila's exit status (0 after Ctrl+C). Needs the ``widgets`` extra (Voila, ipycanvas, pythreejs).
    """
    import nbformat

    notebook = studio_notebook(document, allow_outside=allow_outside)
    with tempfile.TemporaryDirectory(prefix="ortho-widgets-studio-") as folder:
        path = Path(folder) / NOTEBOOK_NAME
        nbformat.write(notebook, path)
        command = voila_command(path, port=port, open_browser=open_browser)
        process = subprocess.Popen(command, cwd=folder)
        # Ctrl+C and a plain ``kill`` both stop Voila too (a terminated parent would leave it serving)
        previous = signal.signal(signal.SIGTERM, _interrupt)
        try:
            return process.wait()
        except KeyboardInterrupt:
            process.terminate()
            process.wait()
            return 0
        finally:
            signal.signal(signal.SIGTERM, previous)


def _interrupt(signum, frame):
    raise KeyboardInterrupt
