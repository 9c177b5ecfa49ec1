"""The course from a wheel, as a new user meets it: built from the checkout, installed into a
fresh venv outside it, run from an empty folder; first bare (a missing extra is one line,
exit 3, nothing written), then with the images, gl and workbook extras (the walk-through,
``raymarch init``, a check that fails on the stubs and passes on lesson 1's solution,
``raymarch progress`` and the workbook).  Nothing but bytecode caches is written under
site-packages.

It needs the network (pip fetches the build backend, and the extras through the project's
lock, constraints/main.txt).  The bare part runs in the suite (about 20 s); the part with
the extras takes several minutes (the installs, the walk-through, a workbook build), so it
runs when RAYMARCH_WHEEL_TESTS=1, as `make test-wheel` (a CI step) sets it."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
COMMANDS = ["render", "compare", "mesh", "check", "blender", "lesson", "init", "progress", "workbook", "preview",
            "stress", "study", "lessons"]


def run(args, cwd: Path, timeout: int = 600, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def site_files(venv_dir: Path) -> set[str]:
    """Every file under the venv's site-packages, but bytecode caches."""
    site = next(venv_dir.glob("lib/python3*/site-packages"))
    return {str(p.relative_to(site)) for p in site.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"}


# What a build of the checkout must not see: what .gitignore lists (venvs, build outputs, caches).
NOT_SOURCE = shutil.ignore_patterns(".git", ".venv*", "build", "dist", "out", "*.egg-info", "__pycache__",
                                    ".pytest_cache", ".hypothesis", ".ruff_cache", "wheels")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built from a copy of the checkout: setuptools builds in the source tree's
    build/, and two pytest-xdist workers may each run this module's fixture at once."""
    source = tmp_path_factory.mktemp("source") / "checkout"
    shutil.copytree(ROOT, source, ignore=NOT_SOURCE)
    out = tmp_path_factory.mktemp("wheel")
    built = run([sys.executable, "-m", "pip", "wheel", str(source), "--no-deps", "-q", "-w", str(out)], cwd=out)
    if built.returncode != 0 and "network" in (built.stderr + built.stdout).lower():  # pragma: no cover
        pytest.skip(f"pip could not fetch the build backend: {built.stderr[-300:]}")
    assert built.returncode == 0, built.stderr
    return next(out.glob("raymarch_workbook-*.whl"))


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    """A fresh venv outside the checkout, with the bare wheel installed."""
    where = tmp_path_factory.mktemp("venv") / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(where)
    result = run([str(where / "bin" / "python"), "-m", "pip", "install", "-q", "--no-deps", str(wheel)], cwd=where)
    assert result.returncode == 0, result.stderr
    return where


def test_the_wheel_carries_the_course_the_page_assets_and_the_addon(wheel):
    import zipfile

    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
    for needed in ("raymarch_core/_course/lessons/01_marcher/exercise.py",
                   "raymarch_core/_course/lessons/06_beyond_the_seed/solution.py",
                   "raymarch_core/_course/lessons/01_marcher/README.md",
                   "raymarch_core/_course/scenes/lesson1/sphere_mask.toml",
                   "raymarch_core/_course/scenes/gallery/operators.toml",
                   "raymarch_core/_course/scenes/stress/twist_bound.toml",
                   "raymarch_core/_course/scenes/checks/lesson1.toml",
                   "raymarch_core/course/live.js", "raymarch_core/course/web/worker.js",
                   "blender_addon/headless.py", "blender_addon/build.py"):
        assert needed in names, f"the wheel has no {needed}"
    assert not [n for n in names if "__pycache__" in n or n.endswith(".whl")]


def test_a_bare_install_says_which_extra_in_one_line_and_writes_nothing(installed, tmp_path):
    raymarch = str(installed / "bin" / "raymarch")
    empty = tmp_path / "empty"
    empty.mkdir()
    before = site_files(installed)
    version = run([raymarch, "--version"], cwd=empty)
    assert version.returncode == 0 and version.stdout.startswith("raymarch 0.")
    for command in COMMANDS:
        shown = run([raymarch, command, "--help"], cwd=empty)
        assert shown.returncode == 0 and "usage: raymarch" in shown.stdout, (command, shown.stderr)
        assert "Traceback" not in shown.stderr + shown.stdout
    scene = next(installed.glob("lib/python3*/site-packages/raymarch_core/_course/scenes/lesson1/sphere_mask.toml"))
    for args in ([raymarch, "render", str(scene), "-o", "x.png"], [raymarch]):
        result = run(args, cwd=empty)
        assert result.returncode == 3, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "the images extra" in lines[0], result.stderr
        assert "pip install 'raymarch-workbook[images]'" in lines[0] and "pipx inject" in lines[0]
        assert "internal error" not in result.stderr and "Traceback" not in result.stderr
    checked = run([raymarch, "check", str(scene)], cwd=empty)  # the reference needs nothing
    assert checked.returncode == 0 and "valid, format 1" in checked.stdout
    assert list(empty.iterdir()) == []
    assert site_files(installed) == before


@pytest.mark.skipif(os.environ.get("RAYMARCH_WHEEL_TESTS") != "1",
                    reason="several minutes: `make test-wheel` runs it (RAYMARCH_WHEEL_TESTS=1), as CI does")
def test_with_the_extras_the_course_runs_from_any_folder(installed, wheel, tmp_path):
    python, raymarch = str(installed / "bin" / "python"), str(installed / "bin" / "raymarch")
    extras = run([python, "-m", "pip", "install", "-q", "-c", str(ROOT / "constraints" / "main.txt"),
                  f"{wheel}[images,gl,workbook]"], cwd=tmp_path, timeout=900)
    assert extras.returncode == 0, extras.stderr[-2000:]
    before = site_files(installed)
    here = tmp_path / "work"
    here.mkdir()

    walk = run([raymarch], cwd=here)
    assert walk.returncode == 0, walk.stderr
    assert (here / "out" / "lesson1" / "sphere_mask.png").is_file() and "site-packages" in walk.stdout

    made = run([raymarch, "init", "course"], cwd=here)
    assert made.returncode == 0 and "mymarcher.py" in made.stdout, made.stderr
    course = here / "course"
    assert (course / "lessons" / "01_marcher" / "exercise.py").is_file() and (course / "README.md").is_file()
    assert (course / "scenes" / "lesson1" / "sphere_mask.toml").is_file()

    stubs = run([raymarch, "lesson", "1", "--check", "course"], cwd=here)
    assert stubs.returncode == 1 and "not written yet" in stubs.stdout, stubs.stdout + stubs.stderr
    solution = next(installed.glob("lib/python3*/site-packages/raymarch_core/_course/lessons/01_marcher/solution.py"))
    shutil.copyfile(solution, course / "mymarcher.py")
    passes = run([raymarch, "lesson", "1", "--check", "course"], cwd=here)
    assert passes.returncode == 0, passes.stdout + passes.stderr

    progress = run([raymarch, "progress", "course"], cwd=here)
    assert progress.returncode == 0, progress.stderr
    lines = progress.stdout.splitlines()
    assert "3 passed, 0 failed, 23 not started" in progress.stdout
    lesson2 = lines.index(next(line for line in lines if line.startswith("Lesson 2")))
    assert all(" passed" in line for line in lines[1:lesson2] if line.startswith("  "))
    assert all("not started" in line for line in lines[lesson2:] if line.startswith("  "))

    blender_python = ROOT / ".venv-blender" / "bin" / "python"  # what `make test` makes; any bpy environment does
    if blender_python.exists():
        scene = course / "scenes" / "lesson5" / "sphere_difference_cube.toml"
        built = run([raymarch, "blender", str(scene), "-o", "diff.blend"], cwd=here,
                    env={"RAYMARCH_BLENDER_PYTHON": str(blender_python)})
        assert built.returncode == 0 and (here / "diff.blend").stat().st_size > 0, built.stdout + built.stderr
    unpointed = run([raymarch, "blender", str(course / "scenes" / "lesson1" / "sphere_mask.toml"), "-o", "a.blend"],
                    cwd=here, env={"RAYMARCH_BLENDER_PYTHON": str(here / "no-python")})
    assert unpointed.returncode == 3 and "RAYMARCH_BLENDER_PYTHON" in unpointed.stderr
    assert "extension zip" in unpointed.stderr and not (here / "a.blend").exists()

    pages = run([raymarch, "workbook", "-o", "wb", "--size", "64x48"], cwd=here, env={"RAYMARCH_OFFLINE": "1"})
    assert pages.returncode == 0, pages.stdout[-1500:] + pages.stderr[-1500:]
    assert (here / "wb" / "index.html").is_file() and (here / "wb" / "live.js").is_file()
    assert (here / "wb" / "01_marcher" / "index.html").is_file()
    assert site_files(installed) == before, sorted(site_files(installed) ^ before)[:10]


@pytest.mark.skipif(os.environ.get("RAYMARCH_WHEEL_TESTS") != "1",
                    reason="a full build: `make test-wheel` runs it (RAYMARCH_WHEEL_TESTS=1), as CI does")
def test_python_m_build_makes_an_sdist_with_the_tests_and_a_wheel_that_twine_passes(tmp_path):
    import tarfile

    tools = tmp_path / "release-tools"
    venv.EnvBuilder(with_pip=True, clear=True).create(tools)
    python = str(tools / "bin" / "python")
    got = run([python, "-m", "pip", "install", "-q", "-c", str(ROOT / "constraints" / "release.txt"), "build", "twine"],
              cwd=tmp_path, timeout=900)
    assert got.returncode == 0, got.stderr[-1500:]
    out = tmp_path / "dist"
    built = run([python, "-m", "build", "--outdir", str(out), str(ROOT)], cwd=tmp_path, timeout=900)
    assert built.returncode == 0, built.stdout[-1500:] + built.stderr[-1500:]
    sdist, wheel_file = next(out.glob("*.tar.gz")), next(out.glob("*.whl"))
    with tarfile.open(sdist) as archive:
        names = archive.getnames()
    top = names[0].split("/")[0]
    for needed in ("tests/test_wheel.py", "tests/conftest.py", "lessons/01_marcher/exercise.py",
                   "scenes/lesson1/sphere_mask.toml", "setup.py", "CHANGELOG.md", "constraints/main.txt"):
        assert f"{top}/{needed}" in names, f"the sdist has no {needed}"
    assert not [n for n in names if "/blender_addon/wheels/" in n or "__pycache__" in n]
    checked = run([python, "-m", "twine", "check", "--strict", str(sdist), str(wheel_file)], cwd=tmp_path)
    assert checked.returncode == 0, checked.stdout + checked.stderr
