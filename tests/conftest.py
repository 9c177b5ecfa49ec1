from __future__ import annotations

import importlib.util
import textwrap
from pathlib import Path

import pytest

# tests/blender needs the real bpy module, which lives in its own environment
# (.venv-blender: bpy pins numpy 1.26); `make test` runs them there.
collect_ignore = [] if importlib.util.find_spec("bpy") else ["blender"]

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"

MINIMAL = """
format = 1

[camera]
position = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]

[render]
width = 32
height = 24

[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
"""


@pytest.fixture
def scene_file(tmp_path: Path):
    """Write a scene text (dedented) to a file and return its path."""

    def write(text: str = MINIMAL, name: str = "scene.toml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        return path

    return write


@pytest.fixture(params=("reference", "gl-single", "gl-double"))
def engine(request) -> str:
    """Each marching engine of the registry (raymarch_core/engines/registry.py), Mitsuba-variant
    style; one this machine cannot run is skipped with its reason (CI has them all)."""
    from raymarch_core.engines.registry import ENGINES

    reason = ENGINES[request.param].missing()
    if reason:
        pytest.skip(reason)
    return request.param


WORKBOOK_SIZE = (64, 48)


@pytest.fixture(scope="session")
def workbook(tmp_path_factory, worker_id):
    """The workbook built once per test run, at a small size, and shared by pytest-xdist's
    workers (the first to ask builds it, under a lock; the others wait for it).  Tests read
    it; a test that changes files works on a copy."""
    import fcntl

    from raymarch_core.cli import main

    shared = tmp_path_factory.getbasetemp()
    if worker_id != "master":
        shared = shared.parent  # the run's own folder, above each worker's
    out = shared / "workbook"
    with open(shared / "workbook.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (out / ".built").exists():
            assert main(["workbook", "-o", str(out), "--size", f"{WORKBOOK_SIZE[0]}x{WORKBOOK_SIZE[1]}"]) == 0
            (out / ".built").write_text("")
    return out
