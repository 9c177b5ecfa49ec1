"""The stated limits: what one scene or one command may ask for.

A scene is data, and data can ask for anything: a billion steps, a hundred
thousand pixels a side, a union of ten thousand spheres.  Each limit below is
checked before any work starts (by the loader, or by the command for its own
options), and its message says the limit and how to raise it.  The defaults
allow every size used in the docs and benchmarks (2560x1920 at most).

The number limits are not settings: they keep every value, and every value
derived from one, finite in the float32 fast path (|x| <= 1e18, so a squared
length stays below float32's 3.4e38; scale and smooth >= 1e-18, so their
reciprocals obey the same bound).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

MAGNITUDE = 1e18
"""The largest magnitude of any number in a scene."""

SMALLEST_DIVISOR = 1e-18
"""The smallest non-zero scale or smooth radius (the shader writes 1/scale and 1/(4 smooth))."""

GLSL_INT = 2**31 - 1
"""GLSL's int is 32-bit: max_steps and max_bounces can never exceed it, whatever the limit says."""


@dataclass(frozen=True)
class Limit:
    """A limit with a default and the environment variable that raises it."""

    variable: str
    default: int
    what: str

    @property
    def value(self) -> int:
        text = os.environ.get(self.variable, "")
        if not text:
            return self.default
        try:
            value = int(text.replace("_", ""))
        except ValueError:
            return self.default
        return max(1, value)

    def advice(self) -> str:
        return f"at most {self.value:,} {self.what} (set {self.variable} to raise the limit)"


PIXELS = Limit("RAYMARCH_MAX_PIXELS", 16_777_216, "pixels")
SIDE = Limit("RAYMARCH_MAX_SIDE", 16_384, "pixels on a side")
STEPS = Limit("RAYMARCH_MAX_STEPS", 100_000, "march steps")
BOUNCES = Limit("RAYMARCH_MAX_BOUNCES", 64, "mirror bounces")
MESH_COPIES = Limit("RAYMARCH_MAX_MESH_COPIES", 4096, "copies of a repeat in a mesh")
MESH_GRID = Limit("RAYMARCH_MAX_MESH_GRID", 16_777_216, "points in one level-set grid")
"""Each point is one evaluation of the node's SDF; the grid's spacing is 4 x the tolerance
(engines/mesh.py), so a finer tolerance needs a larger grid, refused past this with the
finest tolerance that fits (256^3)."""
SAMPLES = Limit("RAYMARCH_MAX_SAMPLES", 16, "anti-aliasing samples per pixel side (16: 256 rays a pixel)")
AO_SAMPLES = Limit("RAYMARCH_MAX_AO_SAMPLES", 64, "ambient-occlusion samples")
NODES = Limit("RAYMARCH_MAX_NODES", 1_000, "nodes")
LIGHTS = Limit("RAYMARCH_MAX_LIGHTS", 8, "lights")
"""The gl engine writes each light into the shader: on llvmpipe, 8 soft-shadowed lights with
mirrors compile in about a second, 12 in five, 16 in minutes (the scenes here use 2)."""
DEPTH = Limit("RAYMARCH_MAX_DEPTH", 64, "levels of nested nodes")
SCENE_BYTES = Limit("RAYMARCH_MAX_SCENE_BYTES", 1_048_576, "bytes")
WORKERS = Limit("RAYMARCH_MAX_WORKERS", 256, "worker processes")

ALL = (PIXELS, SIDE, STEPS, BOUNCES, NODES, DEPTH, SCENE_BYTES, WORKERS)


def size_problem(width: int, height: int) -> str | None:
    """What is wrong with an image of width x height against SIDE and PIXELS, or None: the
    one rule for every way of setting a size (--size, study's resolution knob, the scene)."""
    if width < 1 or height < 1:
        return "expected positive width and height"
    if max(width, height) > SIDE.value:
        return f"expected {SIDE.advice()}"
    if width * height > PIXELS.value:
        return f"expected an image of {PIXELS.advice()}"
    return None


def parse_size(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT within the size limits; ValueError saying what was expected."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError("expected WIDTHxHEIGHT, e.g. 64x48") from None
    problem = size_problem(width, height)
    if problem:
        raise ValueError(problem)
    return width, height
