"""The grader's child process: the one place where a learner's code runs for ``--check``.

    python -m raymarch_core.course.child JOB

JOB is a JSON object: the lesson, the learner's file, the functions to grade, and two
file descriptors, one to write results to and one to read the grader's one command from.
The child loads the file, calls each function at every one of the grader's calls
(grading.collect) and writes what happened, a JSON object a line (wire.py).  The grader
judges those outcomes itself, against the reference, in its own process; then it tells
the child which functions to leave out of the picture, and the child draws the check
scene with the learner's functions.

Everything the learner's code prints is captured here, call by call: the first
``SHOWN`` lines of each call go to the grader, the rest are only counted.  The grader
(sandbox.py) holds the time limit, kills the child when it is reached, and reads
nothing but data from it.
"""

from __future__ import annotations

import io
import json
import os
import signal
import sys
import traceback
from pathlib import Path
from types import ModuleType

SHOWN = 20
"""Lines of a call's printed output that the grader shows."""
LINE = 300
"""Characters of a printed line that the grader shows."""


class Capture(io.TextIOBase):
    """sys.stdout and sys.stderr while the learner's code runs: lines, counted per call."""

    def __init__(self, send):
        self.send = send
        self.partial = ""
        self.count = 0

    def begin(self) -> None:
        self.flush_line()
        self.count = 0

    def writable(self) -> bool:
        return True

    def write(self, text) -> int:
        text = str(text)
        self.partial += text
        if len(self.partial) > 100 * LINE and "\n" not in self.partial:  # one endless line
            self.partial = self.partial[:LINE]
        while "\n" in self.partial:
            line, self.partial = self.partial.split("\n", 1)
            self.line(line)
        return len(text)

    def line(self, line: str) -> None:
        self.count += 1
        if self.count <= SHOWN:
            self.send({"out": line[:LINE]})

    def flush_line(self) -> None:
        if self.partial:
            self.line(self.partial)
            self.partial = ""

    def more(self) -> int:
        self.flush_line()
        return max(0, self.count - SHOWN)

    def close(self) -> None:  # a learner's sys.stdout.close() must not end the capture
        pass

    def flush(self) -> None:
        pass


def limit_memory() -> None:
    """RLIMIT_AS: room for Python, the project and the check scene, not for a runaway list."""
    try:
        import resource

        mib = int(os.environ.get("RAYMARCH_GRADER_MEMORY_MB", "1024"))
        resource.setrlimit(resource.RLIMIT_AS, (mib * 1024 * 1024, resource.RLIM_INFINITY))
    except (ImportError, ValueError, OSError):  # no resource module (Pyodide, Windows), or not allowed
        pass


def main(argv: list[str]) -> None:
    job = json.loads(argv[1])
    results = os.fdopen(job["results"], "wb", buffering=0)
    commands = os.fdopen(job["commands"], "rb", buffering=0)

    from . import wire

    def send(message: dict) -> None:
        data = memoryview(wire.dumps(message))
        while data:
            data = data[results.write(data):]

    for number in (signal.SIGINT, signal.SIGTERM, signal.SIGALRM):
        signal.signal(number, signal.SIG_DFL)
    from . import exercises, grading, lessons  # noqa: F401 - imported before the clock of loading starts

    limit_memory()
    capture = Capture(send)
    sys.stdout = sys.stderr = capture
    send({"ready": True})
    graded = grade_job(job, send, capture)
    if graded is None:
        return
    command = json.loads(commands.readline() or b"{}")
    if "draw" in command:
        send({"drawing": True})
        send(draw_job(job, graded, command, capture))


def grade_job(job: dict, send, capture: Capture) -> ModuleType | None:
    """Load the learner's file and call each function of ``job`` at every one of the grader's
    calls, saying each outcome through ``send``; the module, or None when it did not load.
    The child process runs this, and so does the page's worker (course/inpage.py)."""
    from . import wire
    from .exercises import EXERCISES
    from .grading import collect
    from .lessons import ExerciseError, load_exercise, project_functions

    lesson, path = int(job["lesson"]), Path(job["path"])
    try:
        module = load_exercise(path)
    except ExerciseError as err:
        send({"load_error": str(err)})
        return None
    except BaseException as err:
        send({"load_error": f"{path}: it does not load: {type(err).__name__}"})
        return None
    exercises = {ex.name: ex for ex in EXERCISES[lesson]}
    send({"loaded": [name for name in exercises if callable(getattr(module, name, None))],
          "more_output": capture.more()})
    for name in job["exercises"]:
        exercise = exercises[name]
        send({"begin": name})

        def watch(k: int) -> None:
            capture.begin()
            send({"call": k})

        try:
            with project_functions(module, exercise.uses):
                for outcome in collect(exercise, getattr(module, name), path, watch):
                    outcome.more_output = capture.more()
                    send({"outcome": wire.outcome_to_wire(outcome)})
        except BaseException as err:
            send({"escaped": f"{name} raised {type(err).__name__}, which the grader does not catch as an "
                             "error (a BaseException): raise an Exception, or return a value"})
    send({"graded": True})
    return module


def draw_job(job: dict, module: ModuleType, command: dict, capture: Capture) -> dict:
    """The grader's "draw" command carried out: the check picture with the learner's functions."""
    from .lessons import LESSONS

    return draw(LESSONS[int(job["lesson"]) - 1], module, Path(job["path"]), tuple(command["draw"]),
                frozenset(command["crashed"]), capture)


def draw(lesson, module, path: Path, size: tuple[int, int], crashed: frozenset[str], capture) -> dict:
    """The check scenes drawn with the learner's functions: the picture, or why there is none."""
    from . import wire
    from .grading import message
    from .guard import WrongReturn, learner_line
    from .lessons import check_picture, check_scenes
    from .mine import assemble

    scenes = check_scenes(lesson, size)
    made = {id(scene): assemble(module, scene, lesson.number, crashed) for scene in scenes}
    yours = list(dict.fromkeys(name for m in made.values() for name in m.yours))
    project = [name for name in dict.fromkeys(name for m in made.values() for name in m.project) if name not in yours]
    said = {"yours": yours, "project": project}
    capture.begin()
    try:
        frame = check_picture(scenes, size, lambda scene: made[id(scene)].parts)
    except NotImplementedError:
        return {**said, "not_drawn": "not until your functions are written"}
    except WrongReturn as err:
        return {**said, "not_drawn": str(err)}
    except SystemExit as err:
        return {**said, "not_drawn": f"your function called sys.exit({err.code!r}); the grader stopped it"}
    except BaseException as err:
        return {**said, "not_drawn": f"drawing with your functions raised {type(err).__name__}: {message(err)}"
                                     f"{learner_line(err, path)}"}
    return {**said, "picture": wire.frame_to_wire(frame), "more_output": capture.more()}


if __name__ == "__main__":
    try:
        main(sys.argv)
    except BaseException:  # a bug of the grader's own: its traceback goes to the grader's stray output
        traceback.print_exc(file=sys.__stderr__)
        os._exit(1)
    os._exit(0)  # a learner's thread that never ends must not keep the process alive
