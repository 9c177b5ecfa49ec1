"""The lessons' "What goes wrong" pictures: each lesson's scene rendered right and with one
mistake planted (too few steps, no shadow offset, no smoothing, a twist not divided by its
bound, ...), side by side, into lessons/0N_*/images/wrong-*.png, with a figure for each.

``tools/lesson_images.py`` and the workbook build make them; the learner's own functions are
not involved, but the same machinery draws a planted mistake (mine.learner_sdf).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from ..image import frame_array, srgb_encode, write_pixels
from ..paths import LESSONS, SCENES
from ..render import Parts, render
from ..scene import load_scene

SIZE = {"width": 160, "height": 120}


def scene(name: str, **render_settings):
    return load_scene(SCENES / f"{name}.toml").with_render(**SIZE, **render_settings)


def changed(right, wrong) -> int:
    """How many pixels' colour differs by more than 1/255 between two frame arrays."""
    import numpy as np

    return int((np.abs(right[..., :3] - wrong[..., :3]) > 1 / 255).any(axis=2).sum())


def pair(root: Path, folder: str, name: str, right, wrong):
    import numpy as np

    a, b = frame_array(right), frame_array(wrong)
    image = np.concatenate([srgb_encode(a[..., :3]), srgb_encode(b[..., :3])], axis=1)
    (root / folder / "images").mkdir(parents=True, exist_ok=True)
    write_pixels(image, root / folder / "images" / f"wrong-{name}.png", ("R", "G", "B"))
    return a, b


def what_goes_wrong(root: Path = LESSONS) -> list[str]:
    """Render the "What goes wrong" pairs into root/0N_*/images/wrong-*.png; return the figures."""

    figures = []
    # Lesson 1: too few steps leave the silhouette unresolved.
    right, wrong = pair(root, "01_marcher", "max-steps", render(scene("lesson1/sphere_mask", max_steps=64)),
                        render(scene("lesson1/sphere_mask", max_steps=6)))
    hits = int(right[..., 3].sum()), int(wrong[..., 3].sum())
    figures.append(f"lesson 1: max_steps 64 hits {hits[0]} pixels, max_steps 6 hits {hits[1]}")

    # Lesson 2: the seed's torus formula marched as if it were a distance.
    torus = scene("lesson2/implicit_torus")
    node = torus.objects[0]
    r1, r2 = node.major_radius, node.minor_radius

    def raw(x, y, z):  # the seed's (sqrt(x^2 + z^2) - r1)^2 + y^2 - r2^2, axis y, not divided by |grad f|
        ring = math.sqrt(x * x + z * z) - r1
        return ring * ring + y * y - r2 * r2

    right, wrong = pair(root, "02_sdf", "naive-torus", render(torus), render(torus, parts=Parts(sdf=raw)))
    differ = changed(right, wrong)
    figures.append(f"lesson 2: marched naively, {differ} of {160 * 120} pixels differ; mean steps "
          f"{right[..., 5].mean():.1f} (f / |grad f|) against {wrong[..., 5].mean():.1f} (raw f)")

    # Lesson 3: a normal step far too large rounds the box's edges.
    right, wrong = pair(root, "03_light_and_shadow", "normal-epsilon", render(scene("lesson3/soft_shadows")),
                        render(scene("lesson3/soft_shadows", normal_epsilon=0.1)))
    differ = changed(right, wrong)
    figures.append(f"lesson 3: normal_epsilon 0.1 changes {differ} pixels (the box's edges and the sphere's rim)")

    # Lesson 4: ping-pong mirrors, 1 bounce against 64.
    mirrors = "stress/parallel_mirrors"
    right, wrong = pair(root, "04_reflection", "ping-pong", render(scene(mirrors, max_bounces=64)),
                        render(scene(mirrors, max_bounces=1)))
    brightest = right[..., :3].max(), wrong[..., :3].max()
    figures.append(f"lesson 4: brightest channel {brightest[0]:.3f} with 64 bounces, {brightest[1]:.3f} with 1")

    # Lesson 5: smooth against sharp CSG: the seam becomes a fillet.
    sharp = scene("lesson5/smooth_blend")
    def unsmooth(node):
        if not node.children:
            return node
        return replace(node, smooth=0.0, children=tuple(unsmooth(c) for c in node.children))

    sharp = replace(sharp, objects=tuple(unsmooth(o) for o in sharp.objects))
    right, wrong = pair(root, "05_csg", "sharp-seams", render(scene("lesson5/smooth_blend")), render(sharp))
    differ = changed(right, wrong)
    figures.append(f"lesson 5: without smoothing, {differ} pixels change (the seams)")
    figures += beyond_the_seed(root)
    return figures


def beyond_the_seed(root: Path) -> list[str]:
    """Lesson 6's pairs: the twist undivided, the repeat's own cell only, no AO, no AA."""
    import numpy as np

    from ..compile import scene_root
    from .exercises.lesson6 import repeat_point
    from .mine import learner_sdf

    figures = []
    folder = "06_beyond_the_seed"
    # The twist not divided by its bound: rays pass through the box (they miss it, or stop on a farther layer).
    twist = scene("stress/twist_bound")
    naive = replace(twist, objects=tuple(replace(o, divide=False) for o in twist.objects))
    right, wrong = pair(root, folder, "twist-undivided", render(twist), render(naive))
    hit = right[..., 3] > 0.5
    through = hit & ((wrong[..., 3] < 0.5) | (wrong[..., 4] > right[..., 4] + 0.01))
    figures.append(f"lesson 6: the twist undivided, {int(through.sum())} of {int(hit.sum())} rays that meet the box "
                   "pass through it")

    # A repeat evaluated in the point's own cell only, with its child off the cell's centre.
    grid = scene("gallery/repeat")
    one_cell = learner_sdf(scene_root(grid), lambda name: repeat_point if name == "repeat_point" else None)
    right, wrong = pair(root, folder, "repeat-own-cell", render(grid), render(grid, parts=Parts(sdf=one_cell)))
    differ = changed(right, wrong)
    figures.append(f"lesson 6: the repeat's own cell only, with the child off its centre: {differ} pixels change")

    # Ambient occlusion off, then on.
    occluded = scene("lesson6/repeat_occlusion")
    right, wrong = pair(root, folder, "no-occlusion", render(occluded),
                        render(replace(occluded, render=replace(occluded.render, ambient_occlusion=None))))
    darker = (wrong[..., :3] - right[..., :3]).max(axis=2)
    figures.append(f"lesson 6: ambient occlusion darkens {int((darker > 1 / 255).sum())} pixels, by up to "
                   f"{darker.max():.3f}")

    # Anti-aliasing: the same edges at 1 and at 3 x 3 rays a pixel, enlarged 4 times.
    right = frame_array(render(scene("lesson6/antialias")))
    wrong = frame_array(render(scene("lesson6/antialias", samples=1)))
    crop = (slice(34, 74), slice(66, 116))  # the sphere's right side and the box's top left corner
    image = np.concatenate([srgb_encode(wrong[crop][..., :3]), srgb_encode(right[crop][..., :3])], axis=1)
    image = image.repeat(4, axis=0).repeat(4, axis=1)
    write_pixels(image, root / folder / "images" / "edge-before-after.png", ("R", "G", "B"))
    differ = changed(right, wrong)
    figures.append(f"lesson 6: 3 x 3 rays a pixel change {differ} pixels, all on the edges")
    return figures
