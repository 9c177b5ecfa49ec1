"""`raymarch lesson N --check` inside a web page: the same grader, the same verdict text, run
by Pyodide in the page's Web Worker (course/web/worker.js).

The command runs the learner's code in a child process (child.py) and judges what it says
(sandbox.py).  Here the "child" is ``InProcess``: the same ``child.grade_job`` and
``child.draw_job``, run in this interpreter, each message passed through the same JSON
(wire.py) to the same ``sandbox.check``.  What the page cannot have is a second process:
the learner's code shares the grader's interpreter, so a learner can forge a pass in their
own browser (it grades, it does not guard an exam).  What must hold is that no answer hangs
the tab: the page's main thread stops the worker at the time limit and starts a fresh one,
which replays what the stopped one had said (``replay``) and grades the rest, as the
command does with a fresh child.

Standard library only, as Pyodide's core has it: the picture's pixels are compared and
encoded here, not by numpy.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile
from collections import deque
from collections.abc import Callable
from pathlib import Path

from ..render import Frame
from . import wire
from .child import Capture, draw_job, grade_job
from .lessons import LESSONS, ExerciseError, check_picture, check_scenes
from .sandbox import Ended, Expired, Report, exit_words
from .sandbox import check as sandboxed
from .verdicts import all_passed, picture_lines, report_lines, summary_line

FAILED, BAD_FILE = 1, 2
"""The command's exit statuses: a wrong answer, a file that cannot load."""
NAME = "exercise.py"
"""The file the page's text is graded as (the verdict names it so)."""


class InProcess:
    """sandbox.Child's interface, with the learner's code run in this interpreter."""

    def __init__(self, job: dict, replay: list[dict] | None = None,
                 said: Callable[[dict], None] | None = None) -> None:
        self.job, self.said, self.module = job, said, None
        self.messages: deque[dict] = deque()
        self.stray: list[str] = []
        self.stray_more = 0
        self.expired = replay is not None
        self.died = ""
        if replay is not None:  # what a worker said before the page stopped it, or before it died
            if replay and "died" in replay[-1]:  # the worker's Python ended: exercise.js adds how
                self.died, replay = str(replay[-1]["died"]), replay[:-1]
                self.expired = False
            self.messages.extend(replay)
            return
        self.capture = Capture(self.send)
        self.send({"ready": True})
        with self.captured():
            self.module = grade_job(job, self.send, self.capture)

    def send(self, message: dict) -> None:
        message = wire.loads(wire.dumps(message))  # the same data as crosses the command's pipe
        self.messages.append(message)
        if self.said is not None:
            self.said(message)

    @contextlib.contextmanager
    def captured(self):
        """The learner's prints to the capture, and the working folder restored after."""
        saved, folder = (sys.stdout, sys.stderr), os.getcwd()
        sys.stdout = sys.stderr = self.capture
        try:
            yield
        finally:
            sys.stdout, sys.stderr = saved
            os.chdir(folder)

    def next(self, deadline: float) -> dict:
        if self.messages:
            return self.messages.popleft()
        raise Expired if self.expired else Ended

    def tell(self, command: dict) -> None:
        if "draw" in command and self.module is not None:
            self.send({"drawing": True})
            with self.captured():
                self.send(draw_job(self.job, self.module, command, self.capture))

    def how_it_ended(self) -> str:
        return died_words(self.died) if self.died else "it stopped answering"

    def kill(self) -> None:
        pass

    def close(self) -> None:
        pass


def died_words(error: str) -> str:
    """How the worker's Python ended, from the JavaScript error it left, in the command's
    words where the page can know them (os._exit ends Pyodide's runtime with its status)."""
    exited = re.search(r"Program terminated with exit\((-?\d+)\)", error)
    if exited:
        return exit_words(int(exited.group(1)))
    line = error.splitlines()[0] if error else "no message"
    return f"a WebAssembly crash, \"{line}\", inside Python or a C library"


_references: dict[tuple[int, int, int], Frame] = {}


def reference_frame(lesson, size: tuple[int, int]) -> Frame:
    """The reference's check picture, kept for the worker's life."""
    key = (lesson.number, *size)
    if key not in _references:
        _references[key] = check_picture(check_scenes(lesson, size), size)
    return _references[key]


def check(number: int, text: str, size: tuple[int, int] = (160, 120), replay: list[dict] | None = None,
          said: Callable[[dict], None] | None = None, folder: str | None = None) -> dict:
    """Grade ``text`` as lesson ``number``'s exercise file: {"text": the command's output,
    "status": its exit status, "pictures": {tile: RGBA bytes}, "size": [w, h]}.  ``said`` is
    told every message the grading says, so that the page can replay them into a fresh
    worker (``replay``) if it must stop this one."""
    first = [replay]

    def start(job: dict):
        replayed, first[0] = first[0], None
        return InProcess(job, replayed, said)

    return check_with(number, text, size, start, folder)


def check_with(number: int, text: str, size: tuple[int, int], start, folder: str | None = None) -> dict:
    lesson = LESSONS[number - 1]
    home = Path(folder or tempfile.mkdtemp(prefix="raymarch-page-"))
    home.mkdir(parents=True, exist_ok=True)
    path = home / NAME
    path.write_text(text, encoding="utf-8")
    try:
        report = sandboxed(lesson, path, size, start)
    except ExerciseError as err:
        return {"text": f"raymarch: error: {err}", "status": BAD_FILE, "pictures": {}, "size": list(size)}
    return verdict(lesson, report, size, str(path))


def verdict(lesson, report: Report, size: tuple[int, int], where: str) -> dict:
    reference = reference_frame(lesson, size)
    yours, why = report.picture, report.why
    over = differing(reference, yours) if yours is not None else -1
    crashed = [v.exercise.name for v in report.verdicts if v.crashed]
    picture_ok = yours is not None and over == 0 and not crashed
    lines = report_lines(lesson, where, report)
    lines += picture_lines(report, size, over, why, crashed, "the check picture below")
    lines.append(summary_line(report, picture_ok))
    pictures = {"reference": rgba(reference)}
    if yours is not None:
        max_steps = check_scenes(lesson, size)[0].render.max_steps
        pictures.update(yours=rgba(yours), difference=difference(reference, yours), steps=steps(yours, max_steps))
    return {"text": "\n".join(lines), "status": 0 if all_passed(report, picture_ok) else FAILED,
            "pictures": pictures, "size": list(size),
            "functions": {v.exercise.name: v.passed for v in report.verdicts}}


def encode(c: float) -> int:
    """Linear [0, 1] -> 8-bit sRGB, as image.srgb_encode (clamped, rounded half to even)."""
    c = 0.0 if c < 0.0 else 1.0 if c > 1.0 else c
    return round((12.92 * c if c <= 0.0031308 else 1.055 * c ** (1.0 / 2.4) - 0.055) * 255.0)


def differing(reference: Frame, yours: Frame) -> int:
    """The pixels that differ by more than 1/255 in some channel, or where one hits and the
    other misses: panel.differing's rule, counted."""
    a, b, n = reference.data, yours.data, 6
    count = 0
    for k in range(0, len(a), n):
        if (a[k + 3] > 0.5) != (b[k + 3] > 0.5) or any(abs(encode(a[k + c]) - encode(b[k + c])) > 1
                                                        for c in range(3)):
            count += 1
    return count


def difference(reference: Frame, yours: Frame) -> bytes:
    """The difference tile: black where equal to 1/255, red to yellow by how far, magenta
    where one hits and the other misses (the command's panel, in its colours' spirit)."""
    a, b = reference.data, yours.data
    out = bytearray()
    for k in range(0, len(a), 6):
        if (a[k + 3] > 0.5) != (b[k + 3] > 0.5):
            out += b"\xff\x00\xff\xff"
            continue
        gap = max(abs(encode(a[k + c]) - encode(b[k + c])) for c in range(3))
        out += b"\x00\x00\x00\xff" if gap <= 1 else bytes((255, min(255, 8 * gap), 0, 255))
    return bytes(out)


def steps(frame: Frame, max_steps: int) -> bytes:
    """The steps tile: the march's steps at each pixel, grey from 0 to max_steps."""
    data = frame.data
    out = bytearray()
    for k in range(0, len(data), 6):
        v = encode(min(1.0, max(0.0, data[k + 5] / max_steps)))
        out += bytes((v, v, v, 255))
    return bytes(out)


def rgba(frame: Frame) -> bytes:
    """The frame as 8-bit sRGB RGBA rows, top first, for a canvas's ImageData."""
    data = frame.data
    out = bytearray()
    for k in range(0, len(data), 6):
        out += bytes((encode(data[k]), encode(data[k + 1]), encode(data[k + 2]), 255))
    return bytes(out)


def page_check(number: int, text: str, width: int, height: int, replay: str = "", seconds: float = 10.0) -> str:
    """The worker's entry (web/worker.js): check() with JSON in and out, each message the
    grading says posted to the page as it is said ({"said": message, "child": k}, k
    counting the children of this check, the replayed ones first)."""
    import base64
    import json

    import js  # Pyodide's bridge to the worker's global scope

    os.environ["RAYMARCH_GRADER_SECONDS"] = f"{seconds:g}"  # the page's limit, in the verdict's words

    streams = json.loads(replay) if replay else []
    children = [-1]

    def start_said(message: dict) -> None:
        js.postMessage(json.dumps({"said": message, "child": children[0]}))

    first = list(streams)

    def start(job: dict):
        children[0] += 1
        return InProcess(job, first.pop(0) if first else None, start_said)

    result = check_with(number, text, (width, height), start)
    result["pictures"] = {k: base64.b64encode(v).decode() for k, v in result["pictures"].items()}
    return json.dumps(result)


def page_marcher(texts: str) -> str:
    """The worker's "Download all": {"text": mymarcher.py} from a JSON object of each
    lesson's saved text, or {"error": the one line}."""
    import json

    from .mine import assembled

    try:
        return json.dumps({"text": assembled({int(k): str(v) for k, v in json.loads(texts).items()})})
    except ExerciseError as err:
        return json.dumps({"error": str(err)})


def main(argv: list[str] | None = None) -> int:
    """python -m raymarch_core.course.inpage N FILE: the page's check, from a terminal (for
    comparing it with the command's)."""
    args = sys.argv[1:] if argv is None else argv
    result = check(int(args[0]), Path(args[1]).read_text(encoding="utf-8"))
    print(result["text"])
    return int(result["status"])


if __name__ == "__main__":
    raise SystemExit(main())
