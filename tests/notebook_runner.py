"""Execute a notebook top to bottom on a fresh kernel, in any Python environment, with nbclient."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import nbformat

#: run by the environment's own Python: execute argv[1] in the folder argv[2], write the result to argv[3]
_SCRIPT = """
import sys
import nbformat
from nbclient import NotebookClient

source, folder, target, timeout = sys.argv[1:5]
notebook = nbformat.read(source, as_version=4)
client = NotebookClient(notebook, timeout=int(timeout), kernel_name="python3", resources={"metadata": {"path": folder}})
try:
    client.execute()
finally:
    nbformat.write(notebook, target)
"""


def execute_notebook(
    source: Path, *, folder: Path, target: Path, python: str = sys.executable, timeout: int = 600, env=None
):
    """Run every cell of ``source`` with the kernel ``python3`` of ``python``'s environment, in ``folder``.

    The executed notebook (with outputs, also after a failure) is written to ``target`` and returned. A failing
    cell raises ``AssertionError`` with nbclient's message (the cell, the error and its traceback).
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    result = subprocess.run(
        [python, "-c", _SCRIPT, str(source), str(folder), str(target), str(timeout)],
        capture_output=True,
        text=True,
        env=env if env is not None else dict(os.environ),
        timeout=timeout + 120,
    )
    if result.returncode != 0:
        raise AssertionError(f"{source.name} failed (executed copy: {target}):\n{result.stderr[-6000:]}")
    return nbformat.read(target, as_version=4)
