"""The live workbook against the reference in a real browser: docs/PARITY.md's browser rows.

    python benchmarks/browser_parity.py [--size WxH] [--lessons 1-5|6|all] [--markdown FILE] [--screenshots DIR]

Builds the workbook, loads each lesson page in headless Chromium (WebGL2 on SwiftShader),
reads back every canvas at the scene's own view, and compares it with the reference under
the float32 rule of docs/PARITY.md, beside the gl engine (Mesa llvmpipe) on the same scene
and size.  With --screenshots, also writes pictures of three pages (the README shows them).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import add_lessons_option, lesson_numbers, machine  # noqa: E402

from raymarch_core.checks.browser import Browser, read_canvas  # noqa: E402
from raymarch_core.checks.compare import compare_frames  # noqa: E402
from raymarch_core.commands.workbook import build_workbook  # noqa: E402
from raymarch_core.course.lessons import LESSONS  # noqa: E402
from raymarch_core.engines import gl  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.render import render  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def row(name: str, size: str, engine: str, c) -> str:
    return (f"| {name} | {size} | {engine} | " + ", ".join(f"{v:.1e}" for v in c.channel_max)
            + f" | {100 * c.fraction_over:.3f} | {c.hit_disagreements} | {c.disagree_in_band} / "
            f"{c.disagree_outside_band} | {c.max_outside_band:.1e} | {'pass' if c.passed else 'FAIL'} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="320x240")
    parser.add_argument("--markdown", help="also write the table to this Markdown file")
    parser.add_argument("--screenshots", help="write three pages' screenshots into this folder")
    add_lessons_option(parser)
    args = parser.parse_args()
    width, height = parse_size(args.size)
    out = Path(tempfile.mkdtemp(prefix="workbook-"))
    build_workbook(out, args.size)
    lines = []
    with Browser() as browser:
        renderer = browser.evaluate("(() => { const g = document.createElement('canvas').getContext('webgl2'); "
                                    "const i = g.getExtension('WEBGL_debug_renderer_info'); "
                                    "return i ? g.getParameter(i.UNMASKED_RENDERER_WEBGL) "
                                    ": g.getParameter(g.RENDERER); })()")
        version = browser.call("Browser.getVersion")["product"]
        lines += [f"Machine: {machine()}; browser: {version}, WebGL2 on {renderer}; "
                  f"gl engine: {gl.renderer_name()}.", "",
                  "| scene | size | engine | max \\|diff\\| (R, G, B) | % over 1/255 | hit/miss | "
                  "disagreeing in band / outside | max outside band | result |",
                  "|---|---|---|---|---:|---:|---:|---:|---|"]
        print(lines[0])
        for lesson in (lesson for lesson in LESSONS if lesson.number in lesson_numbers(args.lessons)):
            browser.goto((out / lesson.folder / "index.html").as_uri())
            errors = browser.evaluate("raymarch.errors")
            if errors:
                raise SystemExit(f"{lesson.folder}: {errors}")
            for path in lesson.scenes:
                scene = load_scene(path).with_render(width=width, height=height)
                reference = render(scene)
                steps = scene.render.shading == "steps"
                started = time.monotonic()
                live, _ = compare_frames(reference, read_canvas(browser, path.stem), "single", steps)
                seconds = time.monotonic() - started
                fast, _ = compare_frames(reference, gl.render_gl(scene), "single", steps)
                name = f"{path.parent.name}/{path.stem}"
                for text in (row(name, args.size, f"browser ({seconds:.1f} s)", live),
                             row(name, args.size, "gl", fast)):
                    print(text)
                    lines.append(text)
        if args.screenshots:
            folder = Path(args.screenshots)
            folder.mkdir(parents=True, exist_ok=True)
            for lesson, scene in ((LESSONS[2], "soft_shadows"), (LESSONS[4], "smooth_blend"),
                                  (LESSONS[5], "workshop")):
                browser.goto((out / lesson.folder / "index.html").as_uri())
                browser.evaluate(f"document.getElementById('live-{scene}').scrollIntoView()")
                print(browser.screenshot(folder / f"workbook-{lesson.folder}.png", f"#live-{scene}"))
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
