"""docs/ACCURACY.md: error against run time on the lesson scenes, and what relaxation saves.

    python benchmarks/accuracy.py [--size WxH]   (default 320x240)

Runs ``raymarch study`` on one scene of each lesson (every knob, every engine),
puts the plots in docs/images/accuracy/ and the CSVs in docs/accuracy/, measures
over-relaxation on every lesson scene, and writes docs/ACCURACY.md.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine, scenes_of  # noqa: E402

from raymarch_core.checks.compare import compare_frames  # noqa: E402
from raymarch_core.checks.stress import ENGINES  # noqa: E402
from raymarch_core.checks.study import DEFAULT_KNOBS, markdown, plot, relaxation_summary, sweep, write_csv  # noqa: E402
from raymarch_core.engines import gl  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.render import render  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402

STUDIED = ["lesson1/sphere_mask", "lesson2/primitives", "lesson3/shadows", "lesson4/mirrors",
           "lesson5/sphere_difference_cube"]
OMEGAS = [1.2, 1.4, 1.6, 1.8]


def relaxation_table(size: tuple[int, int]) -> list[str]:
    """For every lesson scene: mean steps at each omega against plain stepping, and
    whether the image stays the same (compare.py's parity rule against omega = 1)."""
    lines = ["| scene | " + " | ".join(f"omega {w}" for w in OMEGAS) + " | best with the same image |",
             "|---|" + "---:|" * (len(OMEGAS) + 1)]
    saved = []
    for path in scenes_of("1-5"):
        scene = load_scene(path).with_render(width=size[0], height=size[1])
        plain = render(scene)
        base = statistics.mean(plain.channel("steps"))
        cells, best = [], (0.0, None)
        for omega in OMEGAS:
            relaxed = render(scene.with_render(relaxation=omega))
            change = statistics.mean(relaxed.channel("steps")) / base - 1.0
            same = compare_frames(plain, relaxed)[0].passed
            cells.append(f"{100 * change:+.0f}%{'' if same else ' (image differs)'}")
            if same and change < best[0]:
                best = (change, omega)
        saved.append(-best[0])
        lines.append(f"| {path.parent.name}/{path.stem} | " + " | ".join(cells) + " | "
                     + (f"{100 * -best[0]:.0f}% fewer at omega {best[1]}" if best[1] else "none") + " |")
    lines.append("")
    lines.append(f"Mean over the lesson scenes of the best saving at an unchanged image: "
                 f"**{100 * statistics.mean(saved):.0f}% fewer steps** (the goal was 25%).")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="320x240")
    args = parser.parse_args()
    size = parse_size(args.size)
    images, data = ROOT / "docs" / "images" / "accuracy", ROOT / "docs" / "accuracy"
    images.mkdir(parents=True, exist_ok=True)
    data.mkdir(parents=True, exist_ok=True)
    doc = [HEADER.format(machine=machine(), gl=gl.renderer_name(), size=args.size,
                         knobs="\n".join(f"* `{k}`: {', '.join(map(str, v))}" for k, v in DEFAULT_KNOBS.items()))]
    doc += ["## Over-relaxation", "", RELAXATION, "", *relaxation_table(size), ""]
    doc += ["## The enhanced step", "", ENHANCED, "", *enhanced_table(size), ""]
    for name in STUDIED:
        scene = load_scene(ROOT / "scenes" / f"{name}.toml")
        stem = name.replace("/", "-")
        print(f"studying {name} ...", flush=True)
        rows = write_csv(sweep(scene, dict(DEFAULT_KNOBS), list(ENGINES), 3, None, size), data / f"{stem}.csv")
        plot(rows, images / f"{stem}.png", f"{name}: error against run time ({args.size})")
        doc += [f"## {name}", "", f"![error against run time, {name}](images/accuracy/{stem}.png)", "",
                f"The rows: [docs/accuracy/{stem}.csv](accuracy/{stem}.csv).", ""]
        doc.append(markdown(rows, name))
        summary = relaxation_summary(rows)
        doc += ["", "| engine | relaxation | mean steps vs plain | change in % over 1/255 vs converged |",
                "|---|---:|---:|---:|"]
        doc += [f"| {e} | {w:g} | {100 * (ratio - 1):+.1f}% | {dp:+.2f} |" for e, w, ratio, dp in summary]
        doc.append("")
    (ROOT / "docs" / "ACCURACY.md").write_text("\n".join(doc) + "\n")
    print("wrote docs/ACCURACY.md")


HEADER = """# Accuracy: error against run time

Made by `python benchmarks/accuracy.py` (images {size}; machine: {machine}; gl on {gl}).
It runs `raymarch study` (see `raymarch_core/checks/study.py`) on one scene of each lesson:
each knob is varied alone from the scene's own settings, and every setting is rendered
by the reference (float64), gl float32 and gl float64. The knobs and their values:

{knobs}

The errors are against the analytic ray caster (`raymarch_core/checks/analytic.py`, which
shares no distance function with the marcher): depth |Z - t_true| on pixels both hit
(mean, 95th percentile, max), hit/miss disagreement, and the normal's angle error
(from a render with shading "normals"); and against a converged render (the
reference with epsilon 1e-7, 4096 steps, normal_epsilon 1e-6). Times are the median
of 3 renders for gl (1 for the reference), read-back included.

How to read the plots: one column per engine. Above, each knob is a line through its
values (each annotated) in error against run time; below, the same against the cost in
primitive evaluations per pixel (raymarch_core/checks/cost.py), which does not depend on
the machine. The dashed line is the Pareto front, the settings no other beats in both.
The y axis is the depth error's 95th percentile. Depth errors are measured only where
both hit, so a very small max_steps looks accurate there while its misses show in the
hit column. At 320x240 the per-pixel work, not gl's fixed cost of about a millisecond,
sets gl's time. Each scene's table starts with the knob that buys the most accuracy per
unit of cost.

What the runs showed on lesson3/shadows at 320x240 (the figures of its table below;
the other scenes agree in kind):

* `epsilon` sets the depth error in proportion: its 95th percentile is about 12 to
  17 times epsilon (the 1/cos of grazing incidence on the floor), from 1.7e-1 at
  epsilon = 1e-2 to 1e-5 at 1e-6; and each decade of epsilon costs about 6 more
  steps per pixel (27 to 52 over the sweep), 81 to 142 evaluations per pixel: the
  best buy of every engine, about 16,000 times less error for 1.74 times the cost.
* float32 follows float64 in depth error all the way to epsilon = 1e-6 here (t is
  about 5); the normal is where float32 shows: as normal_epsilon shrinks, cancellation
  in f(p + h) - f(p - h) grows its angle error from 0.008 degrees at 1e-4 to 0.03 at
  1e-5 and 0.28 at 1e-6, while float64 stays at 0.007 degrees throughout.
* `max_steps` caps the grazing rays: at 16 steps 57% of the pixels disagree with the
  analytic hit, at 256 steps 2% (the far floor, where rays still run out).
* At this size the gl engines render each setting about 67 times faster than the
  reference (the median over the settings), at the same errors and the same
  evaluations per pixel.
"""

def enhanced_table(size: tuple[int, int]) -> list[str]:
    """For every lesson scene: mean steps and evaluations per pixel, plain, over-relaxed
    (omega 1.6) and with the enhanced step, and whether the image stays the same."""
    from raymarch_core.checks.cost import reference_costs

    lines = ["| scene | plain: steps / evaluations | relaxed 1.6 | enhanced | image (parity rule against plain) |",
             "|---|---:|---:|---:|---|"]
    totals = {"plain": [], "relaxed": [], "enhanced": []}
    for path in scenes_of("1-5"):
        scene = load_scene(path).with_render(width=size[0], height=size[1])
        settings = {"plain": scene, "relaxed": scene.with_render(relaxation=1.6),
                    "enhanced": scene.with_render(enhanced_step=True)}
        frames = {k: render(v) for k, v in settings.items()}
        cells = []
        for key, setting in settings.items():
            evaluations = float(reference_costs(setting).sum(axis=2).mean())
            totals[key].append(evaluations)
            cells.append(f"{statistics.mean(frames[key].channel('steps')):.1f} / {evaluations:.1f}")
        steps_shading = scene.render.shading == "steps"
        same = [k for k in ("relaxed", "enhanced")
                if compare_frames(frames["plain"], frames[k], "single", steps_shading)[0].passed]
        lines.append(f"| {path.parent.name}/{path.stem} | " + " | ".join(cells) + " | "
                     + ("the same for both" if len(same) == 2 else (f"the same with {same[0]} only" if same
                                                                   else "differs for both")) + " |")
    means = {k: statistics.mean(v) for k, v in totals.items()}
    lines.append(f"| mean evaluations | {means['plain']:.1f} | {means['relaxed']:.1f} "
                 f"({100 * (means['relaxed'] / means['plain'] - 1):+.0f}%) | {means['enhanced']:.1f} "
                 f"({100 * (means['enhanced'] / means['plain'] - 1):+.0f}%) | |")
    return lines


ENHANCED = """`render.enhanced_step = true` (`march.march_enhanced`, after Bálint & Valasek 2018,
"Accelerating Sphere Tracing") models the surface ahead as the plane the last two samples
suggest and takes the longest step whose next unbounding sphere would still overlap
this one, 0.9 * 2 d / (1 + slope), never less than d; a step whose spheres do not overlap
is taken back, as with relaxation. The gl engine runs the same loop (the parity suite
checks it). The table: mean steps and primitive evaluations per pixel, with culling, per
lesson scene, plain, over-relaxed and enhanced; "differs" means the picture is no longer
the same as the plain march's under the parity rule of docs/PARITY.md (most often a
few silhouette and shadow-edge pixels where the march now stops a hair elsewhere)."""


RELAXATION = """Over-relaxed sphere tracing (`render.relaxation` = omega, Keinert et al. 2014)
steps omega * d while successive unbounding spheres overlap and falls back to a
plain step (and omega = 1) when they do not. The table gives the change in mean
steps per pixel against omega = 1 on every lesson scene (reference, the same in gl),
and marks the settings whose image is no longer the same under the parity rule of
docs/PARITY.md."""


if __name__ == "__main__":
    main()
