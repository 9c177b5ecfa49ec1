"""The lessons' diagrams, drawn by matplotlib from the project's own SDFs and functions.

    draw(folder_of_lessons)   ->  0N_*/images/diagram-*.png, one list per lesson

Each diagram is a function of one lesson; nothing is drawn by hand: the circles along the
ray are march.march's steps, the fields are sdf.py's nodes, the stencil and the penumbra
are light.py's, the mirror is reflect.reflect, the curves are csg.py's operators, lesson 6's fields are
shapes.py's and operators.py's nodes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

from .. import csg, light, reflect
from ..compile import compile_distance
from ..csg import Union
from ..sdf import Box, Plane, Sphere, Torus

DPI = 100
GRID = 161


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _field(f: Callable[[float, float, float], float], extent=(-2.0, 2.0, -1.5, 1.5), plane: str = "xy"):
    """The SDF on a grid of the plane z = 0 (or y = 0 with plane "xz"): (xs, ys, values)."""
    import numpy as np

    xs = np.linspace(extent[0], extent[1], GRID)
    ys = np.linspace(extent[2], extent[3], GRID)
    values = np.array([[f(x, y, 0.0) if plane == "xy" else f(x, 0.0, y) for x in xs] for y in ys])
    return xs, ys, values


def _contours(ax, xs, ys, values, title: str, levels=None) -> None:
    import numpy as np

    limit = min(float(np.abs(values).max()), 2.0)
    ax.imshow(np.clip(values, -limit, limit), extent=(xs[0], xs[-1], ys[0], ys[-1]), origin="lower", cmap="RdBu_r",
              vmin=-limit, vmax=limit)
    ax.contour(xs, ys, values, levels=levels if levels is not None else np.arange(-2.0, 4.01, 0.25),
               colors="k", linewidths=0.5)
    ax.contour(xs, ys, values, levels=[0.0], colors="k", linewidths=2.0)
    ax.set_title(title, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_aspect("equal")


def _fields(path: Path, panels, title: str, plane: str = "xy") -> Path:
    """A row of fields, one panel per (title, sdf), contoured, in the plane z = 0 (or y = 0)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(2.5 * len(panels) + 0.5, 2.7))
    for ax, (name, f) in zip(axes, panels, strict=True):
        xs, ys, values = _field(f, plane=plane)
        _contours(ax, xs, ys, values, name)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, metadata={"Software": None})
    _pyplot().close(fig)
    return path


# --- lesson 1 ------------------------------------------------------------------------------

def unbounding_circles(path: Path) -> Path:
    """One ray of a march in the plane z = 0: at each point, the circle of radius f(p), which
    no surface enters, and the step to its edge."""
    from ..march import march

    plt = _pyplot()
    scene = Union(children=(Sphere(center=(1.2, 0.35, 0.0), radius=0.5),
                            Box(center=(-0.2, -0.9, 0.0), half_size=(0.5, 0.35, 0.5))))
    f = compile_distance(scene)
    xs, ys, values = _field(f, (-2.2, 2.2, -1.6, 1.6))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    _contours(ax, xs, ys, values, "", levels=[])
    eye, d = (-2.0, -0.42, 0.0), (1.0, 0.16, 0.0)
    n = math.hypot(*d)
    d = tuple(c / n for c in d)
    t_hit, steps, _ = march(f, eye, d, 64, 1e-3, 20.0)
    t, tiny = 0.0, 0
    for _ in range(steps):
        p = (eye[0] + t * d[0], eye[1] + t * d[1])
        r = f(p[0], p[1], 0.0)
        ax.add_patch(plt.Circle(p, r, fill=False, color="#333", linewidth=0.8))
        ax.plot(*p, "o", color="#d62", markersize=3)
        tiny += r < 0.03  # smaller than a dot at this scale
        t += r
    ax.annotate("", xy=(eye[0] + t_hit * d[0], eye[1] + t_hit * d[1]), xytext=eye[:2],
                arrowprops={"arrowstyle": "->", "color": "#d62"})
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    seen = f"; the last {tiny} too small to see" if tiny else ""
    ax.set_title(f"One ray, marched: {steps} steps, each as long as the distance f(p)\nto the nearest surface "
                 f"(its circle{seen})", fontsize=9)
    return _save(fig, path)


# --- lesson 2 ------------------------------------------------------------------------------

def primitive_fields(path: Path) -> Path:
    torus = Torus(center=(0.0, 0.0, 0.0), major_radius=0.9, minor_radius=0.3, axis="z")
    panels = (("sphere: |p - c| - r", Sphere(center=(0.0, 0.0, 0.0), radius=0.8)),
              ("box: exact, inside too", Box(center=(0.0, 0.0, 0.0), half_size=(0.9, 0.5, 0.5))),
              ("plane: p . n + d", Plane(normal=(0.3, 1.0, 0.0), offset=0.2)),
              ("torus (axis z): the ring, z = 0", torus))
    return _fields(path, [(name, compile_distance(node)) for name, node in panels],
                   "Each primitive's field in a slice: red outside, blue inside, the surface in bold; "
                   "contours every 0.25")


def implicit_torus(path: Path) -> Path:
    """The seed's raw f, the corrected f / |grad f| (a bound) and the exact distance."""

    def raw(x, y, z):  # the seed's formula, axis y: (sqrt(x^2 + z^2) - r1)^2 + y^2 - r2^2
        ring = math.sqrt(x * x + z * z) - 0.9
        return ring * ring + y * y - 0.09

    def torus(formula: str):
        return compile_distance(Torus(center=(0.0, 0.0, 0.0), major_radius=0.9, minor_radius=0.3, axis="y",
                                      formula=formula))

    return _fields(path, (("the seed's raw f: not a distance", raw), ("f / |grad f|: a bound", torus("implicit")),
                          ("the exact distance", torus("exact"))),
                   "The torus in the slice y = 0, contours every 0.25: the raw field's contours crowd (it grows "
                   "like s²); the bound's lie inside the exact ones", plane="xz")


# --- lesson 3 ------------------------------------------------------------------------------

def stencil(path: Path) -> Path:
    """The central-difference stencil at a point of a circle, and the normal it gives."""
    plt = _pyplot()
    f = compile_distance(Sphere(center=(0.0, 0.0, 0.0), radius=1.0))
    xs, ys, values = _field(f, (-0.2, 1.5, -0.2, 1.3))
    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    _contours(ax, xs, ys, values, "", levels=[-0.2, -0.1, 0.1, 0.2, 0.3])
    p = (math.cos(0.6), math.sin(0.6), 0.0)
    h = 0.15
    for k, (dx, dy) in enumerate(((h, 0), (-h, 0), (0, h), (0, -h))):
        q = (p[0] + dx, p[1] + dy)
        ax.plot(*q, "s", color="#26a", markersize=5)
        ax.annotate(f"f = {f(q[0], q[1], 0.0):+.3f}", q, textcoords="offset points", xytext=(6, 4 - 12 * (k % 2)),
                    fontsize=7)
    n = light.estimate_normal(f, p, h, (0.0, 0.0, 1.0))
    ax.plot(*p[:2], "o", color="#d62")
    ax.annotate("", xy=(p[0] + 0.45 * n[0], p[1] + 0.45 * n[1]), xytext=p[:2],
                arrowprops={"arrowstyle": "->", "color": "#d62", "linewidth": 2})
    ax.set_title(f"light.estimate_normal: f at p +- h on each axis (h = {h}), n = normalize(differences)",
                 fontsize=8)
    return _save(fig, path)


def _world():
    return compile_distance(Union(children=(Plane(normal=(0.0, 1.0, 0.0), offset=0.0),
                                            Sphere(center=(0.0, 1.0, 0.0), radius=0.5))))


def acne(path: Path) -> Path:
    """Shadow rays from hit points a hair below the floor: started on the surface every one is
    shadowed; started at p + delta n none is."""
    import numpy as np

    plt = _pyplot()
    f = _world()
    xs = np.linspace(1.0, 3.0, 200)
    rng = np.random.default_rng(4)
    below = -rng.uniform(0.0, 1e-4, xs.size)  # a hit stops within epsilon, on either side
    l, delta = (0.0, 1.0, 0.0), 4e-4
    on = [light.hard_shadow(f, (x, y, 0.0), (0.0, 1.0, 0.0), l, 100.0, 1e-12, 64) for x, y in zip(xs, below,
                                                                                                  strict=True)]
    off = [light.hard_shadow(f, (x, y, 0.0), (0.0, 1.0, 0.0), l, 100.0, delta, 64) for x, y in zip(xs, below,
                                                                                                   strict=True)]
    fig, ax = plt.subplots(figsize=(6.4, 2.4))
    ax.plot(xs, off, label="from p + delta n (light.hard_shadow)", color="#26a", linewidth=2)
    ax.plot(xs, on, label="delta = 0, from p itself: shadow acne", color="#d62", linestyle="--", marker=".",
            markersize=2, linewidth=0.5)
    ax.set_ylim(-0.1, 1.1)
    ax.set_xlabel("x along a lit floor (hit points up to 1e-4 below it)", fontsize=8)
    ax.set_ylabel("S", fontsize=8)
    ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    return _save(fig, path)


def penumbra(path: Path) -> Path:
    """The soft shadow across the edge of a sphere's shadow, for three k."""
    import numpy as np

    plt = _pyplot()
    f = _world()
    xs = np.linspace(0.0, 1.2, 241)
    fig, ax = plt.subplots(figsize=(6.4, 2.6))
    for k in (4.0, 16.0, 64.0):
        s = [light.soft_shadow(f, (x, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), 100.0, 4e-4, 256, k) for x in xs]
        ax.plot(xs, s, label=f"k = {k:g}")
    hard = [light.hard_shadow(f, (x, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), 100.0, 4e-4, 256) for x in xs]
    ax.plot(xs, hard, color="k", linestyle=":", label="hard")
    ax.axvline(0.5, color="#999", linewidth=0.5)
    ax.set_xlabel("x on the floor, under a sphere of radius 0.5 lit from straight above", fontsize=8)
    ax.set_ylabel("S", fontsize=8)
    ax.legend(fontsize=7)
    ax.set_title("light.soft_shadow: S = min(k d / t) widens the shadow's edge; a larger k is sharper",
                 fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


# --- lesson 4 ------------------------------------------------------------------------------

def mirror(path: Path) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.0, 3.2))
    n = (0.0, 1.0, 0.0)
    d = (0.8, -0.6, 0.0)
    r = reflect.reflect(d, n)
    k = d[0] * n[0] + d[1] * n[1]
    ax.plot([-1.4, 1.4], [0, 0], color="#555", linewidth=3)
    arrow = {"arrowstyle": "->", "linewidth": 2}
    ax.annotate("", xy=(0, 0), xytext=(-d[0], -d[1]), arrowprops={**arrow, "color": "#26a"})
    ax.annotate("", xy=(r[0], r[1]), xytext=(0, 0), arrowprops={**arrow, "color": "#d62"})
    ax.annotate("", xy=(n[0] * 0.8, n[1] * 0.8), xytext=(0, 0), arrowprops={**arrow, "color": "k"})
    ax.annotate("", xy=(-d[0], -d[1] - 2 * k * n[1]), xytext=(-d[0], -d[1]),
                arrowprops={"arrowstyle": "->", "color": "#999", "linestyle": "--"})
    ax.text(-d[0] / 2 - 0.25, -d[1] / 2, "d", color="#26a")
    ax.text(r[0] / 2 + 0.05, r[1] / 2, "r = d - 2 (d.n) n", color="#d62", fontsize=8)
    ax.text(0.05, 0.75, "n")
    ax.text(-d[0] + 0.05, 0.0, "-2 (d.n) n", color="#777", fontsize=7)
    ax.set_xlim(-1.5, 1.5)
    ax.set_ylim(-0.3, 1.1)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("reflect.reflect: the part of d along n is turned round", fontsize=8)
    return _save(fig, path)


# --- lesson 5 ------------------------------------------------------------------------------

def csg_curves(path: Path) -> Path:
    import numpy as np

    plt = _pyplot()
    xs = np.linspace(-2.0, 2.0, 401)
    a = np.abs(xs + 0.5) - 0.6
    b = np.abs(xs - 0.5) - 0.6
    fig, ax = plt.subplots(figsize=(6.4, 2.8))
    ax.plot(xs, a, color="#aaa", label="a")
    ax.plot(xs, b, color="#ccc", linestyle="--", label="b")
    ax.plot(xs, [csg.union(u, v) for u, v in zip(a, b, strict=True)], label="min(a, b): union", linewidth=2)
    ax.plot(xs, [csg.intersection(u, v) for u, v in zip(a, b, strict=True)], label="max(a, b): intersection")
    ax.plot(xs, [csg.smooth_union(u, v, 0.5) for u, v in zip(a, b, strict=True)], label="smin(a, b), k = 0.5")
    ax.axhline(0.0, color="k", linewidth=0.5)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Two 1D distances and csg.py's operators: smin dips k / 4 below min where a = b", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def csg_fields(path: Path) -> Path:
    a = compile_distance(Sphere(center=(-0.4, 0.0, 0.0), radius=0.8))
    b = compile_distance(Box(center=(0.5, 0.0, 0.0), half_size=(0.6, 0.6, 0.6)))
    kinds = (("union: min(a, b)", lambda x, y, z: csg.union(a(x, y, z), b(x, y, z))),
             ("intersection: max(a, b)", lambda x, y, z: csg.intersection(a(x, y, z), b(x, y, z))),
             ("difference: max(a, -b)", lambda x, y, z: csg.difference(a(x, y, z), b(x, y, z))),
             ("smooth union, k = 0.4", lambda x, y, z: csg.smooth_union(a(x, y, z), b(x, y, z), 0.4)))
    return _fields(path, kinds, "A sphere a and a box b combined, in the slice z = 0: max is only a bound inside "
                                "and near cut edges (its contours bend)")


def operator_fields(path: Path) -> Path:
    """Lesson 6's capsule, and round, onion and repeat on a box, in the slice z = 0."""
    from ..operators import Onion, Repeat, Round
    from ..shapes import Capsule

    box = Box(center=(0.0, 0.0, 0.0), half_size=(0.5, 0.3, 0.4))
    kinds = (("capsule: |p - a - h (b - a)| - r", compile_distance(Capsule(a=(-0.8, -0.4, 0.0), b=(0.7, 0.5, 0.0),
                                                                           radius=0.35))),
             ("round: d - r (r = 0.3)", compile_distance(Round(radius=0.3, children=(box,)))),
             ("onion: |d| - t (t = 0.1)", compile_distance(Onion(thickness=0.1, children=(box,)))),
             ("repeat (period 1.3 along x, limit 1)", compile_distance(Repeat(
                 period=(1.3, 0.0, 0.0), limit=(1, 0, 0), children=(Box(center=(0.0, 0.0, 0.0),
                                                                        half_size=(0.35, 0.3, 0.4)),)))))
    return _fields(path, kinds, "Lesson 6's shape and operators in the slice z = 0: round keeps the outside "
                                "contours of the box, onion doubles its surface, repeat copies it")


def twist_stretch(path: Path) -> Path:
    """The twist's stretch L(rho) against the two bounds beginners use instead."""
    import numpy as np

    from ..operators import shear_stretch

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.0), dpi=DPI)
    a = np.linspace(0.0, 4.0, 200)
    ax.plot(a, [shear_stretch(v) for v in a], linewidth=2, label="L = (a + sqrt(a² + 4)) / 2: the shear's stretch")
    ax.plot(a, np.hypot(1.0, a), linestyle="--", label="sqrt(1 + a²): too small, the march can overshoot")
    ax.plot(a, 1.0 + a, linestyle=":", label="1 + a: safe, but more steps")
    ax.set_xlabel("a = |k| rho: the turn rate times the radius from the axis", fontsize=8)
    ax.set_ylabel("stretch", fontsize=8)
    ax.legend(fontsize=7)
    ax.set_title("How much a twist stretches space at radius rho: the twist divides its child's distance by L",
                 fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


DIAGRAMS = {
    "01_marcher": (("diagram-circles.png", unbounding_circles),),
    "02_sdf": (("diagram-fields.png", primitive_fields), ("diagram-torus.png", implicit_torus)),
    "03_light_and_shadow": (("diagram-stencil.png", stencil), ("diagram-acne.png", acne),
                            ("diagram-penumbra.png", penumbra)),
    "04_reflection": (("diagram-reflect.png", mirror),),
    "05_csg": (("diagram-csg-curves.png", csg_curves), ("diagram-csg-fields.png", csg_fields)),
    "06_beyond_the_seed": (("diagram-operators.png", operator_fields), ("diagram-twist-stretch.png", twist_stretch)),
}


def draw(root: Path) -> list[Path]:
    """Every lesson's diagrams into root/0N_*/images/."""
    return [make(root / folder / "images" / name) for folder, items in DIAGRAMS.items() for name, make in items]
