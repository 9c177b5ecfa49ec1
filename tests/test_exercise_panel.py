"""The workbook's exercise panel in real headless Chromium, the workbook served on 127.0.0.1:
the project's grader runs in the page (Pyodide in a Web Worker) and says what
`raymarch lesson N --check` says, draws the same picture, survives a hanging answer, and
loses nothing the learner wrote."""

from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from textwrap import dedent

import numpy as np
import pytest
from conftest import ROOT
from learner import replace_function, solution
from test_diagnosis import WRONG

from raymarch_core.checks.browser import Browser, chromium
from raymarch_core.commands.workbook import make_server
from raymarch_core.course.lessons import LESSONS

LESSON_NUMBERS = [lesson.number for lesson in LESSONS]


@pytest.fixture(scope="module")
def site(workbook):
    if not (workbook / "assets" / "worker.js").exists():
        pytest.fail("the workbook was built without its exercise panel (no network for Pyodide and the editor?)")
    server = make_server(workbook, 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not chromium():
        pytest.fail("chromium is missing: apt-get install chromium (tools/install-system.sh does)")
    with Browser() as b:
        b.downloads = tmp_path_factory.mktemp("downloads")
        b.call("Page.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(b.downloads)})
        yield b


def wait(browser, expression: str, seconds: float = 120.0):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value = browser.evaluate(expression)
        if value:
            return value
        time.sleep(0.2)
    raise AssertionError(f"never true: {expression}")


def open_lesson(browser, site: str, number: int, fresh: bool = True) -> None:
    if fresh:  # from the contents page, which has no panel to start
        browser.goto(f"{site}/index.html")
        browser.evaluate("localStorage.clear()")
    browser.goto(f"{site}/{LESSONS[number - 1].folder}/index.html")
    wait(browser, "document.querySelector('.exercise-status').textContent.startsWith('Ready')")


def type_answer(browser, text: str) -> None:
    """Select everything in the editor and type the text, as a learner pasting it does."""
    browser.evaluate("raymarch.editor.focus(); raymarch.editor.dispatch({selection: {anchor: 0, "
                     "head: raymarch.editor.state.doc.length}})")
    browser.call("Input.insertText", {"text": text})


def editor_text(browser) -> str:
    return browser.evaluate("raymarch.editor.state.doc.toString()")


def press_check(browser) -> tuple[str, dict]:
    browser.evaluate("raymarch.last = null; document.querySelector('[data-do=check]').click()")
    wait(browser, "!document.querySelector('[data-do=check]').disabled && raymarch.last !== null", 300)
    return browser.evaluate("document.querySelector('pre.verdict').textContent"), browser.evaluate("raymarch.last")


def command(number: int, text: str, tmp_path, seconds: str = "10") -> tuple[str, int]:
    path = tmp_path / "exercise.py"
    path.write_text(text)
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "lesson", str(number), "--check", str(path),
                             "-o", str(tmp_path / "out")], capture_output=True, text=True, cwd=ROOT,
                            env=dict(os.environ, RAYMARCH_GRADER_SECONDS=seconds))
    return result.stdout + result.stderr, result.returncode


def masked(text: str) -> str:
    """Paths and timing figures apart, the text as it reads."""
    text = re.sub(r"(grading |error: )\S*exercise\.py", r"\1FILE", text)
    text = re.sub(r"picture: .*? \(above", "picture: WHERE (above", text)
    text = re.sub(r"\d+(\.\d+)? s\b", "N s", text)
    return text.strip()


def downloaded(browser, button: str, name: str, seconds: float = 60.0):
    """Press a panel's download button; the file Chromium saved."""
    for old in browser.downloads.glob("*"):
        old.unlink()
    browser.evaluate(f"document.querySelector('[data-do={button}]').click()")
    target = browser.downloads / name
    deadline = time.monotonic() + seconds
    while not target.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    return target


def wrong_answer(number: int) -> str:
    code = next(code for lesson, code, _ in WRONG if lesson == number)
    return replace_function(solution(number), dedent(code))


@pytest.mark.parametrize("number", LESSON_NUMBERS)
def test_a_wrong_answer_typed_into_the_page_gets_the_commands_verdict(number, site, browser, tmp_path):
    open_lesson(browser, site, number)
    text = wrong_answer(number)
    type_answer(browser, text)
    assert editor_text(browser) == text
    shown, result = press_check(browser)
    said, status = command(number, text, tmp_path)
    assert masked(shown) == masked(said)
    assert result["status"] == status == 1
    assert "FAILED" in shown and "diagnosis:" in shown


def test_a_correct_answer_passes_and_the_index_shows_it(site, browser, tmp_path):
    open_lesson(browser, site, 5)
    type_answer(browser, solution(5))
    shown, result = press_check(browser)
    said, status = command(5, solution(5), tmp_path)
    assert masked(shown) == masked(said) and result["status"] == status == 0
    assert "4 of 4 functions passed" in shown
    browser.goto(f"{site}/index.html")
    states = browser.evaluate("[...document.querySelectorAll('ul.progress[data-lesson=\"5\"] li')]"
                              ".map(li => li.dataset.state)")
    assert states == ["passed"] * 4
    assert browser.evaluate("document.querySelector('ul.progress[data-lesson=\"1\"] li').dataset.state") == "not tried"


def test_the_pages_picture_equals_the_commands(site, browser, tmp_path):
    from raymarch_core.image import read_image

    open_lesson(browser, site, 3)
    text = wrong_answer(3)
    type_answer(browser, text)
    _, result = press_check(browser)
    command(3, text, tmp_path)
    w, h = result["size"]
    panel = read_image(tmp_path / "out" / "lesson3" / "check.png")[0][..., :3]
    for k, name in enumerate(("reference", "yours")):
        page = np.frombuffer(base64.b64decode(result["pictures"][name]), np.uint8).reshape(h, w, 4)[..., :3]
        tile = panel[:h, k * w:(k + 1) * w]
        below_captions = slice(14, h)
        gap = np.abs(page[below_captions].astype(int) - tile[below_captions].astype(int)).max()
        assert gap <= 1, f"{name}: the page's tile differs from the command's by {gap}/255"


def test_a_hanging_answer_is_stopped_with_the_commands_message_and_the_next_is_graded(site, browser, tmp_path):
    open_lesson(browser, site, 2)
    browser.evaluate("document.querySelector('section.exercise').dataset.seconds = '4'")
    hanging = replace_function(solution(2), "def sdf_box(p, center, half_size):\n    while True:\n        pass\n")
    type_answer(browser, hanging)
    started = time.monotonic()
    shown, result = press_check(browser)
    said, status = command(2, hanging, tmp_path, seconds="4")
    assert masked(shown) == masked(said) and result["status"] == status == 1
    assert "sdf_box did not return within 4 s" in shown
    assert time.monotonic() - started < 90
    assert browser.evaluate("1 + 1") == 2  # the tab answers
    type_answer(browser, solution(2))
    shown, result = press_check(browser)
    assert result["status"] == 0, shown


def test_a_syntax_error_is_the_commands_one_line_and_the_editor_marks_it(site, browser, tmp_path):
    open_lesson(browser, site, 1)
    text = solution(1).replace("def march(", "def march(:", 1)
    type_answer(browser, text)
    shown, result = press_check(browser)
    said, status = command(1, text, tmp_path)
    assert masked(shown) == masked(said) and result["status"] == status == 2
    assert len(shown.strip().splitlines()) == 1
    line = int(re.search(r"exercise\.py:(\d+)", shown).group(1))
    assert browser.evaluate("raymarch.editor.state.doc.lineAt(raymarch.editor.state.selection.main.head).number") \
        == line


def test_nothing_is_lost_reload_reset_undo_download(site, browser):
    open_lesson(browser, site, 4)
    mine = solution(4) + "\n# my own note\n"
    type_answer(browser, mine)
    open_lesson(browser, site, 4, fresh=False)
    assert editor_text(browser) == mine
    stub = (ROOT / "lessons" / LESSONS[3].folder / "exercise.py").read_text()
    browser.evaluate("document.querySelector('[data-do=reset]').click()")
    assert editor_text(browser) == stub
    browser.evaluate("document.querySelector('[data-do=undo]').click()")
    assert editor_text(browser) == mine
    assert downloaded(browser, "download", "exercise.py").read_bytes() == mine.encode()


def test_a_damaged_save_is_said_in_one_line_and_replaced_by_the_stub(site, browser):
    open_lesson(browser, site, 6)
    browser.evaluate("localStorage.setItem('raymarch:lesson:6', 'x'.repeat(2 * 1024 * 1024))")
    open_lesson(browser, site, 6, fresh=False)
    stub = (ROOT / "lessons" / LESSONS[5].folder / "exercise.py").read_text()
    assert editor_text(browser) == stub
    assert browser.evaluate("localStorage.getItem('raymarch:lesson:6:corrupted').length") == 1024 * 1024
    assert not browser.evaluate("document.querySelector('[data-do=corrupted]').hidden")
    status = browser.evaluate("document.querySelector('.exercise-status').textContent")
    assert "Your saved answer was not text (or too large) and was replaced by the stub" in status, \
        "the line stays when the grader is ready"


def test_from_file_the_page_says_the_one_line_and_logs_no_error(workbook, browser):
    browser.console.clear()
    browser.goto((workbook / LESSONS[0].folder / "index.html").as_uri())
    time.sleep(1.0)
    status = browser.evaluate("document.querySelector('.exercise-status').textContent")
    assert status.startswith("The exercises need the pages served: raymarch workbook -o DIR --serve")
    assert browser.evaluate("document.querySelector('.exercise-body').hidden")
    assert browser.console == [], browser.console


def test_an_offline_build_leaves_the_panel_out_in_one_line(workbook, tmp_path):
    out = tmp_path / "site"
    shutil.copytree(workbook / ".cache", out / ".cache", ignore=shutil.ignore_patterns("assets"))
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "workbook", "-o", str(out), "--size", "64x48"],
                            capture_output=True, text=True, cwd=ROOT, env=dict(os.environ, RAYMARCH_OFFLINE="1"))
    assert result.returncode == 0, result.stdout + result.stderr
    said = [line for line in result.stdout.splitlines() if "exercise panel" in line]
    assert said == ["  exercise panel: left out (RAYMARCH_OFFLINE=1): the pages keep their text, pictures and live "
                    "scenes"]
    page = (out / LESSONS[0].folder / "index.html").read_text()
    assert 'class="exercise"' not in page and "assets/exercise.js" not in page
    assert not (out / "assets").exists()


def test_download_all_is_one_mymarcher_the_command_grades(site, browser, tmp_path):
    open_lesson(browser, site, 5)
    type_answer(browser, solution(5))
    open_lesson(browser, site, 1, fresh=False)
    type_answer(browser, solution(1) + "\n\nMY_OWN_CONSTANT = 3\n")
    mine = tmp_path / "mymarcher.py"
    shutil.copyfile(downloaded(browser, "all", "mymarcher.py"), mine)
    passed = subprocess.run([sys.executable, "-m", "raymarch_core", "lesson", "5", "--check", str(mine), "-o",
                             str(tmp_path / "out")], capture_output=True, text=True, cwd=ROOT)
    assert passed.returncode == 0 and "4 of 4 functions passed" in passed.stdout, passed.stdout + passed.stderr
    assert "MY_OWN_CONSTANT = 3" in mine.read_text()  # the learner's own top-level names come along
    stubs = subprocess.run([sys.executable, "-m", "raymarch_core", "lesson", "2", "--check", str(mine), "-o",
                            str(tmp_path / "out")], capture_output=True, text=True, cwd=ROOT)
    assert stubs.returncode == 1 and "not written yet" in stubs.stdout  # lessons never saved: their stubs


@pytest.mark.parametrize("harm,words", [("missing", "pyodide/pyodide.asm.wasm: 404"),
                                        ("damaged", "pyodide/python_stdlib.zip: its checksum does not match")])
def test_pyodide_failing_to_load_is_one_line_and_the_page_keeps_working(workbook, tmp_path, harm, words):
    broken = tmp_path / "site"
    shutil.copytree(workbook, broken, ignore=shutil.ignore_patterns(".cache"))
    if harm == "missing":
        (broken / "assets" / "pyodide" / "pyodide.asm.wasm").unlink()
    else:
        stdlib = broken / "assets" / "pyodide" / "python_stdlib.zip"
        data = bytearray(stdlib.read_bytes())
        data[len(data) // 2] ^= 0xFF
        stdlib.write_bytes(bytes(data))
    server = make_server(broken, 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with Browser() as b:
            b.goto(f"http://127.0.0.1:{server.server_address[1]}/{LESSONS[0].folder}/index.html")
            status = wait(b, "(() => { const s = document.querySelector('.exercise-status').textContent; "
                             "return s.startsWith('the grader did not load') ? s : ''; })()")
            assert "\n" not in status and words in status, status
            assert b.evaluate("Object.keys(raymarch.scenes).length") >= 1  # the live scenes still run
    finally:
        server.shutdown()
        server.server_close()


def test_an_answer_that_allocates_without_end_gets_the_commands_line(site, browser, tmp_path):
    """The command's child has RLIMIT_AS; the page's worker has WebAssembly's own limit:
    either way Python raises MemoryError, and the verdict says the same."""
    open_lesson(browser, site, 5)
    # WebAssembly's limit (4 GiB) takes longer to reach than the command's 1 GiB, above all on
    # a machine busy with the rest of the suite: a time limit that leaves room for it, in both
    browser.evaluate("document.querySelector('section.exercise').dataset.seconds = '60'")
    greedy = replace_function(solution(5), "def union(a, b):\n    grow = []\n    while True:\n"
                                           "        grow.append(bytearray(256 * 1024 * 1024))\n")
    type_answer(browser, greedy)
    shown, result = press_check(browser)
    said, status = command(5, greedy, tmp_path, seconds="60")
    assert masked(shown) == masked(said) and result["status"] == status == 1
    assert "union raised MemoryError (line" in shown
    type_answer(browser, solution(5))
    assert press_check(browser)[1]["status"] == 0  # the worker goes on


def test_an_answer_that_ends_the_workers_python_gets_the_commands_line_and_the_next_is_graded(site, browser,
                                                                                              tmp_path):
    """os._exit ends Pyodide's runtime as it ends the command's child: the same verdict.  A
    WebAssembly trap (os.abort) is the page's own crash, said as the command says SIGABRT's:
    the function ended the grader's process.  Either way a fresh worker grades the rest."""
    open_lesson(browser, site, 2)
    exits = replace_function(solution(2), "def sdf_box(p, center, half_size):\n    import os\n    os._exit(3)\n")
    type_answer(browser, exits)
    shown, result = press_check(browser)
    said, status = command(2, exits, tmp_path)
    assert masked(shown) == masked(said) and result["status"] == status == 1
    assert "sdf_box ended the grader's process (exit status 3" in shown
    assert "sdf_torus        ok" in shown, "the functions after it are graded by a fresh worker"
    aborts = replace_function(solution(2), "def sdf_plane(p, normal, offset):\n    import os\n    os.abort()\n")
    type_answer(browser, aborts)
    shown, result = press_check(browser)
    assert result["status"] == 1 and "sdf_plane ended the grader's process (a WebAssembly crash" in shown, shown
    type_answer(browser, solution(2))
    assert press_check(browser)[1]["status"] == 0
