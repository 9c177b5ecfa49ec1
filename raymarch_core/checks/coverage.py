"""Anti-aliasing against the truth: the share of each pixel that a sphere covers, measured by
exact ray casts (analytic.py) on a fine grid, beside the coverage the renderer reports
(render.samples = N).  benchmarks/antialias.py prints it for N = 1, 2, 4, 8; the tests run a
small one."""

from __future__ import annotations

from ..camera import sub_pixels
from ..render import render, view_of
from ..scene import Scene
from .analytic import first_hit


def true_coverage(scene: Scene, i: int, j: int, fine: int = 24) -> float:
    """The share of pixel (i, j) whose rays hit something, from fine x fine exact casts."""
    view = view_of(scene)
    hits = sum(first_hit(scene, *view.ray_at(i + 0.5 + du, j + 0.5 + dv)) is not None
               for du, dv in sub_pixels(fine))
    return hits / fine ** 2


def edge_pixels(scene: Scene) -> list[tuple[int, int]]:
    """The pixels whose 3 x 3 neighbourhood holds both a hit and a miss at N = 1: the silhouette."""
    frame = render(scene.with_render(samples=1), workers=1)
    alpha = frame.channel("A")
    w, h = frame.width, frame.height

    def hit(i: int, j: int) -> bool:
        return alpha[j * w + i] > 0.5

    return [(i, j) for j in range(1, h - 1) for i in range(1, w - 1)
            if len({hit(i + di, j + dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)}) == 2]


def coverage_error(scene: Scene, samples: int, pixels: list[tuple[int, int]], truth: dict) -> tuple[float, float]:
    """(mean, largest) |coverage - true coverage| over ``pixels`` at ``samples`` (N = 1: alpha)."""
    frame = render(scene.with_render(samples=samples), workers=1)
    w = frame.width
    values = frame.coverage if frame.coverage is not None else frame.channel("A")
    errors = [abs(values[j * w + i] - truth[(i, j)]) for i, j in pixels]
    return sum(errors) / len(errors), max(errors)
