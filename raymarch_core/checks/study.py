"""Error against run time: sweep the marcher's accuracy knobs on every engine.

For one scene, each knob is varied alone from the scene's own settings, and each
setting is rendered by each engine (reference float64, gl float32, gl float64).
For every (knob, value, engine) the study records the run time (median of
repeats), the mean and max steps, and the errors:

* depth |Z - t_true| against the analytic ray caster: mean, 95th percentile, max
  (on pixels both hit; blank for scenes with smooth CSG, which have no exact hit);
* hit/miss disagreement with the analytic caster, in % of pixels;
* the normal's angle error against the analytic normal: mean and 95th percentile,
  from a second render with shading "normals";
* the image error against a converged render (the reference with epsilon 1e-7,
  4096 steps, normal_epsilon 1e-6, plain stepping), at the same size: mean and max
  |diff| and % of pixels over 1/255.

Rows are appended to the CSV as they are measured, so an interrupted sweep keeps
every row already done.
"""

from __future__ import annotations

import csv
import math
import statistics
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import limits
from ..engines.registry import MARCHERS as ENGINES
from ..engines.registry import render as render_engine
from ..image import frame_array
from ..render import view_of
from ..scene import RENDER_KEYS, Scene
from ..schema import KeyPathError, printable
from .analytic import NoGroundTruth, ground_truth

DEFAULT_KNOBS: dict[str, list] = {
    "epsilon": [1e-2, 1e-3, 1e-4, 1e-5, 1e-6],
    "relative_epsilon": [1e-2, 1e-3, 1e-4, 1e-5],
    "max_steps": [16, 32, 64, 128, 256],
    "normal_epsilon": [1e-2, 1e-3, 1e-4, 1e-5, 1e-6],
    "relaxation": [1.0, 1.2, 1.4, 1.6, 1.8],
    "enhanced_step": [False, True],
    "resolution": ["32x24", "64x48", "128x96"],
}
CONVERGED = {"epsilon": 1e-7, "relative_epsilon": False, "max_steps": 4096, "normal_epsilon": 1e-6,
             "relaxation": 1.0, "enhanced_step": False}
COLUMNS = ["scene", "knob", "value", "engine", "width", "height", "seconds", "evaluations", "mean_steps", "max_steps",
           "depth_mean", "depth_p95", "depth_max", "hit_disagreement_pct", "normal_mean_deg", "normal_p95_deg",
           "image_mean", "image_max", "image_over_pct"]


class StudyError(ValueError):
    """An unknown knob or a value out of range (exit code 2)."""


def parse_knob(text: str) -> tuple[str, list]:
    """``NAME=v1,v2,...`` -> (name, checked values)."""
    name, sep, values = text.partition("=")
    if not sep or name not in DEFAULT_KNOBS:
        raise StudyError(f"--knob {text}: expected NAME=V1,V2,... with NAME one of {', '.join(DEFAULT_KNOBS)}")
    parsed = []
    for item in values.split(","):
        item = item.strip()
        try:
            if name == "enhanced_step":
                if item.lower() not in ("true", "false"):
                    raise ValueError(f"expected true or false, got {item!r}")
                value = item.lower() == "true"
            else:
                value = item if name == "resolution" else (int(item) if name == "max_steps" else float(item))
            apply(None, name, value)
        except (ValueError, KeyPathError) as err:
            detail = err.describe() if isinstance(err, KeyPathError) else str(err)
            raise StudyError(f"--knob {name}: {item!r} is out of range ({detail})") from None
        parsed.append(value)
    return name, parsed


def apply(scene: Scene | None, knob: str, value) -> Scene | None:
    """The scene with one knob set (validated by the loader's own checks)."""
    if knob == "resolution":
        w, _, h = str(value).lower().partition("x")
        if not (w.isdigit() and h.isdigit() and int(w) > 0 and int(h) > 0):
            raise ValueError(f"expected WIDTHxHEIGHT, got {value!r}")
        problem = limits.size_problem(int(w), int(h))  # the limits --size is held to
        if problem:
            raise ValueError(problem)
        return scene and scene.with_render(width=int(w), height=int(h))
    key = "epsilon" if knob == "relative_epsilon" else knob
    checked = RENDER_KEYS[key][0](value, f"render.{key}")
    if scene is None:
        return None
    changes = {key: checked}
    if knob in ("relative_epsilon", "epsilon"):
        changes["relative_epsilon"] = knob == "relative_epsilon"
    return scene.with_render(**changes)


@dataclass
class Truth:
    hit: np.ndarray | None
    t: np.ndarray | None
    normal: np.ndarray | None


def truth_of(scene: Scene) -> Truth:
    try:
        hits = ground_truth(scene, view_of(scene))
    except NoGroundTruth:
        return Truth(None, None, None)
    shape = (scene.render.height, scene.render.width)
    hit = np.array([h is not None for h in hits]).reshape(shape)
    t = np.array([math.inf if h is None else h.t for h in hits]).reshape(shape)
    normal = np.array([(math.nan,) * 3 if h is None or h.normal is None else h.normal for h in hits])
    return Truth(hit, t, normal.reshape(*shape, 3))


def measure(scene: Scene, engine: str, truth: Truth, converged: np.ndarray, repeats: int,
            workers: int | None) -> dict:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        frame = render_engine(scene, engine, workers)
        times.append(time.perf_counter() - start)
    pixels = frame_array(frame)
    hit = pixels[..., 3] > 0.5
    steps = pixels[..., 5]
    row = {"width": scene.render.width, "height": scene.render.height, "seconds": statistics.median(times),
           "evaluations": evaluations(scene), "mean_steps": float(steps.mean()), "max_steps": float(steps.max())}
    if truth.hit is not None:
        both = hit & truth.hit
        dz = np.abs(pixels[..., 4][both] - truth.t[both])
        if dz.size:
            row.update(depth_mean=float(dz.mean()), depth_p95=float(np.percentile(dz, 95)),
                       depth_max=float(dz.max()))
        row["hit_disagreement_pct"] = 100.0 * float((hit != truth.hit).mean())
        normals = frame_array(render_engine(scene.with_render(shading="normals"), engine, workers))
        n = 2.0 * normals[..., :3] - 1.0
        usable = both & ~np.isnan(truth.normal).any(axis=2)
        if usable.any():
            cos = np.einsum("ij,ij->i", n[usable] / np.linalg.norm(n[usable], axis=1, keepdims=True),
                            truth.normal[usable])
            angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
            row.update(normal_mean_deg=float(angle.mean()), normal_p95_deg=float(np.percentile(angle, 95)))
    diff = np.abs(np.clip(pixels[..., :3], 0, 1) - np.clip(converged[..., :3], 0, 1)).max(axis=2)
    row.update(image_mean=float(diff.mean()), image_max=float(diff.max()),
               image_over_pct=100.0 * float((diff > 1.0 / 255.0).mean()))
    return row


def evaluations(scene: Scene) -> float:
    """Mean primitive evaluations per pixel (checks/cost.py): counted by gl where it runs (both
    engines count the same), else by the reference."""
    from .cost import gl_costs, reference_costs

    try:
        costs = gl_costs(scene)
    except RuntimeError:  # no EGL here
        costs = reference_costs(scene)
    return float(costs.sum(axis=2).mean())


def sweep(scene: Scene, knobs: dict[str, list], engines: list[str], repeats: int = 3,
          workers: int | None = None, size: tuple[int, int] | None = None) -> Iterator[dict]:
    """One row per (knob, value, engine), yielded as it is measured; a sweep past the work
    budget is refused here, before the first render (and before the caller opens its CSV)."""
    if size:
        scene = scene.with_render(width=size[0], height=size[1])
    check_budget(scene, knobs, engines, repeats)
    return _rows(scene, knobs, engines, repeats, workers)


def _rows(scene: Scene, knobs: dict[str, list], engines: list[str], repeats: int,
          workers: int | None) -> Iterator[dict]:
    cache: dict[tuple[int, int], tuple[Truth, np.ndarray]] = {}
    name = Path(scene.source).stem
    for knob, values in knobs.items():
        for value in values:
            setting = apply(scene, knob, value)
            key = (setting.render.width, setting.render.height)
            if key not in cache:
                converged = frame_array(render_engine(setting.with_render(**CONVERGED), "reference", workers))
                cache[key] = (truth_of(setting), converged)
            truth, converged = cache[key]
            for engine in engines:
                row = {"scene": name, "knob": knob, "value": value, "engine": engine}
                row.update(measure(setting, engine, truth, converged, repeats if engine != "reference" else 1,
                                   workers))
                yield row


def check_budget(scene: Scene, knobs: dict[str, list], engines: list[str], repeats: int) -> None:
    """Refuse, before the first render, a sweep whose renders together pass the work budget:
    per setting, its converged reference (once per size) and each engine's timed renders,
    each with a normals render (made where the scene has an analytic answer) (budget.py)."""
    from ..budget import EVALUATIONS, BudgetError, check_shader, render_work

    total, sizes, heaviest = 0.0, set(), (0.0, "")
    for knob, values in knobs.items():
        for value in values:
            setting = apply(scene, knob, value)
            work = 0.0
            key = (setting.render.width, setting.render.height)
            if key not in sizes:
                sizes.add(key)
                work += render_work(setting.with_render(**CONVERGED))
            for engine in engines:
                if engine.startswith("gl"):
                    check_shader(setting)
                runs = repeats if engine != "reference" else 1
                work += render_work(setting) * runs + render_work(setting.with_render(shading="normals"))
            total += work
            heaviest = max(heaviest, (work, f"{knob} = {value}"))
    if total > EVALUATIONS.value:
        raise BudgetError(f"{printable(scene.source)}: this study's renders may take up to {total:,.3g} node "
                          f"evaluations (the heaviest setting, {heaviest[1]}, {heaviest[0]:,.3g}); expected "
                          f"{EVALUATIONS.advice()}: fewer values, a smaller --size, or fewer --repeats")


def write_csv(rows: Iterator[dict], path: Path, progress: Callable[[dict], None] | None = None) -> list[dict]:
    """Append rows to the CSV as they come (flushed each time); returns them.  The CSV is
    meant to survive an interrupt: it holds every setting measured so far."""
    from ..files import record

    done = []
    with path.open("w", newline="") as handle:
        record(path, "the settings measured so far")
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        handle.flush()
        for row in rows:
            writer.writerow({k: row.get(k, "") for k in COLUMNS})
            handle.flush()
            done.append(row)
            if progress:
                progress(row)
    return done


def error_of(row: dict) -> float:
    """The error a plot puts on its y axis: the 95th percentile depth error where an
    analytic answer exists, else the mean image error against the converged render."""
    value = row.get("depth_p95")
    return value if value not in (None, "") else row["image_mean"]


def pareto(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points no other point beats in both time and error, by time."""
    front = []
    for x, y in sorted(points):
        if not front or y < front[-1][1]:
            front.append((x, y))
    return front


def plot(rows: list[dict], path: Path, title: str) -> None:
    """One column per engine; above, error against run time, below, against evaluations per
    pixel; a line per knob through its values (each annotated), log axes, the Pareto front."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    engines = [e for e in ENGINES if any(r["engine"] == e for r in rows)]
    fig, axes = plt.subplots(2, len(engines), figsize=(4.6 * len(engines) + 0.6, 8.0), dpi=110, squeeze=False)
    colours = dict(zip(DEFAULT_KNOBS, plt.rcParams["axes.prop_cycle"].by_key()["color"], strict=False))
    has_depth = any(r.get("depth_p95") not in (None, "") for r in rows)
    for column, engine in enumerate(engines):
        mine = [r for r in rows if r["engine"] == engine]
        for row_axes, x_of, label in ((0, lambda r: r["seconds"], "run time per render, s"),
                                      (1, lambda r: r["evaluations"], "evaluations per pixel")):
            ax = axes[row_axes][column]
            for knob in dict.fromkeys(r["knob"] for r in mine):
                line = [r for r in mine if r["knob"] == knob]
                xs, ys = [x_of(r) for r in line], [max(error_of(r), 1e-12) for r in line]
                ax.plot(xs, ys, marker="o", markersize=3, linewidth=1, color=colours.get(knob), label=knob)
                for r, x, y in zip(line, xs, ys, strict=True):
                    ax.annotate(f"{r['value']:g}" if isinstance(r["value"], float) else str(r["value"]), (x, y),
                                textcoords="offset points", xytext=(3, 3), fontsize=5, color=colours.get(knob))
            front = pareto([(x_of(r), max(error_of(r), 1e-12)) for r in mine])
            ax.plot(*zip(*front, strict=True), color="black", lw=1.0, ls="--", label="Pareto front")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.set_xlabel(f"{label} (log)", fontsize=8)
            if column == 0:
                ax.set_ylabel("depth error, 95th percentile (log)" if has_depth
                              else "mean image error vs converged (log)", fontsize=8)
            ax.set_title(engine if row_axes == 0 else f"{engine}: the same, by cost", fontsize=9)
            ax.tick_params(labelsize=7)
        axes[0][column].legend(fontsize=6, loc="upper right")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    from ..files import atomic_path

    with atomic_path(path) as temporary:
        fig.savefig(temporary, format=path.suffix.lstrip(".") or "png")
    plt.close(fig)


def best_buys(rows: list[dict]) -> list[tuple[str, str, object, object, float, float]]:
    """Per engine, the knob that buys the most accuracy per unit of cost: (engine, knob, its
    cheapest value, its most accurate value, how many times less error, at how many times the
    evaluations per pixel), the knob whose log(error ratio) / log(cost ratio) is largest."""
    out = []
    for engine in ENGINES:
        best = None
        for knob in dict.fromkeys(r["knob"] for r in rows if r["engine"] == engine):
            line = [r for r in rows if r["engine"] == engine and r["knob"] == knob]
            cheap = min(line, key=lambda r: r["evaluations"])
            exact = min(line, key=error_of)
            gain = max(error_of(cheap), 1e-12) / max(error_of(exact), 1e-12)
            price = exact["evaluations"] / cheap["evaluations"]
            if gain <= 1.0 or price <= 1.0:
                continue
            worth = math.log(gain) / math.log(price)
            if best is None or worth > best[0]:
                best = (worth, (engine, knob, cheap["value"], exact["value"], gain, price))
        if best is not None:
            out.append(best[1])
    return out


def markdown(rows: list[dict], name: str) -> str:
    def f(v, fmt):
        return "" if v in (None, "") else format(v, fmt)

    lines = []
    for engine, knob, cheap, exact, gain, price in best_buys(rows):
        lines.append(f"On {name} with {engine}, `{knob}` buys the most accuracy per unit of cost: from {cheap} to "
                     f"{exact} its error falls {gain:,.0f}x for {price:.2f}x the evaluations per pixel.")
    if lines:
        lines.append("")
    lines += ["| knob | value | engine | time | evaluations / px | mean / max steps | depth mean / p95 / max | "
              "hits off | normal mean / p95 | image mean / max | over 1/255 |",
              "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(
            f"| {r['knob']} | {r['value']} | {r['engine']} | {r['seconds'] * 1000:.1f} ms | "
            f"{r['evaluations']:.1f} | {r['mean_steps']:.1f} / {r['max_steps']:.0f} | "
            f"{f(r.get('depth_mean'), '.1e')} / {f(r.get('depth_p95'), '.1e')} / {f(r.get('depth_max'), '.1e')} | "
            f"{f(r.get('hit_disagreement_pct'), '.2f')}% | "
            f"{f(r.get('normal_mean_deg'), '.3f')}° / {f(r.get('normal_p95_deg'), '.3f')}° | "
            f"{r['image_mean']:.1e} / {r['image_max']:.1e} | {r['image_over_pct']:.2f}% |")
    return "\n".join(lines)


def relaxation_summary(rows: list[dict]) -> list[tuple[str, float, float, float]]:
    """(engine, omega, mean steps relative to omega = 1, image error change) per relaxation row."""
    out = []
    for engine in ENGINES:
        relaxed = {r["value"]: r for r in rows if r["knob"] == "relaxation" and r["engine"] == engine}
        if 1.0 not in relaxed:
            continue
        base = relaxed[1.0]
        for omega, r in sorted(relaxed.items()):
            out.append((engine, omega, r["mean_steps"] / base["mean_steps"],
                        r["image_over_pct"] - base["image_over_pct"]))
    return out
