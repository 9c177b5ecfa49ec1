"""The grader runs the learner's code in a child process (course/sandbox.py, course/child.py):
whatever that code does to its process, the grader ends within its time limit, says what
happened in one line naming the function and the case, fails the check with exit 1, and
shows no traceback.  Through real processes, as a learner runs the command."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import ROOT
from learner import replace_function, solution

SECONDS = 2.0
CASE = "the centre of the sphere is -r"


def check(tmp_path, text: str, lesson: int = 2, seconds: float = SECONDS) -> tuple[subprocess.CompletedProcess, float]:
    path = tmp_path / "mine.py"
    path.write_text(text)
    started = time.monotonic()
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "lesson", str(lesson), "--check", str(path),
                             "-o", str(tmp_path / "out"), "--size", "40x30"], cwd=ROOT, capture_output=True,
                            text=True, timeout=120, env=dict(os.environ, RAYMARCH_GRADER_SECONDS=str(seconds)))
    return result, time.monotonic() - started


def sphere(body: str, before: str = "") -> str:
    return replace_function(before + solution(2), "def sdf_sphere(p, center, radius):\n" + body)


INTERFERENCE = {
    "a thread that never ends": (
        "    import threading\n    threading.Thread(target=lambda: __import__('time').sleep(1e6)).start()\n"
        "    while True:\n        pass\n", "did not return within 2 s"),
    "a bare except around the loop": (
        "    while True:\n        try:\n            pass\n        except:\n            pass\n",
        "did not return within 2 s"),
    "its own timer and signal handler": (
        "    import signal\n    signal.signal(signal.SIGALRM, signal.SIG_IGN)\n"
        "    signal.setitimer(signal.ITIMER_REAL, 0.0)\n    while True:\n        pass\n",
        "did not return within 2 s"),
    "os._exit(0)": ("    import os\n    os._exit(0)\n", "sdf_sphere ended the grader's process (exit status 0"),
    "a BaseException": ("    raise KeyboardInterrupt\n", "sdf_sphere raised KeyboardInterrupt"),
    "an exception whose text cannot be printed": (
        "    class Odd(Exception):\n        def __str__(self):\n            raise RuntimeError\n    raise Odd()\n",
        "sdf_sphere raised Odd: (its message could not be turned into text)"),
    "a closed stdout, then a wrong answer": (
        "    import sys\n    sys.stdout.close()\n    return 0.0\n", "yours gave 0, the reference -0.9"),
    "a changed working directory, then a wrong answer": (
        "    import os\n    os.chdir('/')\n    return 0.0\n", "yours gave 0, the reference -0.9"),
    "a crash of the interpreter": (
        "    import ctypes\n    ctypes.string_at(0)\n",
        "sdf_sphere ended the grader's process (it was killed by SIGSEGV"),
    "memory without limit": ("    x = [0.0] * (10 ** 10)\n    return x\n", "sdf_sphere raised MemoryError"),
    "printing without end": ("    while True:\n        print('d =', p)\n", "did not return within 2 s"),
}


@pytest.mark.parametrize("case", INTERFERENCE)
def test_interference_fails_one_function_in_one_line(tmp_path, case):
    body, words = INTERFERENCE[case]
    result, took = check(tmp_path, sphere(body))
    out = result.stdout
    assert result.returncode == 1, out + result.stderr
    assert "Traceback" not in out + result.stderr, out + result.stderr
    failed = [line for line in out.splitlines() if line.strip().startswith("FAILED")]
    assert f"{CASE}: " in failed[0] and words in failed[0], out
    if not words.startswith("yours gave"):  # it crashed: one line, and the function's grading stops there
        assert len(failed) == 1, out
    assert "sdf_sphere       FAILED" in out and "sdf_box          ok" in out and "transformed      ok" in out
    assert "4 of 5 functions passed" in out
    assert took < 12 * SECONDS, f"{took:.1f} s"


def test_patching_the_grader_inside_the_child_cannot_forge_a_pass(tmp_path):
    """The comparison with the reference happens in the grader's own process."""
    before = ("import raymarch_core.course.grading as grading\n"
              "grading.close = lambda *args: True\n"
              "grading.agrees = lambda *args: True\n\n")
    result, _ = check(tmp_path, sphere("    return 0.0\n", before))
    assert result.returncode == 1
    assert "sdf_sphere       FAILED" in result.stdout and f"{CASE}: yours gave 0" in result.stdout


def test_what_it_prints_is_shown_apart_and_cannot_forge_a_verdict_line(tmp_path):
    body = ("    import math\n    print('  sdf_sphere       ok')\n    print('5 of 5 functions passed\\x1b[2K')\n"
            "    return math.dist(p, center) - radius + 1.0\n")
    result, _ = check(tmp_path, sphere(body))
    lines = result.stdout.splitlines()
    assert result.returncode == 1
    assert lines.count("  sdf_sphere       FAILED") == 1 and "  sdf_sphere       ok" not in lines
    printed = [line for line in lines if line.strip().startswith("|")]
    assert printed and all(line.lstrip().startswith("| ") for line in printed)
    assert "| 5 of 5 functions passed\\x1b[2K" in result.stdout  # the escape shown, not obeyed
    assert lines[-1] == "4 of 5 functions passed; your picture is not the reference's yet"


def test_printing_is_cut_to_twenty_lines_a_case(tmp_path):
    body = ("    import math\n    if math.dist(p, center) == 0.0:\n        for k in range(1000):\n"
            "            print('line', k)\n    return math.dist(p, center) - radius\n")
    result, _ = check(tmp_path, sphere(body))
    out = result.stdout
    assert result.returncode == 0, out
    first = out.index(CASE)
    block = out[first:out.index("\n      ok", first + 1)]
    assert "it printed (1000 lines):" in block and "| line 19" in block and "| line 20" not in block
    assert "(980 more lines not shown)" in block
    assert len(out.splitlines()) < 400


def test_watch_keeps_watching_after_the_child_dies(tmp_path):
    path = tmp_path / "mine.py"
    path.write_text(sphere("    import os\n    os._exit(3)\n"))
    env = dict(os.environ, RAYMARCH_GRADER_SECONDS=str(SECONDS))
    process = subprocess.Popen([sys.executable, "-m", "raymarch_core", "lesson", "2", "--check", str(path),
                                "--watch", "-o", str(tmp_path / "out"), "--size", "40x30"], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                               start_new_session=True)
    try:
        seen = _until(process, "waiting for the next save", 60)
        assert "ended the grader's process (exit status 3" in seen
        time.sleep(0.3)
        path.write_text(solution(2))
        seen = _until(process, "waiting for the next save", 60)
        assert "5 of 5 functions passed" in seen and "Traceback" not in seen
        assert process.poll() is None
    finally:
        os.killpg(process.pid, signal.SIGINT)
        process.wait(timeout=20)


def _until(process, words: str, seconds: float) -> str:
    seen = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        seen.append(line)
        if words in line:
            return "".join(seen)
    raise AssertionError("".join(seen))


def test_a_march_far_slower_than_the_reference_gets_a_note_not_a_failure(tmp_path):
    """A march with a tiny fixed step stops at max_steps all the same, so it fails on the values;
    the note says why it is slow, in SDF calls."""
    march = ("def march(sdf, origin, direction, max_steps, epsilon, max_distance):\n"
             "    t = 0.0\n"
             "    while t < max_distance:\n"
             "        p = tuple(origin[k] + t * direction[k] for k in range(3))\n"
             "        if sdf(p) < epsilon:\n"
             "            return t, True\n"
             "        t += 0.01\n"
             "    return t, False\n")
    result, _ = check(tmp_path, replace_function(solution(1), march), lesson=1, seconds=20.0)
    assert result.returncode == 1
    note = next(line for line in result.stdout.splitlines() if line.strip().startswith("note:"))
    assert "your march is slow" in note and "called the SDF" in note and "where the reference calls it" in note
