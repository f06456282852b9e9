"""Real-browser test harness: JupyterLab (and Notebook 7, Voila) on 127.0.0.1 driven by Playwright in Chromium.

Session fixtures start one Jupyter server with its own config, runtime, settings, workspaces and IPython
folders, serving a copy of ``notebooks/`` (plus each test's own notebooks) from a temporary root, and one
headless Chromium (``/usr/bin/chromium``, the launch flags ``browser_harness.CHROMIUM_ARGS``) on a fresh profile.
The ``lab`` fixture gives a test a :class:`Lab`: open a notebook, wait for the kernel, run all cells, wait for
output markers, screenshot each step into ``test-artifacts/browser/<test>/<step>.png``, and evaluate
expressions in the notebook's kernel through its connection file.

Every test here is marked ``browser``; all of them are skipped, with the reason, where Chromium is missing.
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from browser_harness import ARTIFACTS, CHROMIUM, CHROMIUM_ARGS, TIMEOUT, JupyterServer, Lab  # noqa: E402

HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config, items):
    """Mark every test in this folder ``browser``, skip them all where no Chromium is installed, and run them
    last: Playwright's sync API keeps an asyncio loop running in the main thread while its session fixture
    lives, which would make every later test look as if it ran inside a kernel's event loop."""
    skip = pytest.mark.skip(
        reason=f"browser tests need Chromium at {CHROMIUM} (Debian: apt-get install chromium); not found"
    )
    browser = []
    for item in items:
        if HERE in Path(str(item.fspath)).resolve().parents:
            item.add_marker(pytest.mark.browser)
            if not CHROMIUM.exists():
                item.add_marker(skip)
            browser.append(item)
    last = {id(item) for item in browser}
    others = [item for item in items if id(item) not in last]
    items[:] = others + browser


@pytest.fixture(scope="session")
def jupyter_server(tmp_path_factory):
    """A JupyterLab server serving a copy of ``notebooks/`` (see :class:`JupyterServer`)."""
    server = JupyterServer(tmp_path_factory.mktemp("jupyter"))
    yield server
    server.stop()


@pytest.fixture(scope="session")
def voila_app(tmp_path_factory):
    """``ortho-widgets studio`` (Voila on the bundled sample) on a free port; its kernels' connection files are
    under its temporary folder (Voila keeps them in a ``voila_*`` folder of ``TMPDIR``)."""
    base = tmp_path_factory.mktemp("voila-app")
    (base / "tmp").mkdir()
    app = JupyterServer(
        base,
        command=[sys.executable, "-m", "ortho_widgets", "studio", "--no-browser", "--port={port}"],
        ready="/voila/static/",
        env={"TMPDIR": str(base / "tmp")},
    )
    app.runtime = base / "tmp"
    yield app
    app.stop()


@pytest.fixture(scope="session")
def browser_context(tmp_path_factory):
    """A headless Chromium persistent context on a fresh profile folder (Playwright, sync API)."""
    if not CHROMIUM.exists():
        pytest.skip(f"browser tests need Chromium at {CHROMIUM} (Debian: apt-get install chromium); not found")
    from playwright.sync_api import sync_playwright

    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(profile),
            executable_path=str(CHROMIUM),
            headless=True,
            args=CHROMIUM_ARGS,
            viewport={"width": 1400, "height": 1000},
        )
        context.set_default_timeout(TIMEOUT * 1000)
        yield context
        context.close()


def _test_name(request) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", request.node.name).strip("_")


def _tab(request, server, context):
    artifacts = ARTIFACTS / _test_name(request)
    shutil.rmtree(artifacts, ignore_errors=True)
    artifacts.mkdir(parents=True)
    page = context.new_page()
    session = Lab(page, server, artifacts)
    yield session
    (artifacts / "console.txt").write_text("\n".join(session.console), encoding="utf-8")
    report = getattr(request.node, "rep_call", None)
    if report is not None and report.failed:
        session.shot("failure")
    page.close()


@pytest.fixture
def lab(request, jupyter_server, browser_context):
    """A :class:`Lab` on a new tab of the JupyterLab server; screenshots go to ``test-artifacts/browser/<test>/``."""
    yield from _tab(request, jupyter_server, browser_context)
    jupyter_server.shutdown_sessions()


@pytest.fixture
def app_tab(request, voila_app, browser_context):
    """A :class:`Lab` on a new tab of the ``ortho-widgets studio`` Voila app (open it with ``ui="app"``)."""
    yield from _tab(request, voila_app, browser_context)


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    """Keep each phase's report on the item, so the ``lab`` fixture can screenshot a failure."""
    report = yield
    setattr(item, f"rep_{report.when}", report)
    return report
