"""Real-browser test harness: JupyterLab (and Notebook 7, Voila) on 127.0.0.1 driven by Playwright in Chromium.

Session fixtures start one Jupyter server with its own config, runtime, settings, workspaces and IPython
folders, serving a copy of ``notebooks/`` (plus each test's own notebooks) from a temporary root, and one
headless Chromium (``/usr/bin/chromium``, the launch flags of ``shared/WIDGETS-NOTES.md``) on a fresh profile.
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
    """Mark every test in this folder ``browser`` and skip them all where no Chromium is installed."""
    skip = pytest.mark.skip(
        reason=f"browser tests need Chromium at {CHROMIUM} (Debian: apt-get install chromium); not found"
    )
    for item in items:
        if HERE in Path(str(item.fspath)).resolve().parents:
            item.add_marker(pytest.mark.browser)
            if not CHROMIUM.exists():
                item.add_marker(skip)


@pytest.fixture(scope="session")
def jupyter_server(tmp_path_factory):
    """A JupyterLab server serving a copy of ``notebooks/`` (see :class:`JupyterServer`)."""
    server = JupyterServer(tmp_path_factory.mktemp("jupyter"))
    yield server
    server.stop()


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


@pytest.fixture
def lab(request, jupyter_server, browser_context):
    """A :class:`Lab` on a new tab; its screenshots go to ``test-artifacts/browser/<test>/``."""
    artifacts = ARTIFACTS / _test_name(request)
    shutil.rmtree(artifacts, ignore_errors=True)
    artifacts.mkdir(parents=True)
    page = browser_context.new_page()
    session = Lab(page, jupyter_server, artifacts)
    yield session
    (artifacts / "console.txt").write_text("\n".join(session.console), encoding="utf-8")
    if request.node.rep_call.failed if hasattr(request.node, "rep_call") else False:
        session.shot("failure")
    page.close()
    jupyter_server.shutdown_sessions()


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    """Keep each phase's report on the item, so the ``lab`` fixture can screenshot a failure."""
    report = yield
    setattr(item, f"rep_{report.when}", report)
    return report
