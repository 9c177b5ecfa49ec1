"""``--check`` with the learner's code in a child process (child.py), one per check.

Nothing the learner's code does can hang the grader, crash it or forge a verdict line:
the child runs it under a memory limit, in a folder of its own, with its output captured,
and the grader here

* holds the time limit on the wall clock and kills the child when it is reached (a bare
  ``except:`` or a changed signal handler in the child cannot stop that);
* reads only JSON data from it (wire.py), and judges every outcome against the reference
  itself (grading.judge), so a patched grader module in the child changes nothing here;
* when the child dies or is killed while grading one function, says so on that
  function's line and starts a fresh child for the functions after it.

``check`` gives a ``Report``: the verdicts, what the file printed, and the learner's
picture of the check scene (or why there is none).  The time limit is
``guard.grader_seconds()`` for loading the file and for each function, and four times
that for the picture.
"""

from __future__ import annotations

import contextlib
import json
import os
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..render import Frame
from . import wire
from .child import SHOWN
from .exercises import EXERCISES
from .grading import Outcome, Verdict, judge, too_long
from .guard import grader_seconds
from .lessons import ExerciseError, with_dependency_notes

START_SECONDS = 30.0
"""For the child to start Python and import the grader, before the file's own limit starts."""
STRAY = 20
"""Lines shown of what the child wrote past the capture (to its file descriptors 1 and 2)."""


@dataclass
class Report:
    verdicts: list[Verdict]
    loading_output: list[str] = field(default_factory=list)
    loading_more: int = 0
    stray: list[str] = field(default_factory=list)
    """What the learner's code wrote straight to the file descriptors 1 and 2."""
    stray_more: int = 0
    picture: Frame | None = None
    why: str = ""
    """Why there is no picture."""
    yours: list[str] = field(default_factory=list)
    project: list[str] = field(default_factory=list)
    picture_output: list[str] = field(default_factory=list)
    picture_more: int = 0
    seconds: float = 0.0


def exit_words(code: int) -> str:
    """How a grader's process that exited of itself ended, in the learner's terms."""
    return f"exit status {code}: os._exit, or a closed file the grader writes to"


class Expired(Exception):  # noqa: N818
    """The child's time for what it was doing ran out."""


class Ended(Exception):  # noqa: N818
    """The child's results ended before it said it was done."""


class Child:
    """One child process and its two channels: results (JSON lines) and stray output."""

    def __init__(self, job: dict):
        self.folder = tempfile.mkdtemp(prefix="raymarch-check-")
        results_r, results_w = os.pipe()
        commands_r, self.commands = os.pipe()
        stray_r, stray_w = os.pipe()
        job = {**job, "results": results_w, "commands": commands_r}
        from ..paths import CHECKOUT  # the folder that holds raymarch_core: the checkout or site-packages

        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(CHECKOUT),
                                                                         os.environ.get("PYTHONPATH")])))
        self.process = subprocess.Popen(
            [sys.executable, "-m", "raymarch_core.course.child", json.dumps(job)], stdin=subprocess.DEVNULL,
            stdout=stray_w, stderr=stray_w, cwd=self.folder, env=env, pass_fds=(results_w, commands_r),
            start_new_session=True)
        for fd in (results_w, commands_r, stray_w):
            os.close(fd)
        self.selector = selectors.DefaultSelector()
        self.selector.register(results_r, selectors.EVENT_READ, "results")
        self.selector.register(stray_r, selectors.EVENT_READ, "stray")
        self.buffers = {"results": b"", "stray": b""}
        self.open = {"results": results_r, "stray": stray_r}
        self.stray: list[str] = []
        self.stray_more = 0

    def next(self, deadline: float) -> dict:
        """The next message; Expired at the deadline, Ended when the results close."""
        while True:
            buffer = self.buffers["results"]
            if b"\n" in buffer:
                line, self.buffers["results"] = buffer.split(b"\n", 1)
                try:
                    return wire.loads(line)
                except ValueError:
                    continue  # not the child's: something the learner's code wrote into the channel
            if "results" not in self.open:
                raise Ended
            left = deadline - time.monotonic()
            if left <= 0:
                raise Expired
            for key, _ in self.selector.select(left):
                self._read(key.data)

    def _read(self, name: str) -> None:
        fd = self.open[name]
        data = os.read(fd, 1 << 16)
        if not data:
            self.selector.unregister(fd)
            os.close(fd)
            del self.open[name]
            if name == "stray":
                self._stray_lines(final=True)
            return
        if name == "results":
            if len(self.buffers[name]) > 64 << 20:  # no message is that long: a flood into the channel
                self.buffers[name] = b""
            self.buffers[name] += data
        else:
            self.buffers[name] += data
            self._stray_lines()

    def _stray_lines(self, final: bool = False) -> None:
        *lines, rest = self.buffers["stray"].split(b"\n")
        if final and rest:
            lines.append(rest)
            rest = b""
        self.buffers["stray"] = rest[-4096:]
        for line in lines:
            if len(self.stray) < STRAY:
                self.stray.append(line.decode(errors="replace")[:300])
            else:
                self.stray_more += 1

    def tell(self, command: dict) -> None:
        with contextlib.suppress(OSError):  # the child is gone; its results say so
            os.write(self.commands, (json.dumps(command) + "\n").encode())

    def how_it_ended(self) -> str:
        """In the learner's terms: how the process ended."""
        try:
            code = self.process.wait(timeout=2.0)
        except subprocess.TimeoutExpired:
            self.kill()
            return "it stopped answering"
        if code < 0:
            try:
                name = signal.Signals(-code).name
            except ValueError:
                name = f"signal {-code}"
            return f"it was killed by {name}" + (" (a crash inside Python or a C library)" if name == "SIGSEGV"
                                                 else "")
        return exit_words(code)

    def kill(self) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait()

    def close(self) -> None:
        if self.process.poll() is None:
            self.kill()
        for fd in [*list(self.open.values()), self.commands]:
            with contextlib.suppress(OSError):
                os.close(fd)
        self.open.clear()
        self.selector.close()
        shutil.rmtree(self.folder, ignore_errors=True)


def check(lesson, path: Path, size: tuple[int, int] | None, start=None) -> Report:
    """Grade the learner's file for this lesson in child processes; draw the check scene
    at ``size`` (None: no picture).  A file that cannot load raises ExerciseError.
    ``start(job)`` makes each child (default: a ``Child`` process; the page's worker gives
    one that runs the learner's code in its own interpreter, course/inpage.py)."""
    start = start or Child
    started = time.monotonic()
    exercises = EXERCISES[lesson.number]
    names = [ex.name for ex in exercises]
    outcomes: dict[str, list[Outcome]] = {name: [] for name in names}
    ended: dict[str, str] = {}
    report = Report([])
    remaining = list(names)
    path = path.resolve()
    drawn = size is None
    stray: list[str] = []
    stray_more = 0
    for _ in range(len(names) + 2):  # a fresh child after each one that died or was stopped
        child = start({"lesson": lesson.number, "path": str(path), "exercises": remaining})
        try:
            remaining, drawn = _talk(child, lesson, path, size, remaining, outcomes, ended, report, exercises)
        finally:
            child.close()
            stray += child.stray
            stray_more += child.stray_more
        if not remaining and drawn:
            break
    else:
        report.why = report.why or "the grader's process kept stopping before it could draw"
    report.stray, report.stray_more = stray[:STRAY], stray_more + max(0, len(stray) - STRAY)
    report.verdicts = with_dependency_notes(report.verdicts or _judged(exercises, outcomes, ended))
    report.seconds = time.monotonic() - started
    return report


def _judged(exercises, outcomes, ended) -> list[Verdict]:
    return [judge(ex, outcomes[ex.name], ended.get(ex.name, "")) for ex in exercises]


def _talk(child: Child, lesson, path: Path, size, remaining: list[str], outcomes, ended, report, exercises):
    """Talk with one child until it is done, dies or is killed; (what is left to grade, drawn)."""
    limit = grader_seconds()
    phase, current, output = "start", None, []
    deadline = time.monotonic() + START_SECONDS
    try:
        while True:
            message = child.next(deadline)
            if "ready" in message and phase == "start":  # the child's own limit on loading says it first
                phase, deadline = "load", time.monotonic() + limit + START_SECONDS
            elif "out" in message:
                output.append(str(message["out"]))
            elif "load_error" in message:
                raise ExerciseError(str(message["load_error"]))
            elif "loaded" in message and phase == "load":
                missing = [ex.name for ex in exercises if ex.name not in message["loaded"]]
                if missing:
                    raise ExerciseError(
                        f"{path}: the file has no function {', '.join(missing)}: lesson {lesson.number}'s exercises "
                        f"are {', '.join(ex.signature for ex in exercises)} (`raymarch lesson {lesson.number} --new "
                        "DIR` adds their stubs to DIR/mymarcher.py)")
                if not report.loading_output:
                    report.loading_output, report.loading_more = output, int(message.get("more_output") or 0)
                phase, output = "grading", []
            elif "begin" in message and message["begin"] in remaining:
                current = message["begin"]
                remaining = remaining[remaining.index(current) + 1:]
                deadline = time.monotonic() + limit
                output = []
            elif "call" in message:
                output = []
            elif "outcome" in message and current is not None:
                outcomes[current].append(wire.outcome_from_wire(message["outcome"], output))
                output = []
            elif "escaped" in message and current is not None:
                ended[current] = str(message["escaped"])
            elif "graded" in message:  # every outcome is in: judged once, here
                current = None
                report.verdicts = _judged(exercises, outcomes, ended)
                if size is None:
                    child.tell({"stop": True})
                    return remaining, True
                crashed = [v.exercise.name for v in report.verdicts if v.crashed]
                child.tell({"draw": list(size), "crashed": crashed})
                phase, deadline = "drawing", time.monotonic() + 4 * limit
            elif phase == "drawing" and ("picture" in message or "not_drawn" in message):
                report.yours = [str(n) for n in message.get("yours", [])]
                report.project = [str(n) for n in message.get("project", [])]
                report.picture_output, report.picture_more = output, int(message.get("more_output") or 0)
                if "picture" in message:
                    try:
                        report.picture = wire.frame_from_wire(message["picture"])
                    except (KeyError, TypeError, ValueError):
                        report.why = "the picture your functions drew could not be read back"
                else:
                    report.why = str(message["not_drawn"])
                return remaining, True
    except Expired:
        child.kill()
        return _stopped(phase, current, output, remaining, outcomes, report, path, lambda name: too_long(name),
                        f"drawing with your functions took over {4 * limit:g} s (stopped)",
                        f"{path}: loading it did not finish within {limit:g} s (a loop at the top level of the file?)",
                        child.stray)
    except Ended:
        how = child.how_it_ended()
        return _stopped(phase, current, output, remaining, outcomes, report, path,
                        lambda name: f"{name} ended the grader's process ({how})",
                        f"drawing with your functions ended the grader's process ({how})",
                        f"{path}: loading it ended the grader's process ({how})", child.stray)


def _stopped(phase, current, output, remaining, outcomes, report, path, at_call, at_picture: str, at_load: str,
             child_stray: list[str]):
    """The child was stopped, or died: say so where it was, keep what it printed there."""
    if phase == "start":  # the grader's own failure, not the learner's: its last words say why
        raise RuntimeError(f"the grader's process did not start: {' / '.join(child_stray[-2:]) or 'no message'}")
    if phase == "load":
        raise ExerciseError(at_load)
    if phase == "drawing":
        report.why = at_picture
        report.picture_output = output
        return remaining, True
    if current is not None:
        outcomes[current].append(Outcome(failure=at_call(current), output=tuple(output),
                                         more_output=-1 if len(output) >= SHOWN else 0))
    return remaining, False
