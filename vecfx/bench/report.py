"""The whole report: every effect, the named workloads and any scene files at each size,
printed as a table and a summary against the targets, optionally written as JSON."""

from __future__ import annotations

import json
import os
import statistics
from collections.abc import Callable
from typing import Any

from .. import effects as effect_registry
from ..params import ParamError
from ..scene import load
from .layers import LAYER_TIMES
from .memory import LONG_RUN_GROWTH_MB, long_run_memory, peak_memory, sample_scenes
from .peer import peer_available
from .scaling import scaling, scaling_plot
from .timing import COLUMNS, bench_scene
from .workloads import CASES, DEFAULT_SIZES, effect_scene

_HEADER = (f"{'effect or scene':22s} {'size':>9s} {'model':>7s} {'raster':>7s} {'encode':>7s} {'png':>7s} "
           f"{'svg':>7s} {'pdf':>7s} {'json':>7s} {'floor':>7s} {'png/fl':>6s} {'svg/r':>6s} {'pdf/r':>6s} "
           f"{'calls':>6s} {'png kB':>7s} {'svg kB':>7s}")
# The ratios the summary checks, each with its target (at most).
TARGETS = (("png_vs_floor", 1.0), ("svg_vs_raster", 1.5), ("pdf_vs_raster", 3.0))


def _print_row(label: str, width: int, height: int, result: dict, peer: bool) -> None:
    cells = [f"{result.get(f'{name}_ms', float('nan')):7.2f}" for name in COLUMNS]
    ratios = [f"{result.get(key, float('nan')):6.2f}" for key, _ in TARGETS]
    line = (f"{label[:22]:22s} {f'{width}x{height}':>9s} " + " ".join(cells) + " " + " ".join(ratios)
            + f" {result['cairo_calls']:6d} {result['png_bytes'] / 1e3:7.1f} {result['svg_bytes'] / 1e3:7.1f}")
    if peer and "peer_svg_ms" in result:
        line += f"   peer svg {result['peer_svg_ms']:7.1f} png {result['peer_png_ms']:7.1f}"
    print(line, flush=True)


def _effect_rows(names, sizes, frames: int, floor: bool, peer: bool, done: Callable[[], object]) -> list[dict]:
    rows = []
    for name in names:
        for width, height in sizes:
            try:
                scene = effect_scene(name, width, height, frames)
            except ParamError as error:  # e.g. a world-space effect that needs a camera
                print(f"{name}: skipped ({error})")
                break
            result = {"effect": name, "width": width, "height": height, **bench_scene(scene, frames, floor, peer)}
            rows.append(result)
            _print_row(name, width, height, result, peer)
        done()
    return rows


def _case_rows(cases, frames: int, floor: bool, peer: bool, done: Callable[[], object]) -> list[dict]:
    rows = []
    for label, name, (width, height), params in cases:
        scene = effect_scene(name, width, height, frames, **params)
        result = {"case": label, "effect": name, "width": width, "height": height,
                  **bench_scene(scene, frames, floor, peer)}
        _print_row(label, width, height, result, peer)
        rows.append(result)
        done()
    return rows


def _scene_rows(paths, frames: int, floor: bool, peer: bool, layers: bool,
                done: Callable[[], object]) -> list[dict]:
    rows = []
    for path in paths:
        scene = load(path)
        by_layer = layers and len(scene.layers) > 1
        result = {"scene": os.path.basename(path), "width": scene.width, "height": scene.height,
                  **bench_scene(scene, min(frames, scene.frames), floor, peer, layers=by_layer)}
        rows.append(result)
        _print_row(os.path.basename(path), scene.width, scene.height, result, peer)
        if by_layer:
            _print_layers(result["layers"], result["frame_own"])
        done()
    return rows


_LAYER_HEADER = (f"  {'  layer (drawing order)':26s} {'effect':>12s} {'model':>7s} {'draw':>7s} {'solids':>7s} "
                 f"{'compose':>7s} {'raster':>7s} {'paths':>7s} {'dots':>8s} {'calls':>6s} {'svg kB':>8s}")


def _print_layers(layers: list[dict], own: dict) -> None:
    """A scene row's layers, and what its frame spends outside them."""
    print(_LAYER_HEADER)
    for row in layers:
        times = " ".join(f"{row[f'{column}_ms']:7.2f}" for column in LAYER_TIMES[:4])
        print(f"    {row['layer'][:24]:24s} {row['effect'][:12]:>12s} {times} {row['raster_ms']:7.2f} "
              f"{row['paths']:7d} {row['dots']:8d} {row['cairo_calls']:6d} {row['svg_bytes'] / 1e3:8.1f}")
    print(f"    {'(the frame itself)':24s} {'':>12s} {'':>7s} {'':>7s} {'':>7s} {'':>7s} "
          f"{own['raster_ms']:7.2f} {'':>7s} {'':>8s} {own['cairo_calls']:6d} {own['svg_bytes'] / 1e3:8.1f}",
          flush=True)


def run_bench(sizes=None, frames: int = 8, json_path: str | None = None, only=None, scenes=(),
              cases: bool = True, throughput: bool = False, floor: bool = True, peer: bool = False,
              scale: bool = False, plot: str | None = None, memory: bool = False,
              memory_samples: str | None = "samples", layers: bool = True,
              on_workload: Callable[[int, int], object] | None = None) -> int:
    """Time every registered effect (defaults) at each size, the named cases, each scene
    file given (with `layers`, a scene of several layers also layer by layer); optionally
    the peer, scaling (and its plot), memory (one effect's peak, and a long-lived process
    going round the scenes in the folder `memory_samples`) and throughput.
    `on_workload(done, total)` is called before the table and as each effect (at every
    size), case and scene of it is timed (a progress bar)."""
    sizes = sizes or DEFAULT_SIZES
    names = only if only is not None else effect_registry.names()
    timed_cases = [case for case in CASES if case[1] in effect_registry.names()] if cases else []
    total, done = len(names) + len(timed_cases) + len(scenes), 0
    report_progress = on_workload or (lambda done, total: None)
    report_progress(0, total)

    def workload_done() -> None:
        nonlocal done
        done += 1
        report_progress(done, total)

    if peer and not peer_available():
        print("peer column skipped: drawsvg and cairosvg are not installed (pip install drawsvg cairosvg)")
        peer = False
    print(f"milliseconds per frame (median of {frames} frames; png/svg/pdf include the model; "
          "floor = precomputed call-by-call Cairo + Cairo's PNG writer; calls = Cairo calls per frame)")
    print(_HEADER)
    rows = _effect_rows(names, sizes, frames, floor, peer, workload_done)
    rows += _case_rows(timed_cases, frames, floor, peer, workload_done)
    rows += _scene_rows(scenes, frames, floor, peer, layers, workload_done)
    report: dict[str, Any] = {"frames": frames, "results": rows, "summary": _summary(rows)}
    _print_summary(report["summary"])
    if scale or plot:
        print("model cost against element count (1920x1080):")
        report["scaling"] = scaling()
        if plot:
            scaling_plot(report["scaling"], plot)
            print(f"wrote {plot}")
    if memory:
        report["memory"] = _memory(memory_samples)
    if throughput:
        report["throughput"] = _throughput()
    if json_path:
        with open(json_path, "w", encoding="utf-8") as stream:
            json.dump(report, stream, indent=2)
        print(f"wrote {json_path}")
    return 0


def _memory(samples: str | None) -> dict:
    measured = peak_memory()
    print(f"peak RSS, {measured['frames']} frames {measured['size']} png+svg "
          f"({measured['effect']}): " + ", ".join(f"{v:.0f}" for v in measured["peak_rss_mb"])
          + " MB at 10%/50%/100%", flush=True)
    if samples is None or not os.path.isdir(samples):
        print(f"long-lived process: skipped (no scene folder {samples or 'samples'}; give --samples DIR)")
        return measured
    run = long_run_memory(sample_scenes(samples))
    met = "met" if run["growth_mb"] <= LONG_RUN_GROWTH_MB else "NOT met"
    print(f"long-lived process, {run['frames']:,} frames going round the {run['scenes']} scenes in {samples} "
          f"({'+'.join(run['formats'])}, each at its own size): RSS {run['first_round_mb']:.0f} MB after the first "
          f"round, at most {max(run['rss_mb']):.0f} MB over {len(run['rss_mb'])} rounds; growth "
          f"{run['growth_mb']:.0f} MB (target <= {LONG_RUN_GROWTH_MB:.0f}, {met}); peak {run['peak_rss_mb']:.0f} MB; "
          f"{run['seconds']:.0f} s")
    return {**measured, "long_run": run}


def _throughput() -> dict:
    from ..output.throughput import render_throughput

    measured = render_throughput(frames=96, workers=(1, 2), size=(1920, 1080))
    print(f"render throughput, {measured['frames']} frames {measured['size']} png+svg: "
          + ", ".join(f"{k} worker{'' if k == 1 else 's'} {v:.1f} frames/s" if isinstance(k, int)
                      else f"{k} {v:.1f} frames/s" for k, v in measured["fps"].items())
          + f"; scaling {measured['scaling']:.2f}x (target >= 1.8), against one thread "
          f"{measured['process_scaling']:.2f}x")
    return {**measured, "fps": {str(k): v for k, v in measured["fps"].items()}}


def _summary(rows: list[dict]) -> dict:
    """Worst ratios over all rows, against the targets."""
    summary = {}
    for key, target in TARGETS:
        values = [(row[key], row.get("case") or row.get("scene") or row["effect"], f"{row['width']}x{row['height']}")
                  for row in rows if key in row]
        if values:
            worst = max(values)
            met = sum(1 for value, *_ in values if value <= target)
            summary[key] = {"target": target, "worst": worst[0], "worst_at": f"{worst[1]} {worst[2]}",
                            "median": statistics.median(v for v, *_ in values), "met": met, "of": len(values)}
    return summary


def _print_summary(summary: dict) -> None:
    for key, values in summary.items():
        print(f"{key}: target <= {values['target']:.1f}; median {values['median']:.2f}, worst {values['worst']:.2f} "
              f"({values['worst_at']}); met in {values['met']} of {values['of']}")
