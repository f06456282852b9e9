"""Speed of the reactive model: the update after moving one key point of one part of the 8-part sample.

Each part of the bundled sample character in turn has its middle key point moved by one pixel (front
view, epipolar lock on), back and forth and a thousandth of a pixel further each time (every state new);
the model re-runs what the move touched and publishes the new meshes. Three models: the default (the
moved part and the parts whose refinement reads it differently are reconstructed, the others standing in
as context, so every mesh equals a full reconstruction's), ``follow_overlaps=False`` (the moved part only)
and ``refine=False`` (base meshes only); then the default moving between two states only, and the bytes
the 3D preview sends per move.
Prints the figures and writes them into docs/benchmarks.md (section "model_update"). Run from the repository
root:

    python benchmarks/model_update.py
"""

from __future__ import annotations

import statistics
import time

from report import machine, machine_speed_ms, write_section  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

from ortho_widgets.config import Resolution
from ortho_widgets.data import sample_document
from ortho_widgets.model import Model

TARGET_MS = 5.0
#: the model's own share of an update (checks, history, which parts to re-run, the merged mesh)
OVERHEAD_TARGET_MS = 1.0
MOVES = 31
#: each model's moves are made in this many rounds (pooled, and the fastest round's median beside)
ROUNDS = 7
#: (px) each move goes this much past the last: every state is new, so no cache of an earlier state answers
DRIFT_PX = 1e-3
WARMUP = 2
MODES = {
    "default (the moved part and the parts that read it, exact)": {},
    "moved part only (follow_overlaps=False)": {"follow_overlaps": False},
    "base mesh only (refine=False)": {"refine": False},
}


def moved_index(doc, name: str) -> int:
    """The key point the benchmark moves: the second of the part's front stroke (its middle on a 3-point one)."""
    return min(1, len(doc.part(name).alignment["front"]) - 1)


def moves(model: Model, name: str, count: int, *, drift: float = DRIFT_PX, anchor=None, first: int = 0) -> list[dict]:
    """Move part ``name``'s key point (:func:`moved_index`) one pixel back and forth ``count`` times, each move
    ``drift`` pixels past the last position seen there (0: back and forth between two states); per-move figures.

    The moves alternate between ``anchor`` (the key point's (x, y); by default where it is now) and one pixel to
    its right, plus ``drift`` times the move's number counted from ``first``: rounds that pass the same anchor
    and go on counting visit new states of one configuration (starting from where the last round left the
    point would carry it a pixel further each round).
    """
    index = moved_index(model.document, name)
    x, y = model.document.part(name).alignment["front"][index] if anchor is None else anchor
    figures = []
    for step in range(first, first + count + WARMUP):
        start = time.perf_counter()
        target = (x + (1.0 if step % 2 == 0 else 0.0) + drift * step, y)
        if not model.move_point(name, "front", index, target):
            raise RuntimeError(f"moving a key point of {name!r} was rejected: {model.error}")
        wall = (time.perf_counter() - start) * 1e3
        if step >= first + WARMUP:
            figures.append(
                {
                    "wall": wall,
                    "update": model.last_update_ms,
                    "model": model.timings["model"],
                    "reconstruct": model.timings["total"],
                    "rerun": len(model.rerun),
                }
            )
    return figures


def drag_step_ms(model: Model, name: str, count: int = 50) -> float:
    """Median cost of one move inside ``Model.hold()`` (a drag: checked and shown, meshes deferred)."""
    index = moved_index(model.document, name)
    x, y = model.document.part(name).alignment["front"][index]
    times = []
    with model.hold():
        for step in range(count):
            start = time.perf_counter()
            model.move_point(name, "front", index, (x + (step % 3), y))
            times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times)


def bytes_per_update(doc, names) -> dict:
    """Preview3D's bytes on the wire per move, over the raw float32 positions + uint32 indices of the part."""
    from pytest import MonkeyPatch
    from wire import install

    from ortho_widgets.widgets import Preview3D

    ratios = {}
    with MonkeyPatch.context() as patch:
        recorder = install(patch)
        model = Model(doc)
        Preview3D(model)
        for name in names:
            index = moved_index(model.document, name)
            x, y = model.document.part(name).alignment["front"][index]
            recorder.clear()
            model.move_point(name, "front", index, (x + 1.0, y))
            mesh = model.parts[name]
            ratios[name] = recorder.wire_bytes() / (mesh.vertices.size * 4 + mesh.faces.size * 4)
    return ratios


def median(figures: list[dict], key: str) -> float:
    return statistics.median(f[key] for f in figures)


def main() -> None:
    resolution = Resolution()
    doc = sample_document()
    names = doc.part_names
    models = {mode: Model(doc, **options) for mode, options in MODES.items()}
    results = {mode: {name: [] for name in names} for mode in MODES}
    speeds = []  # the machine's speed, once per round and at the end
    default = next(iter(MODES))
    rounds = {mode: [] for mode in MODES}  # each model's update, median of each round's moves
    anchors = {name: tuple(doc.part(name).alignment["front"][moved_index(doc, name)]) for name in names}
    for round_index in range(ROUNDS):  # rounds interleave the models, so that a busy spell hits all alike
        speeds.append(machine_speed_ms())
        first = round_index * (MOVES + WARMUP)  # the drift counts on from the last round's moves
        for mode, model in models.items():
            for name in names:
                results[mode][name] += moves(model, name, MOVES, anchor=anchors[name], first=first)
            # each part's last MOVES figures are this round's
            rounds[mode].append(median([f for figures in results[mode].values() for f in figures[-MOVES:]], "update"))
    revisits = [f for name in names for f in moves(Model(doc), name, MOVES, drift=0.0)]
    drag = drag_step_ms(Model(doc), "arm_r")
    wire = bytes_per_update(doc, names)
    speeds.append(machine_speed_ms())
    speed = statistics.median(speeds)

    lines = [
        "## The model update",
        "",
        f"`python benchmarks/model_update.py` on {machine()}; the bundled sample character ({len(names)} parts, "
        f"560 x 560 drawings) at the default resolution ({resolution.samples} sections x {resolution.ring} "
        f"vertices per part). Each part in turn has its middle key point moved by one pixel, {MOVES} times "
        f"(`Model.move_point`, epipolar lock on), back and forth about its place in the sample and {DRIFT_PX:g} px "
        "further each time, counted on across rounds, so that every move reaches a state the model has not seen; "
        f"{ROUNDS} rounds, the models taking turns. *update* is "
        "`Model.last_update_ms` (from the call to the new meshes, before observers run), *reconstruction* "
        "the `reconstruct()` calls inside it, *model* the rest (checks, history, which parts to re-run, the "
        "merged mesh). *Fastest round* is the lowest of the rounds' medians (each over all parts' moves), the "
        "other columns are medians over every move of every round.",
        "",
        "This host is shared: its other work only ever adds time, in bursts of seconds, so one round may run at "
        "the code's own speed and the next at two thirds of it. The least disturbed of several repeats is the "
        "estimate of the code's own cost, as Python's `timeit` documentation advises for its repeats (the higher "
        "values come from other processes interfering, not from the code); the pooled medians are what the run "
        "met as it was. The target is checked on both.",
        "",
        f"The machine's speed during the run: a fixed numpy workload of small-array calls that depends on no code "
        f"of this project (`benchmarks/report.py`, `machine_speed_ms`), timed at the start of each round and at "
        f"the end, took {speed:.2f} ms (median; {min(speeds):.2f}-{max(speeds):.2f} ms); about 3.6 ms on a quiet "
        "spell. The default model's update, median of each round's "
        f"{len(names) * MOVES} moves in turn: " + ", ".join(f"{value:.2f}" for value in rounds[default]) + " ms.",
        "",
        f"| model | parts re-run | update, fastest round (ms) | update (ms) | reconstruction (ms) | model (ms) | "
        f"update < {TARGET_MS:.0f} ms: fastest round, pooled | model < {OVERHEAD_TARGET_MS:.0f} ms |",
        "| --- | ---: | ---: | ---: | ---: | ---: | --- | --- |",
    ]
    print(f"{'model':42s} {'re-run':>6s} {'fastest':>8s} {'update':>8s} {'recon':>8s} {'model':>8s}")
    for mode, per_part in results.items():
        pooled = [f for figures in per_part.values() for f in figures]
        update, model_ms, fastest = median(pooled, "update"), median(pooled, "model"), min(rounds[mode])
        lines.append(
            f"| {mode} | {median(pooled, 'rerun'):.0f} | {fastest:.2f} | {update:.2f} | "
            f"{median(pooled, 'reconstruct'):.2f} | {model_ms:.2f} | {'yes' if fastest < TARGET_MS else 'NO'}, "
            f"{'yes' if update < TARGET_MS else 'NO'} | "
            f"{'yes' if model_ms < OVERHEAD_TARGET_MS else 'NO'} |"
        )
        print(
            f"{mode:42s} {median(pooled, 'rerun'):6.0f} {fastest:8.2f} {update:8.2f} "
            f"{median(pooled, 'reconstruct'):8.2f} {model_ms:8.2f}"
        )
    lines += [
        "",
        "Per part (update ms; parts re-run in brackets):",
        "",
        "| part | " + " | ".join(results) + " |",
        "| --- | " + " | ".join("---:" for _ in results) + " |",
    ]
    for name in names:
        cells = [
            f"{median(per_part[name], 'update'):.2f} ({median(per_part[name], 'rerun'):.0f})"
            for per_part in results.values()
        ]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
        print(f"  {name:10s} " + "  ".join(cells))
    worst = max(wire.values())
    revisit = median(revisits, "update")
    lines += [
        "",
        f"Moving back and forth between the same two positions (no drift: caches keyed by content, such as the "
        f"silhouettes', answer for the state seen two moves before), the default model's update is {revisit:.2f} ms "
        "median.",
        "",
        f"One move inside `Model.hold()` (a drag: checked and shown, meshes deferred to the end): {drag:.3f} ms "
        "median.",
        "",
        "The default re-runs the moved part and then the parts whose refinement reads something else of it "
        "than before (at one of their probes: may it hide them, are they twins, is the probe on or inside its "
        "silhouette; `ortho_widgets/refinement/contacts.py`), following the readers of a re-run part only when "
        "its refined boundary moved; every re-run part sees the others through `reconstruct(..., context=)`, "
        "so each mesh equals a full reconstruction's (tested). Re-running the moved part only "
        "(`follow_overlaps=False`) is exact for that part but leaves a part that reads it as it was until that "
        "part is touched; the base mesh alone (`refine=False`) shows what the refinement costs.",
        "",
        "### Bytes per update",
        "",
        "The 3D preview's messages for one move (default model; `benchmarks/wire.py` sizes every comm message as "
        "the kernel frames and signs it), over the raw float32 positions and uint32 indices of the moved part: "
        + ", ".join(f"{name} {ratio:.2f}x" for name, ratio in wire.items())
        + f". Worst {worst:.2f}x against a target of at most 1.2x: {'met' if worst <= 1.2 else 'MISSED'}. Only "
        "the positions of parts whose mesh changed are sent (float32; the index is reused, normals are "
        "computed in the browser); a re-run part whose mesh came out the same sends nothing.",
    ]
    print(f"back and forth between two states (default model): {revisit:.2f} ms")
    print(f"one move inside a hold: {drag:.3f} ms")
    print(f"machine speed (fixed numpy workload): {speed:.2f} ms median ({min(speeds):.2f}-{max(speeds):.2f})")
    print("default model, median per round: " + ", ".join(f"{value:.2f}" for value in rounds[default]) + " ms")
    path = write_section("model_update", "\n".join(lines))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
