"""``raymarch workbook``: the lessons as HTML, their pictures rendered afresh."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .common import FAILED, load, parse_overrides, parse_size
from .compare import compare_with_gl


def say(text: str) -> None:
    print(text, flush=True)


def build_workbook(out: Path, size: str, echo=say) -> tuple[list[Path], list[Path]]:
    """The workbook in ``out``, each scene's pictures rendered by both engines at ``size``:
    (the pages, the scenes over the parity tolerance).  The command's work, for a script too."""
    from ..course.workbook import build

    failed: list[Path] = []

    def pictures(path: Path, folder: Path) -> bool:
        scene = load(str(path), parse_overrides([], size))
        passed = compare_with_gl(scene, str(path), folder, echo=lambda text: None)
        echo(f"  {path.parent.name}/{path.stem}: {'rendered' if passed else 'OVER THE TOLERANCE'}")
        return passed

    return build(out, size, pictures, echo=echo, failed=failed), failed


def run_workbook(args: argparse.Namespace) -> int:
    from ..engines.gl import context
    from ..extras import need
    from ..files import check_output_dir

    need("workbook", "images", "gl", command="raymarch workbook")
    parse_size(args.size)
    from ..course.lessons import LESSONS
    from ..paths import LESSONS as LESSON_DIR
    from ..paths import SCENES

    # the lessons and scenes are what the build reads: no output folder may be one of them
    out = check_output_dir(args.out, inputs=[LESSON_DIR, SCENES, *(lesson.path for lesson in LESSONS)])
    context()  # no EGL: one message, before any page
    started = time.monotonic()
    pages, failed = build_workbook(out, args.size)
    print(f"workbook: {pages[0]} and {len(pages) - 1} lesson pages in {time.monotonic() - started:.1f} s")
    if getattr(args, "serve", False):
        serve(out, args.port)
    return FAILED if failed else 0


def serve(folder: Path, port: int) -> None:
    """DIR on http://127.0.0.1:PORT/ until Ctrl+C, with the types Pyodide's files need."""
    server = make_server(folder, port)
    print(f"serving {folder} at http://127.0.0.1:{server.server_address[1]}/ (Ctrl+C stops)", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


def make_server(folder: Path, port: int):
    import functools
    import http.server

    types = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".mjs": "text/javascript",
             ".js": "text/javascript", ".wasm": "application/wasm", ".zip": "application/zip"}

    class Handler(http.server.SimpleHTTPRequestHandler):
        def __init__(self, *args, **kwargs):
            self.extensions_map = types
            super().__init__(*args, **kwargs)

        def log_message(self, format, *args):
            pass

    return http.server.ThreadingHTTPServer(("127.0.0.1", port), functools.partial(Handler, directory=str(folder)))
