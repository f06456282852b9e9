"""Binder's configuration works: exactly binder/requirements.txt and binder/postBuild in a fresh virtual
environment install the package and its widget front ends, and every notebook runs there top to bottom."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from notebook_runner import execute_notebook

ROOT = Path(__file__).resolve().parents[1]
BINDER = ROOT / "binder"
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
ARTIFACTS = ROOT / "test-artifacts" / "binder"
#: the lab extensions (front ends) the notebooks need, as `jupyter labextension list` names them
EXTENSIONS = ("@jupyter-widgets/jupyterlab-manager", "ipycanvas", "jupyter-threejs", "anywidget")

pytestmark = pytest.mark.slow


def _runtime_python() -> str:
    """A Python of the version binder/runtime.txt asks for (``python-3.11``): this one, or one on PATH."""
    wanted = (BINDER / "runtime.txt").read_text(encoding="utf-8").strip().removeprefix("python-")
    if f"{sys.version_info.major}.{sys.version_info.minor}" == wanted:
        return sys.executable
    found = shutil.which(f"python{wanted}")
    if found is None:
        pytest.skip(f"binder/runtime.txt asks for Python {wanted}; no python{wanted} here")
    return found


def _run(command, *, env, cwd=ROOT, timeout=1500):
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, (
        f"{' '.join(map(str, command))} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    )
    return result.stdout + result.stderr


@pytest.fixture(scope="module")
def binder_env(tmp_path_factory):
    """(python, env): a fresh virtual environment with exactly what Binder installs, and its environment."""
    base = tmp_path_factory.mktemp("binder")
    venv = base / "venv"
    subprocess.run([_runtime_python(), "-m", "venv", str(venv)], check=True, timeout=300)
    env = {key: value for key, value in os.environ.items() if key not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["VIRTUAL_ENV"] = str(venv)
    for variable, name in {"JUPYTER_CONFIG_DIR": "config", "JUPYTER_DATA_DIR": "data", "IPYTHONDIR": "ipython"}.items():
        (base / name).mkdir()
        env[variable] = str(base / name)
    env["JUPYTER_PLATFORM_DIRS"] = "1"
    python = str(venv / "bin" / "python")
    _run([python, "-m", "pip", "install", "--quiet", "--upgrade", "pip"], env=env)
    # as repo2docker does: the requirements from the repository's root, then postBuild from the root
    _run([python, "-m", "pip", "install", "--quiet", "-r", str(BINDER / "requirements.txt")], env=env)
    _run(["bash", str(BINDER / "postBuild")], env=env)
    return python, env


def test_the_binder_environment_is_consistent_and_has_the_widget_front_ends(binder_env):
    python, env = binder_env
    _run([python, "-m", "pip", "check"], env=env)
    listed = _run([python, "-m", "jupyter", "labextension", "list"], env=env)
    missing = [name for name in EXTENSIONS if name not in listed]
    assert not missing, f"lab extensions missing in the Binder environment: {missing}\n{listed}"
    version = _run(
        [python, "-c", "import ortho_widgets, ortho_widgets.widgets; print(ortho_widgets.__version__)"], env=env
    )
    assert version.strip()


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=[path.stem for path in NOTEBOOKS])
def test_notebook_runs_in_the_binder_environment(binder_env, notebook, tmp_path):
    python, env = binder_env
    folder = tmp_path / "notebooks"
    shutil.copytree(notebook.parent, folder, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    execute_notebook(folder / notebook.name, folder=folder, target=ARTIFACTS / notebook.name, python=python, env=env)
