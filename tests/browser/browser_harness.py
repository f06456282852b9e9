"""The browser test harness: a Jupyter server with its own folders, and the steps a test takes in a tab."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
ARTIFACTS = ROOT / "test-artifacts" / "browser"
HERE = Path(__file__).resolve().parent
CHROMIUM = Path("/usr/bin/chromium")
#: exactly the flags of shared/WIDGETS-NOTES.md: headless, no sandbox (root), no GPU, nothing reaching outside
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
]
#: seconds: starting the server, loading a page, a kernel becoming idle, cells producing output
TIMEOUT = 90
#: JupyterLab user settings written before the server starts: no news, no update checks, no restored tabs
LAB_SETTINGS = {
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {"fetchNews": "false", "checkForUpdates": False},
}


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _get_json(url: str):
    with urllib.request.urlopen(url, timeout=10) as response:  # noqa: S310 (127.0.0.1 only)
        return json.loads(response.read())


class JupyterServer:
    """One ``jupyter lab`` process on 127.0.0.1 with its own folders; ``url`` is its base URL.

    ``command`` replaces the server's command line (``{port}`` and ``{root}`` are filled in) and ``ready`` is the
    path that answers once it serves: :func:`voila_app` runs ``ortho-widgets studio`` this way.
    """

    def __init__(self, base: Path, command: list | None = None, ready: str = "/api/status", env: dict | None = None):
        self.base = base
        self.ready = ready
        self.root = base / "root"
        self.port = _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.env = dict(os.environ)
        dirs = {
            "JUPYTER_CONFIG_DIR": "config",
            "JUPYTER_RUNTIME_DIR": "runtime",
            "JUPYTERLAB_SETTINGS_DIR": "settings",
            "JUPYTERLAB_WORKSPACES_DIR": "workspaces",
            "IPYTHONDIR": "ipython",
            "JUPYTER_DATA_DIR": "data",
        }
        for variable, name in dirs.items():
            (base / name).mkdir(parents=True, exist_ok=True)
            self.env[variable] = str(base / name)
        self.env["JUPYTER_PLATFORM_DIRS"] = "1"
        self.env.update(env or {})
        self.runtime = base / "runtime"
        for name, settings in LAB_SETTINGS.items():
            path = base / "settings" / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(settings), encoding="utf-8")
        if NOTEBOOKS.exists():
            shutil.copytree(NOTEBOOKS, self.root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
        self.root.mkdir(exist_ok=True)
        self.log = open(base / "server.log", "wb")  # noqa: SIM115 (closed in stop())
        command = command or [
            sys.executable,
            "-m",
            "jupyterlab",
            "--no-browser",
            "--ServerApp.ip=127.0.0.1",
            "--ServerApp.port={port}",
            "--ServerApp.port_retries=0",
            "--IdentityProvider.token=",
            "--ServerApp.password=",
            "--ServerApp.allow_root=True",
            "--ServerApp.disable_check_xsrf=True",
            "--ServerApp.root_dir={root}",
            "--LabApp.news_url=None",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            "--LabApp.expose_app_in_browser=True",
            "--JupyterNotebookApp.expose_app_in_browser=True",
        ]
        self.process = subprocess.Popen(
            [part.format(port=self.port, root=self.root) for part in command],
            env=self.env,
            cwd=self.root,
            stdout=self.log,
            stderr=subprocess.STDOUT,
        )
        self._wait_ready(command)

    def _wait_ready(self, command) -> None:
        deadline = time.monotonic() + TIMEOUT
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"{command[2]} exited with {self.process.returncode}:\n{self.server_log()}")
            try:
                with urllib.request.urlopen(self.url + self.ready, timeout=10):  # noqa: S310 (127.0.0.1 only)
                    return
            except urllib.error.HTTPError:
                return  # it answers
            except OSError:
                time.sleep(0.25)
        raise RuntimeError(f"{command[2]} did not answer on {self.url} in {TIMEOUT} s:\n{self.server_log()}")

    def server_log(self) -> str:
        """The server's output so far (for failure messages)."""
        self.log.flush()
        return (self.base / "server.log").read_text(encoding="utf-8", errors="replace")[-4000:]

    def api(self, path: str):
        """GET ``/api/<path>`` and decode the JSON."""
        return _get_json(f"{self.url}/api/{path}")

    def delete(self, path: str) -> None:
        """DELETE ``/api/<path>`` (shut a session or a kernel down)."""
        request = urllib.request.Request(f"{self.url}/api/{path}", method="DELETE")
        with urllib.request.urlopen(request, timeout=30):  # noqa: S310 (127.0.0.1 only)
            pass

    def shutdown_sessions(self) -> None:
        """Shut every session and kernel down (between tests, so each opens a fresh kernel)."""
        for session in self.api("sessions"):
            self.delete(f"sessions/{session['id']}")
        for kernel in self.api("kernels"):
            self.delete(f"kernels/{kernel['id']}")

    def stop(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.log.close()


class Lab:
    """One browser tab on the test server, with the steps every browser test takes.

    Attributes
    ----------
    page : the Playwright page
    server : the :class:`JupyterServer`
    artifacts : the folder this test's screenshots go to
    console : console messages of the page, as ``"type: text"`` strings
    """

    #: the notebook in front (Lab keeps hidden panels in the DOM)
    PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"

    def __init__(self, page, server: JupyterServer, artifacts: Path):
        self.page = page
        self.server = server
        self.artifacts = artifacts
        self.console = []
        self.ui = "lab"
        self.path = None
        page.on("console", lambda message: self.console.append(f"{message.type}: {message.text}"))
        page.on("pageerror", lambda error: self.console.append(f"pageerror: {error}"))

    # -- files and pages -------------------------------------------------------------------------------
    def add_notebook(self, source: Path, name: str | None = None) -> str:
        """Copy a notebook (or any file) into the server's root; returns its path relative to the root."""
        target = self.server.root / (name or source.name)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
        return target.relative_to(self.server.root).as_posix()

    def open(self, path: str, ui: str = "lab") -> None:
        """Open a notebook in JupyterLab (``ui="lab"``), Notebook 7 (``"notebook"``) or Voila (``"voila"``), or
        the page of a standalone Voila app (``"app"``, ``path`` relative to its root URL)."""
        self.ui, self.path = ui, path
        url = {
            "lab": f"{self.server.url}/lab/tree/{path}?reset",
            "notebook": f"{self.server.url}/notebooks/{path}",
            "voila": f"{self.server.url}/voila/render/{path}",
            "app": f"{self.server.url}/{path}",
        }[ui]
        self.page.goto(url)
        if ui in ("voila", "app"):
            return
        self.page.wait_for_selector(self.panel_selector + " .jp-Cell", state="attached")
        self.wait_kernel_idle()

    @property
    def panel_selector(self) -> str:
        """CSS selector of the notebook in front (Notebook 7 has one notebook per page)."""
        return self.PANEL if self.ui == "lab" else ".jp-NotebookPanel"

    @property
    def panel(self):
        return self.page.locator(self.panel_selector)

    # -- the kernel ------------------------------------------------------------------------------------
    def kernel_id(self) -> str:
        """The id of the kernel of the open notebook (from ``/api/sessions``)."""
        deadline = time.monotonic() + TIMEOUT
        while time.monotonic() < deadline:
            for session in self.server.api("sessions"):
                if self.path is None or session["path"] == self.path:
                    if session.get("kernel"):
                        return session["kernel"]["id"]
            time.sleep(0.25)
        raise AssertionError(f"no kernel for {self.path!r} in /api/sessions after {TIMEOUT} s")

    def connection_file(self) -> Path:
        """The open notebook's kernel connection file (Voila's kernels have no session: its newest kernel)."""
        if self.ui not in ("voila", "app"):
            return self.server.runtime / f"kernel-{self.kernel_id()}.json"
        deadline = time.monotonic() + TIMEOUT
        while not (found := sorted(self.server.runtime.rglob("kernel-*.json"), key=lambda p: p.stat().st_mtime)):
            if time.monotonic() > deadline:
                raise AssertionError(f"no kernel connection file in {self.server.runtime} after {TIMEOUT} s")
            time.sleep(0.25)
        return found[-1]

    def wait_kernel_idle(self) -> None:
        """Poll ``/api/kernels`` until the notebook's kernel says idle ("Run All" before that runs nothing)."""
        kernel = self.kernel_id()
        deadline = time.monotonic() + TIMEOUT
        state = None
        while time.monotonic() < deadline:
            state = next((k["execution_state"] for k in self.server.api("kernels") if k["id"] == kernel), None)
            if state == "idle":
                # the page's own "kernel ready" comes a moment after the server's
                self.page.wait_for_function(
                    "() => { const a = window.jupyterapp; const w = a && a.shell.currentWidget;"
                    " const k = w && w.sessionContext && w.sessionContext.session"
                    " && w.sessionContext.session.kernel;"
                    " return !!k && k.connectionStatus === 'connected' && k.status === 'idle'; }"
                )
                return
            time.sleep(0.25)
        raise AssertionError(f"kernel {kernel} still {state!r} after {TIMEOUT} s")

    def kernel_client(self):
        """A blocking jupyter_client connected to the notebook's kernel through its connection file."""
        from jupyter_client import BlockingKernelClient

        client = BlockingKernelClient(connection_file=str(self.connection_file()))
        client.load_connection_file()
        client.start_channels()
        client.wait_for_ready(timeout=TIMEOUT)
        return client

    def kernel_eval(self, expression: str, setup: str = ""):
        """Evaluate ``expression`` in the notebook's kernel (after ``setup`` code) and return it JSON-decoded.

        The code runs from a second client, so nothing is added to the notebook.
        """
        client = self.kernel_client()
        stream = []
        code = f"{setup}\nimport json as _json\nprint('@@' + _json.dumps({expression}))"

        def hook(message):
            if message["msg_type"] == "stream":
                stream.append(message["content"]["text"])
            elif message["msg_type"] == "error":
                stream.append("\n".join(message["content"]["traceback"]))

        try:
            reply = client.execute_interactive(code, output_hook=hook, timeout=TIMEOUT, store_history=False)
        finally:
            client.stop_channels()
        text = "".join(stream)
        if reply["content"]["status"] != "ok" or "@@" not in text:
            raise AssertionError(f"kernel could not evaluate {expression!r}:\n{text}")
        return json.loads(text.rsplit("@@", 1)[1])

    def poll_kernel(self, expression: str, predicate, *, timeout: float = 20, setup: str = ""):
        """Evaluate ``expression`` in the kernel until ``predicate(value)`` holds or ``timeout`` s pass; returns
        the last value (events from the page reach the kernel a moment after the page sends them)."""
        deadline = time.monotonic() + timeout
        while True:
            value = self.kernel_eval(expression, setup)
            if predicate(value) or time.monotonic() > deadline:
                return value
            time.sleep(0.2)

    def wait_kernel(self, expression: str, predicate, *, timeout: float = 20, setup: str = ""):
        """Like :meth:`poll_kernel`, and fail if ``predicate`` still does not hold."""
        value = self.poll_kernel(expression, predicate, timeout=timeout, setup=setup)
        assert predicate(value), f"{expression} = {value!r} after {timeout} s"
        return value

    # -- the notebook ----------------------------------------------------------------------------------
    def command(self, name: str, args: dict | None = None) -> None:
        """Execute a JupyterLab command (the app is exposed in the page by ``expose_app_in_browser``)."""
        self.page.evaluate("([name, args]) => window.jupyterapp.commands.execute(name, args)", [name, args or {}])

    def run_all(self) -> None:
        """Run every cell of the notebook in front."""
        self.wait_kernel_idle()
        self.command("notebook:run-all-cells")

    def wait_output(self, marker: str, *, timeout: float = TIMEOUT) -> None:
        """Wait until an output area (not a cell's source) of the notebook in front contains ``marker``."""
        scope = "" if self.ui in ("voila", "app") else self.panel_selector + " "
        self.page.locator(f"{scope}.jp-OutputArea-output", has_text=marker).first.wait_for(
            state="attached", timeout=timeout * 1000
        )

    def wait_idle_after_run(self) -> None:
        """Wait until no cell of the notebook in front is queued or running (``[*]``)."""
        self.page.wait_for_function(
            "(sel) => { const p = document.querySelector(sel); if (!p) return false;"
            " return ![...p.querySelectorAll('.jp-InputPrompt')].some(e => e.textContent.includes('*')); }",
            arg=self.panel_selector,
        )

    def notebook_state(self) -> dict:
        """What the notebook's own shortcuts change: its cells (type and text), cell count and view state.

        Returns a dict with ``cells`` (list of ``[cell_type, source]``), ``active`` (active cell index),
        ``mode`` (command or edit), ``line_numbers`` (visible line number gutters) and ``dirty``.
        """
        return self.page.evaluate(
            """(sel) => {
                const w = window.jupyterapp.shell.currentWidget;
                const nb = w.content;
                const cells = [];
                for (let i = 0; i < nb.model.cells.length; i++) {
                    const c = nb.model.cells.get(i);
                    cells.push([c.type, c.sharedModel.getSource()]);
                }
                const panel = document.querySelector(sel);
                return {
                    cells,
                    active: nb.activeCellIndex,
                    mode: nb.mode,
                    line_numbers: panel.querySelectorAll('.cm-lineNumbers').length,
                    dirty: w.context.model.dirty,
                };
            }""",
            self.panel_selector,
        )

    # -- pixels and pictures ---------------------------------------------------------------------------
    def shot(self, step: str, locator=None) -> Path:
        """Save a screenshot of the page (or of ``locator``) as ``<artifacts>/<step>.png``."""
        path = self.artifacts / f"{step}.png"
        (locator or self.page).screenshot(path=str(path))
        return path

    def canvas_ink(self, locator) -> dict:
        """Read a 2D ``<canvas>``'s pixels in the page: how many are not transparent and not white."""
        return locator.evaluate(
            """(c) => {
                const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
                let opaque = 0, ink = 0;
                for (let i = 0; i < d.length; i += 4) {
                    if (d[i + 3] > 0) {
                        opaque++;
                        if (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200) ink++;
                    }
                }
                return {width: c.width, height: c.height, opaque, ink};
            }"""
        )

    def element_pixels(self, locator, step: str):
        """Screenshot an element (e.g. a WebGL canvas) to ``<step>.png`` and return it as an (h, w, 3) uint8 array."""
        import cv2

        path = self.shot(step, locator)
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def foreground(image, *, tolerance: int = 12) -> int:
    """Pixels of an (h, w, 3) image that differ from its corner colour (the background) by more than ``tolerance``."""
    import numpy as np

    background = image[0, 0].astype(int)
    return int((np.abs(image.astype(int) - background).max(axis=2) > tolerance).sum())
