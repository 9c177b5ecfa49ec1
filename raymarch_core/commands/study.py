"""``raymarch study``: error against run time, sweeping the accuracy knobs."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import UsageError, chosen_engines, load, parse_size


def run_study(args: argparse.Namespace) -> int:
    from ..extras import need

    need("images", "study", command="raymarch study")
    from ..checks.study import DEFAULT_KNOBS, StudyError, parse_knob

    try:
        knobs = dict(parse_knob(k) for k in args.knobs) if args.knobs else dict(DEFAULT_KNOBS)
    except StudyError as err:
        raise UsageError(str(err)) from None
    engines = chosen_engines(args)
    if args.repeats < 1:
        raise UsageError(f"--repeats {args.repeats}: expected at least 1")
    size = parse_size(args.size)
    scene = load(args.scene)
    from ..files import check_output_dir, write_text

    out = check_output_dir(args.out, (args.scene,))
    if any(engine.startswith("gl") for engine in engines):
        from ..engines.gl import context

        context()  # no EGL: one message now, not one per setting
    from ..checks.study import markdown, plot, relaxation_summary, sweep, write_csv

    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "study.csv"

    def show(row: dict) -> None:
        depth = row.get("depth_p95")
        print(f"{row['knob']:<17} {row['value']!s:<8} {row['engine']:<10} {row['seconds'] * 1000:8.1f} ms  "
              f"steps {row['mean_steps']:6.1f}  depth p95 {'' if depth is None else f'{depth:.1e}':>8}  "
              f"image {row['image_mean']:.1e}", flush=True)

    rows = write_csv(sweep(scene, knobs, engines, args.repeats, args.workers, size), csv_path, show)
    name = Path(args.scene).stem
    plot(rows, out / "study.png", f"{name}: error against run time")
    text = markdown(rows, name)
    summary = relaxation_summary(rows)
    if summary:
        text += "\n\n| engine | relaxation | mean steps vs plain | change in % over 1/255 vs converged |\n"
        text += "|---|---:|---:|---:|\n" + "\n".join(
            f"| {e} | {w:g} | {100 * (ratio - 1):+.1f}% | {dp:+.2f} |" for e, w, ratio, dp in summary)
    write_text(out / "study.md", text + "\n")
    print(f"{len(rows)} settings measured: {csv_path}, {out / 'study.png'}, {out / 'study.md'}")
    return 0
