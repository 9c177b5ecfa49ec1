"""Ground truth: rays intersected with the scene's solids exactly, in float64.

The first interval boundary in front of the eye, of the spans every node's ``spans`` face
gives (raymarch_core/spans.py, the algebra), is the exact hit: its t, outward normal and
top-level object.  Smooth CSG has no closed form: scenes with ``smooth > 0`` raise
:class:`NoGroundTruth`, and so does any node type without a spans face.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..camera import View
from ..nodes import NoGroundTruth  # noqa: F401 - raised by the nodes, caught by stress and study
from ..scene import Scene
from ..spans import Span, Spans, real_roots, spans_of, union  # noqa: F401 - the algebra, for the tests
from ..vec import Vec3


@dataclass(frozen=True)
class TrueHit:
    t: float
    normal: Vec3 | None
    obj: int


def first_hit(scene: Scene, o: Vec3, d: Vec3) -> TrueHit | None:
    """The exact first surface along the ray within max_distance (t = 0 when the eye
    is inside a solid), or None."""
    spans: Spans = []
    for k, obj in enumerate(scene.objects):
        spans = union(spans, spans_of(obj, o, d, k))
    for s in spans:
        if s.t_out <= 0.0:
            continue
        if s.t_in <= 0.0:
            return TrueHit(0.0, None, s.obj)
        if s.t_in >= scene.render.max_distance:
            return None
        return TrueHit(s.t_in, s.n_in, s.obj)
    return None


def check_exact(scene: Scene) -> None:
    """Raise NoGroundTruth if a node of the scene has no exact intersection (asked of the
    nodes themselves, on a ray that misses nothing in particular)."""
    for obj in scene.objects:
        spans_of(obj, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0)


def ground_truth(scene: Scene, view: View) -> list[TrueHit | None]:
    """The exact first hit of every pixel's primary ray, rows from the top."""
    check_exact(scene)
    return [first_hit(scene, *view.ray(i, j)) for j in range(view.height) for i in range(view.width)]
