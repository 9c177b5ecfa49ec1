"""The lock files: the suite runs against what constraints/ pins, and the pins stay inside
the ranges pyproject.toml states.

A fresh clone once failed `make test` because an open range let in manifold3d 4.0; since
then the Makefile installs through constraints/main.txt and constraints/blender.txt, and
tools/check-latest.sh tries the newest releases apart from the suite.
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import lock  # noqa: E402

MAIN, BLENDER = ROOT / "constraints" / "main.txt", ROOT / "constraints" / "blender.txt"
BLENDER_TOOLS = ("pytest", "pytest-xdist")
"""What the Makefile installs into .venv-blender beside the blender extra."""


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def pins(path: Path) -> dict[str, str]:
    return {canonical(k): v for k, v in lock.read(path).items()}


def extras_of_make_test() -> list[str]:
    line = next(line for line in (ROOT / "Makefile").read_text().splitlines() if line.startswith("EXTRAS"))
    return line.split(":=")[1].strip().split(",")


def requirements(extras: list[str]) -> list[Requirement]:
    optional = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    return [Requirement(text) for extra in extras for text in optional[extra]]


@pytest.mark.skipif(bool(os.environ.get("RAYMARCH_DRIFT_CHECK")),
                    reason="tools/check-latest.sh runs the suite on the newest releases, not on the lock")
def test_this_environment_is_the_lock():
    wrong = []
    for name, version in pins(MAIN).items():
        try:
            installed = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            installed = "not installed"
        if installed != version:
            wrong.append(f"{name} is {installed}, locked at {version}")
    assert not wrong, ("this environment is not the one constraints/main.txt pins (`make test` installs through "
                       "it; a changed pin reinstalls): " + "; ".join(wrong))


@pytest.mark.parametrize(("path", "extras", "tools"), [(MAIN, None, ()), (BLENDER, ["blender"], BLENDER_TOOLS)],
                         ids=["main", "blender"])
def test_every_requirement_is_pinned_inside_its_range(path, extras, tools):
    pinned = pins(path)
    problems = []
    for req in [*requirements(extras or extras_of_make_test()), *map(Requirement, tools)]:
        version = pinned.get(canonical(req.name))
        if version is None:
            problems.append(f"{req.name} is not pinned")
        elif not req.specifier.contains(version, prereleases=True):
            problems.append(f"{req.name}=={version} is outside pyproject.toml's {req.specifier}")
    assert not problems, f"{path.name}: " + "; ".join(problems) + " (tools/check-latest.sh --update rewrites it)"


def test_every_pin_is_exact_and_named_once():
    for path in (MAIN, BLENDER):
        lines = [line.split("#", 1)[0].strip() for line in path.read_text().splitlines()]
        lines = [line for line in lines if line]
        assert all(re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*==[A-Za-z0-9.+!-]+", line) for line in lines), path
        names = [canonical(line.split("==")[0]) for line in lines]
        assert len(names) == len(set(names)), path


def test_the_main_and_blender_locks_test_the_same_manifold3d():
    """The main suite's mesh tests and the Blender suite check the one version the extension ships."""
    sys.path.insert(0, str(ROOT / "tools"))
    import build_extension

    assert pins(MAIN)["manifold3d"] == pins(BLENDER)["manifold3d"] == build_extension.manifold3d_version()
    manifest = tomllib.loads((ROOT / "blender_addon" / "blender_manifest.toml").read_text())
    assert all(w.startswith(f"./wheels/manifold3d-{pins(BLENDER)['manifold3d']}-") for w in manifest["wheels"]), (
        "blender_addon/blender_manifest.toml names another manifold3d than constraints/blender.txt")


def test_the_numpy_split_that_forces_two_environments_is_still_there():
    """bpy pins numpy 1.26 and OpenImageIO wants numpy 2: the reason for .venv-blender."""
    assert int(pins(BLENDER)["numpy"].split(".")[0]) == 1 and int(pins(MAIN)["numpy"].split(".")[0]) >= 2
