"""Shared by the benchmark scripts: timing with medians and writing figures into docs/*.md sections."""

from __future__ import annotations

import os
import platform
import re
import statistics
import time
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parents[1] / "docs"


def times_ms(function, *, repeat: int, warmup: int) -> list:
    """Wall times of ``repeat`` calls of ``function()`` in milliseconds, after ``warmup`` untimed ones."""
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append((time.perf_counter() - start) * 1e3)
    return times


def median_ms(function, *, repeat: int = 30, warmup: int = 3) -> float:
    """Median wall time of ``function()`` in milliseconds."""
    return statistics.median(times_ms(function, repeat=repeat, warmup=warmup))


def paired_median_ms(first, second, *, repeat: int = 50, warmup: int = 3) -> tuple:
    """Medians (ms) of two functions timed alternately, so that a change in the machine's speed during the run
    (a shared host) affects both alike and their ratio stays fair."""
    for _ in range(warmup):
        first()
        second()
    a, b = [], []
    for _ in range(repeat):
        a += times_ms(first, repeat=1, warmup=0)
        b += times_ms(second, repeat=1, warmup=0)
    return statistics.median(a), statistics.median(b)


def best_of_rounds_ms(functions, *, rounds: int = 9) -> list:
    """The fastest call of each function in milliseconds, the functions timed once each in every round, in turn
    (after one warm-up each). A burst of other load on a shared host lasts seconds: timed in rounds, it slows
    one call of every function, where calls timed back to back would lose all the calls of one."""
    for function in functions:
        function()
    best = [float("inf")] * len(functions)
    for _ in range(rounds):
        for i, function in enumerate(functions):
            best[i] = min(best[i], times_ms(function, repeat=1, warmup=0)[0])
    return best


def machine_speed_ms(*, repeat: int = 7) -> float:
    """Median time (ms) of a fixed numpy workload of small-array calls, like the model update's: how fast the
    machine is at the time of a run. It depends on no code of this project, so a run on a slow spell of a shared
    host shows as a larger figure here, whatever the code does."""
    values = np.random.default_rng(0).random((40, 2))
    rows = np.arange(0, 40, 2)

    def workload():
        for _ in range(1000):
            picked = values.take(rows, axis=0)
            np.add.reduce(picked, axis=0)
            kept = np.where(values > 0.5, values, 0.0)
            np.sqrt(kept * kept + 1.0)

    return median_ms(workload, repeat=repeat, warmup=1)


def machine() -> str:
    """One line saying what the figures were measured on."""
    python = f"{platform.python_implementation()} {platform.python_version()}"
    return f"{python}, {os.cpu_count()} cores, {platform.machine()}"


def write_section(name: str, markdown: str, *, document: str = "benchmarks.md", title: str = "Benchmarks") -> Path:
    """Replace (or append) the section between ``<!-- name:start -->`` and ``<!-- name:end -->``."""
    path = DOCS / document
    text = path.read_text(encoding="utf-8") if path.exists() else f"# {title}\n\n"
    block = f"<!-- {name}:start -->\n{markdown.strip()}\n<!-- {name}:end -->"
    pattern = re.compile(rf"<!-- {re.escape(name)}:start -->.*?<!-- {re.escape(name)}:end -->", re.S)
    text = pattern.sub(lambda _: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path
