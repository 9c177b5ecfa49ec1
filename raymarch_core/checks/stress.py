"""The stress suite: stiff and extreme cases, each with the check it must pass.

Each case is a scene in ``scenes/stress/`` (its header says what it stresses and
what is checked) and a check below.  ``raymarch stress`` renders every case with
every engine (reference float64, gl float32, gl float64), measures what the
table shows, and runs the checks:

* bad values: NaN anywhere, an infinity anywhere but in Z, or a Z that is not +inf
  on a miss (must be 0 for every case and engine);
* hit disagreement with the analytic ray caster (``analytic.py``);
* the largest |Z - t_true| on pixels both hit;
* the share of pixels whose primary ray ran out of steps.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..engines.registry import MARCHERS
from ..engines.registry import render as render_engine
from ..image import frame_array
from ..paths import STRESS
from ..render import Frame, view_of
from ..scene import Scene, load_scene
from .analytic import NoGroundTruth, ground_truth
from .compare import compare_frames

STRESS_DIR = STRESS
ENGINES = MARCHERS


@dataclass
class Run:
    """One case rendered by one engine, with what the checks need."""

    case: str
    engine: str
    scene: Scene
    frame: Frame
    seconds: float
    truth: list | None
    workers: int | None = None
    pixels: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.pixels = frame_array(self.frame)

    def z_slack(self) -> np.ndarray:
        """How far Z may sit beyond t_true by rounding alone: gl writes Z to a float32
        target (and gl-single also marches in float32)."""
        z = np.where(self.hit, self.pixels[..., 4], 0.0)
        relative = {"reference": 1e-12, "gl-double": 2e-7, "gl-single": 2e-6}[self.engine]
        return relative * np.maximum(z, 1.0)

    def again(self, scene: Scene) -> Frame:
        """Render a variant of the scene with the same engine."""
        return render_engine(scene, self.engine, self.workers)

    # --- what the table shows ----------------------------------------------------
    @property
    def hit(self) -> np.ndarray:
        return self.pixels[..., 3] > 0.5

    def bad_values(self) -> int:
        p = self.pixels
        bad = np.isnan(p).any(axis=2) | np.isinf(p[..., [0, 1, 2, 3, 5]]).any(axis=2)
        bad |= self.hit & ~np.isfinite(p[..., 4])
        bad |= ~self.hit & (p[..., 4] != math.inf)
        return int(bad.sum())

    def true_hit(self) -> np.ndarray | None:
        if self.truth is None:
            return None
        return np.array([t is not None for t in self.truth]).reshape(self.hit.shape)

    def true_t(self) -> np.ndarray:
        return np.array([math.inf if t is None else t.t for t in self.truth]).reshape(self.hit.shape)

    def hit_disagreement(self) -> float | None:
        truth = self.true_hit()
        return None if truth is None else float((truth != self.hit).mean())

    def depth_error(self) -> np.ndarray | None:
        """|Z - t_true| where both hit, NaN elsewhere."""
        truth = self.true_hit()
        if truth is None:
            return None
        both = truth & self.hit
        return np.where(both, np.abs(self.pixels[..., 4] - np.where(both, self.true_t(), 0.0)), np.nan)

    def max_depth_error(self) -> float | None:
        err = self.depth_error()
        if err is None or np.isnan(err).all():
            return None
        return float(np.nanmax(err))

    def out_of_steps(self) -> float:
        return float((~self.hit & (self.pixels[..., 5] >= self.scene.render.max_steps)).mean())

    def cosines(self) -> np.ndarray:
        """|d . n_true| per pixel (0 where the analytic caster has no normal)."""
        view = view_of(self.scene)
        out = np.zeros(self.hit.shape)
        for k, t in enumerate(self.truth):
            if t is not None and t.normal is not None:
                _, d = view.ray(k % view.width, k // view.width)
                out.flat[k] = abs(sum(d[i] * t.normal[i] for i in range(3)))
        return out


# --- the checks ----------------------------------------------------------------------

Result = tuple[bool, str]


def depth_bound(run: Run, min_cosine: float, only: np.ndarray | None = None) -> Result:
    """Sphere tracing stops within epsilon_hit of the surface, so along the ray
    0 <= t_true - Z <= epsilon_hit / |cos|: exact for a plane, to first order in
    epsilon on a curved surface (hence 1% of room), plus the rounding of Z."""
    r = run.scene.render
    err = run.depth_error()
    cos = run.cosines()
    mask = ~np.isnan(err) & (cos >= min_cosine)
    if only is not None:
        mask &= only
    if not mask.any():
        return False, "no pixel to check the depth on"
    z = np.where(mask, run.pixels[..., 4], 1.0)
    eps = r.epsilon * z if r.relative_epsilon else np.full(z.shape, r.epsilon)
    slack = run.z_slack()
    signed = np.where(mask, run.true_t(), 1.0) - z
    bound = 1.01 * eps / np.maximum(cos, min_cosine) + slack
    ok = (signed >= -slack) & (err <= bound)
    worst = float((err / bound)[mask].max())
    return bool(ok[mask].all()), f"depth within the epsilon bound on {int(mask.sum())} pixels (worst {worst:.2f} of it)"


def hits_match(run: Run, limit: float = 0.01, within: float = math.inf) -> Result:
    """The hit mask against the analytic one (only where the true hit is nearer than ``within``)."""
    consider = ~(run.true_hit() & (run.true_t() >= within))
    d = float(((run.true_hit() != run.hit) & consider).mean())
    where = "" if within == math.inf else f" (true hits nearer than {within:g})"
    return d <= limit, f"hit mask differs from analytic on {100 * d:.2f}%{where} (limit {100 * limit:g}%)"


def both(*results: Result) -> Result:
    return all(ok for ok, _ in results), "; ".join(text for _, text in results)


def images_match(reference: Frame, other: Frame, what: str) -> Result:
    """Within the parity tolerance (compare.py's float32 rule), for every engine."""
    c, _ = compare_frames(reference, other)
    return c.passed, (f"{what}: {100 * c.fraction_over:.2f}% over 1/255, {c.disagree_outside_band} "
                      "disagreeing outside the edge band")


def check_grazing(run: Run) -> Result:
    """Marching toward a plane at grazing angle a (from height h0), each step shrinks
    the height by the factor (1 - sin a): reaching epsilon takes
    n(a) = ln(epsilon / h0) / ln(1 - sin a) steps.  Every ray with n(a) well within
    max_steps must hit; those beyond it run out of steps, as the table shows."""
    r = run.scene.render
    h0 = run.scene.camera.position[1]
    sine = np.clip(run.cosines(), 1e-12, 1.0 - 1e-12)
    needed = math.log(r.epsilon / h0) / np.log(1.0 - sine)
    expected = run.true_hit() & (needed <= 0.9 * r.max_steps)
    missed = int((expected & ~run.hit).sum())
    return both((missed == 0, f"all {int(expected.sum())} rays needing under 90% of max_steps hit "
                              f"({missed} missed)"),
                depth_bound(run, math.sin(math.radians(3.0))))


def check_scaled(run: Run) -> Result:
    base = load_scene(STRESS_DIR / "scale_base.toml")
    base = base.with_render(width=run.scene.render.width, height=run.scene.render.height)
    return images_match(run.again(base), run.frame, "against scale_base")


def check_inside(run: Run) -> Result:
    ok = bool(run.hit.all() and (run.pixels[..., 4] == 0.0).all())
    return ok, "every pixel hits at t = 0" if ok else "some pixel did not hit at t = 0"


def check_implicit_torus(run: Run) -> Result:
    exact = Scene(run.scene.camera, run.scene.render, run.scene.lights, run.scene.materials,
                  tuple(replace(o, formula="exact") if getattr(o, "formula", "") == "implicit" else o
                        for o in run.scene.objects))
    return both(images_match(run.again(exact), run.frame, "against the exact torus"),
                hits_match(run))


def check_mirrors(run: Run) -> Result:
    top = float(run.pixels[..., :3].max())
    return top <= 1.0, f"brightest channel {top:.3f} (at most 1)"


def check_normals(run: Run) -> Result:
    n = 2.0 * run.pixels[..., :3] - 1.0
    length = np.linalg.norm(n, axis=2)
    unit = bool((np.abs(length - 1.0)[run.hit] < 1e-3).all())
    view = view_of(run.scene)
    truth = run.truth
    h, w = run.hit.shape
    angles = []
    for j in range(1, h - 1):
        for i in range(1, w - 1):
            t = truth[j * w + i]
            if t is None or t.normal is None or not run.hit[j, i]:
                continue
            around = [truth[(j + dj) * w + i + di] for dj in (-1, 0, 1) for di in (-1, 0, 1)]
            if any(a is None or a.normal is None or a.normal != t.normal or a.obj != t.obj for a in around):
                continue  # an edge, corner or seam is near: its normal is a blend
            c = float(np.clip(np.dot(n[j, i] / length[j, i], t.normal), -1.0, 1.0))
            angles.append(math.degrees(math.acos(c)))
    del view
    worst = max(angles) if angles else math.inf
    return both((unit, "every normal is a unit vector" if unit else "a normal is not a unit vector"),
                (worst < 1.0, f"face normals within {worst:.3f} degrees on {len(angles)} pixels"))


def check_along_up(run: Run) -> Result:
    warned = any("parallel" in w for w in run.scene.warnings)
    return both((warned, "the loader said it used a fallback up" if warned else "no fallback warning"),
                hits_match(run))


def check_soft_huge(run: Run) -> Result:
    hard = run.again(run.scene.with_render(shadows="hard"))
    return images_match(hard, run.frame, "against hard shadows")


def check_soft_tiny(run: Run) -> Result:
    hard = frame_array(run.again(run.scene.with_render(shadows="hard")))
    excess = float((run.pixels[..., :3] - hard[..., :3]).max())
    return excess <= 1e-6, f"never brighter than hard shadows (largest excess {excess:.1e})"


def check_one_step(run: Run) -> Result:
    ok = not run.hit.any()
    return ok, f"{int(run.hit.sum())} pixels hit; {100 * run.out_of_steps():.0f}% out of steps"


def check_epsilon_zero(run: Run) -> Result:
    truth = run.true_hit()
    hits = run.hit & truth
    z, t = np.where(hits, run.pixels[..., 4], 0.0), np.where(hits, run.true_t(), 0.0)
    ok = bool((z <= t + run.z_slack()).all()) and not (run.hit & ~truth).any()
    return ok, f"{int(run.hit.sum())} pixels hit, none beyond the surface" if ok else "a hit overshot the surface"


def check_turn_bound(run: Run, step: float = 0.005, grid: tuple[int, int] = (24, 18)) -> Result:
    """Twist's bound (operators.Turn): against fine steps on a grid of pixel rays, the march
    never ends beyond the first crossing nor misses one; the undivided twist does."""
    from ..compile import compile_distance, scene_root

    sign = compile_distance(scene_root(run.scene))
    view = view_of(run.scene)
    h, w = run.hit.shape
    pixels = [(i * w // grid[0], j * h // grid[1]) for j in range(grid[1]) for i in range(grid[0])]
    truth = {}
    far = 2.0 * math.dist(run.scene.camera.position, run.scene.camera.target)
    for i, j in pixels:
        o, d = view.ray(i, j)
        t = 0.0
        while t < far and sign(*(o[k] + t * d[k] for k in range(3))) > 0.0:
            t += step
        truth[(i, j)] = t if t < far else None

    def passed_through(pixels_of: np.ndarray) -> int:
        bad = 0
        for (i, j), t in truth.items():
            hit, z = pixels_of[j, i, 3] > 0.5, pixels_of[j, i, 4]
            bad += t is not None and (not hit or z > t + step + 1e-3)
        return bad

    divided = passed_through(run.pixels)
    naive = Scene(run.scene.camera, run.scene.render, run.scene.lights, run.scene.materials,
                  tuple(replace(o, divide=False) if hasattr(o, "divide") else o for o in run.scene.objects))
    undivided = passed_through(frame_array(run.again(naive)))
    found = sum(t is not None for t in truth.values())
    ok = divided == 0 and undivided > 0 and found >= len(truth) // 8
    return ok, (f"of {len(truth)} rays ({found} meet the surface), {divided} pass through it divided by L, "
                f"{undivided} undivided")


def nothing_else(run: Run) -> Result:
    return True, "no NaN or infinity (checked for every case)"


@dataclass(frozen=True)
class Case:
    name: str
    check: Callable[[Run], Result]
    float32_parity: bool = True
    """False where float32 cannot match the float64 image (see the case's scene)."""


CASES = [
    Case("grazing_plane", check_grazing),
    Case("thin_wall", hits_match),
    Case("far_object", lambda run: both(hits_match(run), depth_bound(run, 0.1)), float32_parity=False),
    Case("tiny_object", lambda run: both(hits_match(run), depth_bound(run, 0.1))),
    Case("scale_base", lambda run: both(hits_match(run, within=10.0), depth_bound(run, 0.1))),
    Case("scale_small", check_scaled),
    Case("scale_large", check_scaled),
    Case("camera_inside", check_inside),
    Case("implicit_torus", check_implicit_torus),
    Case("parallel_mirrors", check_mirrors),
    Case("box_corner_normals", check_normals),
    Case("csg_seams", check_normals),
    Case("camera_along_up", check_along_up),
    Case("vanishing_gradient", check_inside),
    Case("soft_k_huge", check_soft_huge),
    Case("soft_k_tiny", check_soft_tiny),
    Case("max_steps_1", check_one_step),
    Case("epsilon_0", check_epsilon_zero, float32_parity=False),
    Case("twist_bound", check_turn_bound),
]
CASE_NAMES = [c.name for c in CASES]


@dataclass
class Row:
    case: str
    engine: str
    bad: int
    hit_disagreement: float | None
    max_depth_error: float | None
    out_of_steps: float
    seconds: float
    passed: bool
    detail: str


def run_case(case: Case, engine: str, size: tuple[int, int] | None, workers: int | None = None) -> tuple[Row, Run]:
    scene = load_scene(STRESS_DIR / f"{case.name}.toml")
    if size:
        scene = scene.with_render(width=size[0], height=size[1])
    start = time.perf_counter()
    frame = render_engine(scene, engine, workers)
    seconds = time.perf_counter() - start
    try:
        truth = ground_truth(scene, view_of(scene))
    except NoGroundTruth:
        truth = None
    run = Run(case.name, engine, scene, frame, seconds, truth, workers)
    bad = run.bad_values()
    passed, detail = case.check(run)
    if bad:
        passed, detail = False, f"{bad} NaN/inf pixels; " + detail
    return Row(case.name, engine, bad, run.hit_disagreement(), run.max_depth_error(), run.out_of_steps(),
               seconds, passed, detail), run


def table(rows: list[Row]) -> str:
    lines = ["| case | engine | NaN/inf pixels | hit disagreement with analytic | max depth error | "
             "out of steps | time | check |",
             "|---|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        hits = "n/a" if r.hit_disagreement is None else f"{100 * r.hit_disagreement:.2f}%"
        depth = "n/a" if r.max_depth_error is None else f"{r.max_depth_error:.1e}"
        lines.append(f"| {r.case} | {r.engine} | {r.bad} | {hits} | {depth} | {100 * r.out_of_steps:.1f}% | "
                     f"{r.seconds:.3f} s | {'pass' if r.passed else 'FAIL'}: {r.detail} |")
    return "\n".join(lines)
