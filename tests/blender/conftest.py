"""These tests run with the real bpy module (`make test` runs them in .venv-blender)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))  # the helpers shared with the main suite: throwaway, registry

bpy = pytest.importorskip("bpy")


@pytest.fixture
def fresh():
    """An empty Blender file."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return bpy.context.scene


def scene_of(collection):
    """The Blender scene an import's collection went into (the match look's own, by default)."""
    return next(s for s in bpy.data.scenes if s.collection.children.get(collection.name) == collection)
