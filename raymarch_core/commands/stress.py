"""``raymarch stress``: the stiff and extreme cases, on every engine."""

from __future__ import annotations

import argparse

from .common import FAILED, UsageError, chosen_engines, parse_size


def run_stress(args: argparse.Namespace) -> int:
    from ..extras import need

    need("images", command="raymarch stress")
    from ..checks.stress import CASE_NAMES, CASES

    unknown = [c for c in args.cases if c not in CASE_NAMES]
    if unknown:
        raise UsageError(f"--case {unknown[0]}: expected one of {', '.join(CASE_NAMES)}")
    engines = chosen_engines(args)
    size = parse_size(args.size)
    from ..checks.stress import STRESS_DIR, run_case, table
    from ..files import check_output_dir, check_output_file, write_text
    from ..image import write_frame

    scenes = [STRESS_DIR / f"{case.name}.toml" for case in CASES]  # the inputs, which no output may be
    out = check_output_dir(args.out, inputs=[STRESS_DIR])
    if args.markdown:
        check_output_file(args.markdown, option="--markdown", inputs=scenes)
    if "gl-single" in engines or "gl-double" in engines:
        from ..engines.gl import context

        context()  # no EGL: one message now, not one per case
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    print(f"{'case':<20} {'engine':<10} {'NaN/inf':>7} {'hits off':>9} {'max |dZ|':>9} {'no steps':>8} "
          f"{'time':>7}  check")
    for case in CASES:
        if args.cases and case.name not in args.cases:
            continue
        for engine in engines:
            row, run = run_case(case, engine, size, args.workers)
            rows.append(row)
            write_frame(run.frame, out / f"{case.name}-{engine}.png")
            hits = "n/a" if row.hit_disagreement is None else f"{100 * row.hit_disagreement:.2f}%"
            depth = "n/a" if row.max_depth_error is None else f"{row.max_depth_error:.1e}"
            print(f"{row.case:<20} {row.engine:<10} {row.bad:>7} {hits:>9} {depth:>9} "
                  f"{100 * row.out_of_steps:>7.1f}% {row.seconds:>6.2f}s  {'pass' if row.passed else 'FAIL'}: "
                  f"{row.detail}")
    text = table(rows)
    write_text(out / "table.md", text + "\n")
    if args.markdown:
        from ..engines.gl import renderer_name

        write_text(args.markdown, STABILITY_HEADER.format(size=args.size, gl=renderer_name()) + text + "\n")
    failed = [r for r in rows if not r.passed]
    print(f"{len(rows) - len(failed)} of {len(rows)} checks passed; images and table.md in {out}/")
    return FAILED if failed else 0


STABILITY_HEADER = """# Stability: stiff and extreme cases

Made by `raymarch stress --markdown docs/STABILITY.md` (images {size}, gl on {gl}).
Each case is a scene in `scenes/stress/` whose header says what it stresses and what
its check asserts; the checks are in `raymarch_core/checks/stress.py`, and the test suite
runs them all at 32x24. Columns: pixels with a NaN or an infinity (other than Z on a
miss), the share of pixels whose hit or miss differs from the analytic ray caster,
the largest |Z - t_true| on pixels both hit, the share of primary rays out of steps,
the render time, and the case's check. Every case has zero NaN/inf pixels on every
engine (a case with any fails its check).

Reading it: a large hit disagreement is the point of some cases. Floors that reach
the horizon (grazing_plane, scale_*, soft_k_*) have rays that run out of steps before
they converge (the "out of steps" column); the grazing_plane check predicts which:
marching toward a plane at grazing angle a from height h0 needs
ln(epsilon / h0) / ln(1 - sin a) steps. With max_steps = 1 nothing can hit, and with
epsilon = 0 a hit needs d < 0, which only rounding gives. The checks say what must
hold all the same.

"""
