"""``raymarch init DIR`` and ``raymarch progress [DIR]``: a learner's own course folder.

    DIR/mymarcher.py          your marcher, graded by `raymarch lesson N --check DIR`
    DIR/lessons/0N_*/         each lesson's exercise.py, for one file a lesson
    DIR/scenes/lessonN/       the lesson scenes
    DIR/README.md             the next commands
    DIR/.raymarch/            what marks it a course; progress's last verdicts, by file hash

``init`` adds what is missing and never changes a file that is there.  ``progress`` lists
every exercise of every lesson with passed, failed or not started, grading each lesson's
file quietly in the grader's child process (or reusing its last verdicts, while neither the
file nor the project changed).
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

from ..schema import printable
from .common import UsageError

MARK = Path(".raymarch") / "course.toml"
KEPT = Path(".raymarch") / "progress.json"

README = """# My ray-marching course

Made by `raymarch init`. Read each lesson, write its functions, and have them graded:

    raymarch lesson 1 --check {folder} --watch     # grades mymarcher.py at every save; moves on when it passes
    raymarch progress {folder}                     # every exercise: passed, failed or not started
    raymarch lesson 2 --new {folder}               # add lesson 2's functions to mymarcher.py

The lessons: {lessons}. `lessons/` here holds each lesson's exercise.py, if you prefer one
file a lesson (`raymarch lesson 1 --check {folder}/lessons/01_marcher/exercise.py`), and
`scenes/` the lesson scenes (`raymarch render scenes/lesson1/sphere_mask.toml -o mask.png`).
"""


def is_course(folder: Path) -> bool:
    """A folder made by ``raymarch init``, or one that holds a mymarcher.py (``--new``)."""
    return (folder / MARK).is_file() or (folder / "mymarcher.py").is_file()


def find_course(here: Path) -> Path | None:
    """The course a learner is in: ``here`` if it is one, else the nearest folder above it
    that ``raymarch init`` made (as git finds its repository from a subfolder; a stray
    mymarcher.py above is not taken for a course)."""
    if is_course(here):
        return here
    return next((folder for folder in here.resolve().parents if (folder / MARK).is_file()), None)


def run_init(args: argparse.Namespace) -> int:
    folder = Path(args.folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{printable(str(folder))}: raymarch init makes a course folder, and this is a file")
    try:
        added = make_course(folder)
    except OSError as err:
        raise UsageError(f"{printable(str(folder))}: cannot make the course there: {err.strerror or err}") from None
    where = printable(str(folder))
    if added:
        print(f"{where}: added {', '.join(added)}")
    else:
        print(f"{where} is a course already, with everything in it; nothing was changed")
    print(f"next: read {where}/README.md, then raymarch lesson 1 --check {where} --watch")
    return 0


def make_course(folder: Path) -> list[str]:
    """Everything a course folder holds that ``folder`` lacks, each file written whole; the
    names of what was added (a learner's file that is there is never touched)."""
    from ..course.lessons import LESSONS
    from ..course.mine import grow
    from ..files import atomic_path
    from ..paths import SCENES

    added = []
    folder.mkdir(parents=True, exist_ok=True)

    def put(relative: Path, data: bytes) -> None:
        target = folder / relative
        if target.exists():
            return
        target.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(target) as temporary:
            temporary.write_bytes(data)
        added.append(relative.as_posix())

    if not (folder / "mymarcher.py").exists():
        grow(folder, 1)
        added.append("mymarcher.py (lesson 1's functions)")
    for lesson in LESSONS:
        put(Path("lessons") / lesson.folder / "exercise.py", (lesson.path / "exercise.py").read_bytes())
    for scene in sorted(SCENES.glob("lesson*/*.toml")):
        put(Path("scenes") / scene.parent.name / scene.name, scene.read_bytes())
    names = ", ".join(f"{lesson.number} {lesson.title}" for lesson in LESSONS)
    put(Path("README.md"), README.format(folder=printable(str(folder)), lessons=names).encode())
    put(MARK, b"# a raymarch course folder (raymarch init); progress keeps its verdicts beside this file\nformat = 1\n")
    folded = [a for a in added if not a.startswith(("lessons/", "scenes/"))]
    for part in ("lessons", "scenes"):
        count = sum(a.startswith(part + "/") for a in added)
        if count:
            folded.append(f"{part}/ ({count} files)")
    return folded


# --- progress ----------------------------------------------------------------------------

def run_progress(args: argparse.Namespace) -> int:
    from ..course.lessons import LESSONS

    folder = Path(args.folder) if args.folder is not None else find_course(Path.cwd())
    if folder is None:  # no folder named, and here is not in a course
        raise UsageError(f"{printable(str(Path.cwd()))}: not a course folder, nor inside one: expected "
                         "mymarcher.py here, or the .raymarch/ that raymarch init makes here or in a folder "
                         "above (start one with: raymarch init DIR, or name it: raymarch progress DIR)")
    if not folder.is_dir() or not is_course(folder):
        raise UsageError(f"{printable(str(folder))}: not a course folder: expected mymarcher.py, or the "
                         ".raymarch/ that raymarch init makes (start one with: raymarch init "
                         f"{printable(str(folder))})")
    kept = _read_kept(folder)
    first_failing = None
    counts = {"passed": 0, "failed": 0, "not started": 0}
    for lesson in LESSONS:
        path, statuses = lesson_progress(lesson, folder, kept)
        shown = printable(str(path.relative_to(folder) if path.is_relative_to(folder) else path))
        print(f"Lesson {lesson.number}: {lesson.title}  ({shown})")
        for name, status, why in statuses:
            counts[status] += 1
            mark = {"passed": "  ok ", "failed": "  XX ", "not started": "  .. "}[status]
            line = f"{mark}{name:<28} {status}"
            if status == "failed" and first_failing is None:
                first_failing = (lesson.number, path)
                line += "   <- the first to fix"
            if status == "failed" and why:
                line += f": {why}"
            print(line)
    _write_kept(folder, kept)
    print(f"\n{counts['passed']} passed, {counts['failed']} failed, {counts['not started']} not started")
    if first_failing is not None:
        number, path = first_failing
        print(f"next: raymarch lesson {number} --check {printable(str(path))}")
    return 0


def lesson_file(lesson, folder: Path) -> Path:
    """The learner's file for the lesson: mymarcher.py once it defines one of the lesson's
    functions, else the lesson's own exercise.py in the folder."""
    from ..course.exercises import EXERCISES
    from ..course.mine import defined_functions

    mine = folder / "mymarcher.py"
    names = {ex.name for ex in EXERCISES[lesson.number]}
    if mine.is_file():
        try:
            defined = defined_functions(mine.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError):
            defined = names  # let the grader say what is wrong with it
        if names & defined:
            return mine
    own = folder / "lessons" / lesson.folder / "exercise.py"
    return own if own.is_file() else mine


def lesson_progress(lesson, folder: Path, kept: dict) -> tuple[Path, list[tuple[str, str, str]]]:
    """(the file, [(exercise, passed | failed | not started, why)]), graded or kept."""
    from ..course.exercises import EXERCISES
    from ..paths import code_hash

    path = lesson_file(lesson, folder)
    names = [ex.name for ex in EXERCISES[lesson.number]]
    if not path.is_file():
        return path, [(name, "not started", "") for name in names]
    key = hashlib.sha256(path.read_bytes() + code_hash().encode()).hexdigest()
    entry = kept.get(str(lesson.number))
    if entry and entry.get("key") == key and [s[0] for s in entry["statuses"]] == names:
        return path, [tuple(s) for s in entry["statuses"]]
    statuses = graded(lesson, path, names)
    kept[str(lesson.number)] = {"key": key, "file": str(path), "statuses": [list(s) for s in statuses]}
    return path, statuses


def graded(lesson, path: Path, names: list[str]) -> list[tuple[str, str, str]]:
    """The grader's verdicts, quietly (no picture): a function not yet written is not started;
    a file that cannot load fails every exercise with the grader's one line."""
    from ..course.lessons import ExerciseError
    from ..course.mine import defined_functions
    from ..course.sandbox import check

    try:
        report = check(lesson, path, None)
    except ExerciseError as err:
        message = str(err).splitlines()[0]
        if "has no function" not in message:  # it does not load: every exercise fails with the reason
            return [(name, "failed", message) for name in names]
        defined = defined_functions(path.read_text(encoding="utf-8", errors="replace"))
        whole = (f"the lesson is graded whole, and the file lacks its other functions (raymarch lesson "
                 f"{lesson.number} --new DIR adds them)")
        return [(name, "failed", whole) if name in defined else (name, "not started", "") for name in names]
    found = {v.exercise.name: v for v in report.verdicts}
    statuses = []
    for name in names:
        v = found.get(name)
        if v is None or v.summary.startswith("not written yet") or "does not define" in v.summary:
            statuses.append((name, "not started", ""))
        else:
            statuses.append((name, "passed" if v.passed else "failed", "" if v.passed else reason(v)))
    return statuses


def reason(verdict) -> str:
    """A failed verdict in one line: its first failing case, as the check says it."""
    failing = next((line.text for line in verdict.lines if not line.passed), "")
    text = " ".join(filter(None, [failing.strip(), verdict.diagnosis.strip()])) or verdict.summary
    return text if len(text) <= 160 else text[:157] + "..."


def _read_kept(folder: Path) -> dict:
    try:
        kept = json.loads((folder / KEPT).read_text())
    except (OSError, ValueError):
        return {}
    return kept if isinstance(kept, dict) else {}


def _write_kept(folder: Path, kept: dict) -> None:
    from ..files import atomic_path

    try:
        (folder / KEPT).parent.mkdir(exist_ok=True)
        with atomic_path(folder / KEPT) as temporary:
            temporary.write_text(json.dumps(kept, indent=1))
    except OSError:  # a read-only course still shows its progress; it is graded again next time
        pass
