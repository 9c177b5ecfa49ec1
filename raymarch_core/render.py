"""The reference renderer: every lesson put together, one pixel at a time.

``make_shader(scene)`` compiles the scene and returns ray -> (R, G, B, A, Z, steps),
keeping only what the scene's shading needs: no normals for mask/depth/steps,
no materials for mask/depth/steps/normals, no shadow rays without lights or
with shadows = "none", no mirror loop without a reflective material.
``render(scene)`` runs it on every pixel, in parallel tiles of rows.

The debug shadings (all take the background on a miss, except "steps"):

    mask     1 where the primary ray hits
    depth    focus / (focus + t), focus = |target - position|: 1 at the eye, 1/2 at the target
    steps    steps / max_steps, on hits and misses alike
    flat     the material's colour
    normals  (n + 1) / 2
    lit      lesson 3's model, with lesson 4's mirrors
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import traceback
from array import array
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from math import inf

from . import along, escape
from .camera import View, make_view, sub_pixels
from .compile import compile_distance, compile_material, scene_root, used_materials
from .light import (
    ambient_occlusion,
    blinn_phong,
    estimate_normal,
    hard_shadow,
    lambert,
    lit,
    no_shadow,
    relaxed_shadow,
    soft_shadow,
    surface_offset,
)
from .march import HIT, march, march_enhanced, march_relaxed
from .nodes import SDF, Node
from .reflect import follow_mirrors, reflect
from .scene import Scene
from .vec import Vec3, length, sub

CHANNELS = ("R", "G", "B", "A", "Z", "steps")
Shader = Callable[[Vec3, Vec3], tuple[float, float, float, float, float, float]]
HitColour = Callable[[Vec3, Vec3, float, int], Vec3]


@dataclass(frozen=True)
class Frame:
    """A rendered image: 6 floats a pixel (CHANNELS), rows from the top, linear RGB, in one
    contiguous buffer: an array of doubles ("d") from the reference, of floats ("f") from gl,
    written to files as it is (image.frame_array views it without a copy)."""

    width: int
    height: int
    data: array
    coverage: array | None = None
    """With anti-aliasing (render.samples > 1): per pixel, the share of its rays that hit."""

    def pixel(self, i: int, j: int) -> tuple[float, ...]:
        k = (j * self.width + i) * len(CHANNELS)
        return tuple(self.data[k : k + len(CHANNELS)])

    def channel(self, name: str) -> list[float]:
        c = CHANNELS.index(name)
        return list(self.data[c :: len(CHANNELS)])


def view_of(scene: Scene, parts: Parts | None = None) -> View:
    if parts is not None and parts.view is not None:
        return parts.view(scene)
    cam, r = scene.camera, scene.render
    return make_view(cam.position, cam.target, cam.up, cam.fov, r.width, r.height)


@dataclass(frozen=True)
class Parts:
    """The lesson functions the renderer is built from.  The defaults are the reference's;
    ``raymarch lesson N --check`` swaps in a learner's to render with it (course/mine.py)."""

    view: Callable[[Scene], View] | None = None
    """None: the camera of camera.py (anything with ``ray(i, j)``, ``width`` and ``height``)."""
    sdf: SDF | None = None
    """None: the scene's own, compiled from its nodes."""
    march: Callable = march
    estimate_normal: Callable = estimate_normal
    lambert: Callable = lambert
    blinn_phong: Callable = blinn_phong
    hard_shadow: Callable = hard_shadow
    soft_shadow: Callable = soft_shadow
    relaxed_shadow: Callable | None = relaxed_shadow
    """Shadow rays with ``render.relaxation`` set; None: hard_shadow or soft_shadow even then."""
    reflect: Callable = reflect
    ambient_occlusion: Callable = ambient_occlusion
    sub_pixels: Callable[[int], list[tuple[float, float]]] = sub_pixels
    follow_mirrors: Callable | None = None
    """None: reflect.follow_mirrors with ``reflect`` above; else f(origin, d, t, march, surface,
    max_bounces, background) with march(o, d, path) -> (t, hit)."""
    plane_steps: bool = True
    """Step along the top-level half-spaces and boxes (along.py) where the lesson's march and
    shadows run; False: the lesson's loops themselves (``lesson --check`` draws with them)."""
    compile: Callable[[Node | None], SDF] = compile_distance
    """How the pieces of along.py's split are compiled (checks/cost.py counts them)."""
    shadow_along: Callable = along.shadow_along


REFERENCE = Parts()


def along_pieces(scene: Scene, parts: Parts) -> along.Pieces | None:
    """The scene's along.py split, compiled, where render steps along it: with the lesson's
    plain march and shadows, and not for the "steps" shading."""
    if not parts.plane_steps or (parts.sdf is not None and parts.compile is compile_distance):
        return None  # a learner's loops, or an SDF given whole
    if not along.applies(scene.render):
        return None
    pieces = along.split(scene)
    return None if pieces is None else pieces.compiled(parts.compile)


def marches_along(scene: Scene, parts: Parts) -> along.Pieces | None:
    """along_pieces where primary and bounce rays take them (with the lesson's own march)."""
    return along_pieces(scene, parts) if parts.march is march else None


def ray_marcher(scene: Scene, sdf: SDF, parts: Parts = REFERENCE) -> Callable[[Vec3, Vec3, float], tuple]:
    """march(origin, direction, path_before, reach=max_distance) with the scene's settings: the
    lesson's march (as far as ``reach``), or march_relaxed for over-relaxation or a relative
    epsilon (a miss once a checked sample's sphere reaches ``reach``)."""
    r = scene.render
    pieces = marches_along(scene, parts)
    if pieces is not None:
        return lambda o, d, before, reach=r.max_distance: along.march_along(
            pieces, o, d, r.max_steps, r.epsilon, reach)
    if parts.march is not march or (r.relaxation == 1.0 and not r.relative_epsilon and not r.enhanced_step):
        step = parts.march
        return lambda o, d, before, reach=r.max_distance: step(sdf, o, d, r.max_steps, r.epsilon, reach)
    if r.enhanced_step:
        return lambda o, d, before, reach=r.max_distance: march_enhanced(
            sdf, o, d, r.max_steps, r.epsilon, r.max_distance, r.relative_epsilon, before, reach)
    return lambda o, d, before, reach=r.max_distance: march_relaxed(
        sdf, o, d, r.max_steps, r.epsilon, r.max_distance, r.relative_epsilon, before, r.relaxation, reach)


def ray_escape(scene: Scene, parts: Parts = REFERENCE) -> escape.Plan | None:
    """Where primary and bounce rays may stop (escape.for_rays), unless they march along the
    scene's boxes and planes, which ends them there already (along.py)."""
    return None if marches_along(scene, parts) is not None else escape.for_rays(scene)


def primary_escape(scene: Scene, parts: Parts = REFERENCE) -> escape.Plan | None:
    """Where primary rays may stop (ray_escape); never with the "steps" shading, whose
    picture shows every step."""
    return None if scene.render.shading == "steps" else ray_escape(scene, parts)


def make_shader(scene: Scene, parts: Parts = REFERENCE) -> Shader:
    r = scene.render
    sdf = parts.sdf or compile_distance(scene_root(scene))
    steps_mode = r.shading == "steps"
    colour_of_hit = _hit_colour(scene, sdf, parts)
    bg = r.background
    march_ray = ray_marcher(scene, sdf, parts)
    way_out = primary_escape(scene, parts)

    def shader(origin: Vec3, d: Vec3) -> tuple[float, float, float, float, float, float]:
        if way_out is None:
            t, steps, status = march_ray(origin, d, 0.0)
        else:  # as far as it could still hit something (escape.py)
            t, steps, status = march_ray(origin, d, 0.0, escape.reach(way_out, origin, d, r))
        if status != HIT:
            if steps_mode:
                v = steps / r.max_steps
                return (v, v, v, 0.0, inf, float(steps))
            return (bg[0], bg[1], bg[2], 0.0, inf, float(steps))
        c = colour_of_hit(origin, d, t, steps)
        return (c[0], c[1], c[2], 1.0, t, float(steps))

    return shader


def _point(origin: Vec3, d: Vec3, t: float) -> Vec3:
    return (origin[0] + t * d[0], origin[1] + t * d[1], origin[2] + t * d[2])


def _hit_colour(scene: Scene, sdf: SDF, parts: Parts) -> HitColour:
    r = scene.render
    if r.shading == "mask":
        return lambda o, d, t, steps: (1.0, 1.0, 1.0)
    if r.shading == "depth":
        focus = length(sub(scene.camera.target, scene.camera.position))

        def depth(o: Vec3, d: Vec3, t: float, steps: int) -> Vec3:
            v = focus / (focus + t)
            return (v, v, v)

        return depth
    if r.shading == "steps":

        def steps_grey(o: Vec3, d: Vec3, t: float, steps: int) -> Vec3:
            v = steps / r.max_steps
            return (v, v, v)

        return steps_grey
    if r.shading == "flat":
        material_at = compile_material(scene_root(scene), scene)
        colours = [m.color for m in scene.materials]
        return lambda o, d, t, steps: colours[material_at(*_point(o, d, t))]
    if r.shading == "normals":

        def normal_colour(o: Vec3, d: Vec3, t: float, steps: int) -> Vec3:
            n = parts.estimate_normal(sdf, _point(o, d, t), r.normal_epsilon, (-d[0], -d[1], -d[2]))
            return (0.5 * (n[0] + 1.0), 0.5 * (n[1] + 1.0), 0.5 * (n[2] + 1.0))

        return normal_colour
    return _lit_colour(scene, sdf, parts)


def _lit_colour(scene: Scene, sdf: SDF, parts: Parts) -> HitColour:
    r = scene.render
    material_at = compile_material(scene_root(scene), scene)
    materials = scene.materials
    shadow = _shadow(scene, sdf, parts)
    ao = r.ambient_occlusion

    def surface(p: Vec3, d: Vec3, path: float) -> tuple[Vec3, float, Vec3, float]:
        delta = surface_offset(r.epsilon * path if r.relative_epsilon else r.epsilon, r.normal_epsilon)
        v = (-d[0], -d[1], -d[2])
        n = parts.estimate_normal(sdf, p, r.normal_epsilon, v)
        m = materials[material_at(*p)]
        occlusion = 1.0 if ao is None else parts.ambient_occlusion(sdf, p, n, ao.samples, ao.step, ao.strength)
        colour = lit(p, n, v, m.color, m.ambient, m.diffuse, m.specular, m.shininess,
                     scene.lights, shadow, delta, r.max_distance, parts.lambert, parts.blinn_phong, occlusion)
        return colour, m.reflectivity, n, delta

    if r.max_bounces == 0 or not any(materials[k].reflectivity > 0.0 for k in used_materials(scene)):
        return lambda o, d, t, steps: surface(_point(o, d, t), d, t)[0]

    march_on = ray_marcher(scene, sdf, parts)
    way_out = ray_escape(scene, parts)

    def march_hit(o: Vec3, d: Vec3, path: float) -> tuple[float, bool]:
        if way_out is None:
            t, _, status = march_on(o, d, path)
        else:  # as far as it could still hit something (escape.py)
            t, _, status = march_on(o, d, path, escape.reach(way_out, o, d, r))
        return t, status == HIT

    if parts.follow_mirrors is not None:
        return lambda o, d, t, steps: parts.follow_mirrors(o, d, t, march_hit, surface, r.max_bounces, r.background)
    return lambda o, d, t, steps: follow_mirrors(o, d, t, march_hit, surface, r.max_bounces, r.background,
                                                 parts.reflect)


def _shadow(scene: Scene, sdf: SDF, parts: Parts) -> Callable:
    """shadow(p, n, l, t_max, delta) with the scene's SDF and settings; the ray stops where it
    has left everything it could meet (escape.py), which leaves S unchanged."""
    r = scene.render
    if not scene.lights or r.shadows == "none":
        return no_shadow
    k = r.soft_shadow_k if r.shadows == "soft" else None
    pieces = along_pieces(scene, parts)
    if pieces is not None:
        shadow_along = parts.shadow_along

        def shadow(p, n, l, t_max, delta):
            return shadow_along(pieces, p, n, l, t_max, delta, r.max_steps, k)
    elif r.relaxation != 1.0 and parts.relaxed_shadow is not None:
        relaxed, omega = parts.relaxed_shadow, r.relaxation

        def shadow(p, n, l, t_max, delta):
            return relaxed(sdf, p, n, l, t_max, delta, r.max_steps, omega, k)
    elif k is None:
        hard = parts.hard_shadow

        def shadow(p, n, l, t_max, delta):
            return hard(sdf, p, n, l, t_max, delta, r.max_steps)
    else:
        soft = parts.soft_shadow

        def shadow(p, n, l, t_max, delta):
            return soft(sdf, p, n, l, t_max, delta, r.max_steps, k)

    way_out = shadow_escape(scene, parts)
    if way_out is None:
        return shadow

    def escaping(p: Vec3, n: Vec3, l: Vec3, t_max: float, delta: float) -> float:
        o = (p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2])  # where the ray starts
        return shadow(p, n, l, min(t_max, escape.t_escape(way_out, o, l, 0.25 * delta, k)), delta)

    return escaping


def shadow_escape(scene: Scene, parts: Parts = REFERENCE) -> escape.Plan | None:
    """Where shadow rays may stop (escape.plan), unless hard ones step along the scene's
    boxes and planes, which ends them there already (along.py)."""
    if scene.render.shadows == "hard" and along_pieces(scene, parts) is not None:
        return None
    return escape.plan(scene)


# --- the image loop, in parallel tiles -------------------------------------------

class WorkerError(RuntimeError):
    """A worker process failed (a bug: the scene was already shaded once in the parent).
    Its message carries the worker's traceback as text."""


class WorkerKilledError(WorkerError):
    """A worker process was killed by a signal from outside (the OOM killer's SIGKILL, a
    user's kill): not a bug, and said as such, with the signal's name."""


def _ended(conn, process) -> WorkerError:
    """Why a worker's pipe closed: its last words, or the signal that killed it."""
    process.join(timeout=2)
    code = process.exitcode
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return WorkerKilledError(f"a worker process was killed by {name}"
                            + (" (perhaps out of memory: the kernel's OOM killer sends SIGKILL)" if name == "SIGKILL"
                               else "") + "; nothing was written")
    return WorkerError(_last_words(conn))


_worker: tuple[Callable[[int, int], tuple[float, ...]], int, list[bytearray] | None] | None = None
"""The worker's pixel(i, j), the image width, and the rows of escape.clear_pixels (or None)."""


def _start_worker(scene: Scene, parts: Parts = REFERENCE) -> None:
    global _worker
    shader, view, n = make_shader(scene, parts), view_of(scene, parts), scene.render.samples
    if n > 1:
        offsets = parts.sub_pixels(n)

        def pixel(i: int, j: int) -> tuple[float, ...]:
            return antialiased(shader, view, i, j, offsets)
    else:

        def pixel(i: int, j: int) -> tuple[float, ...]:
            return shader(*view.ray(i, j))

    _worker = (pixel, view.width, _clear_rows(scene, view, parts))


def _clear_rows(scene: Scene, view: View, parts: Parts) -> list[bytearray] | None:
    """Where every ray of a pixel stops at its first sample (escape.clear_pixels), with the
    reference's march and camera: such pixels all look alike, and _render_rows copies one."""
    way_out = None if scene.render.shading == "steps" else escape.for_rays(scene)
    if parts is not REFERENCE or way_out is None:
        return None
    return escape.clear_pixels(way_out, view, scene.render.epsilon)


def _render_rows(rows: tuple[int, int]) -> tuple[int, array]:
    assert _worker is not None
    pixel, width, clear = _worker
    out = array("d")
    copy = None  # what every clear pixel shows: the first one's, rendered, if its rays missed
    for j in range(*rows):
        may_go_on = clear[j] if clear is not None else None
        for i in range(width):
            if may_go_on is None or may_go_on[i]:
                out.extend(pixel(i, j))
                continue
            if copy is None:
                copy = pixel(i, j)
                if copy[3] != 0.0:  # the camera is inside a surface: each ray hits at once, its own way
                    clear = may_go_on = None
            out.extend(copy)
    return rows[0], out


def antialiased(shader: Shader, view: View, i: int, j: int, offsets: list) -> tuple[float, ...]:
    """Pixel (i, j) with anti-aliasing: the mean colour of the rays at ``offsets`` (linear light),
    A, Z and steps of the ray through the centre (as without it), and the coverage, the share
    of the rays that hit: (R, G, B, A, Z, steps, coverage)."""
    centre = shader(*view.ray(i, j))
    r = g = b = hits = 0.0
    for du, dv in offsets:
        s = centre if du == 0.0 and dv == 0.0 else shader(*view.ray_at(i + 0.5 + du, j + 0.5 + dv))
        r, g, b, hits = r + s[0], g + s[1], b + s[2], hits + s[3]
    k = len(offsets)
    return (r / k, g / k, b / k, centre[3], centre[4], centre[5], hits / k)


def tiles(height: int, workers: int) -> list[tuple[int, int]]:
    """Bands of rows, small enough to balance the load and update the progress bar: up to 16
    rows, and the last quarter of the image in bands of 2, so that no worker waits long on
    another's last band (a band of a scene's busy middle can cost many times another's)."""
    band = max(1, min(16, height // (8 * workers) or 1))
    tail = height - height // 4 if workers > 1 else height
    bands = [(j, min(j + band, tail)) for j in range(0, tail, band)]
    return bands + [(j, min(j + 2, height)) for j in range(tail, height, 2)]


def render(scene: Scene, workers: int | None = None, progress: Callable[[int, int], None] | None = None,
           parts: Parts = REFERENCE, fork: bool = False) -> Frame:
    """Render every pixel; the same bits whatever ``workers`` is (default: all cores).
    Other ``parts`` than the reference's render in this process, or, with ``fork``, in
    this process and forked copies of it (which inherit the parts: a learner's functions
    cannot be sent to a worker), where the system can fork."""
    forked = fork and parts is not REFERENCE and hasattr(os, "fork")
    if parts is not REFERENCE and not forked:
        workers = 1
    width, height = scene.render.width, scene.render.height
    workers = workers or os.cpu_count() or 1
    bands = tiles(height, workers)
    done: dict[int, array] = {}
    finished = 0
    per_pixel = len(CHANNELS) + (scene.render.samples > 1)  # and the coverage, with anti-aliasing
    run = _forked_bands if forked and workers > 1 else _run_bands
    for start, data in run(scene, bands, workers, parts):
        done[start] = data
        finished += len(data) // per_pixel
        if progress:
            progress(finished, width * height)
    data = array("d")
    for start, _ in bands:
        data.extend(done[start])
    if per_pixel == len(CHANNELS):
        return Frame(width, height, data)
    n = len(CHANNELS)
    channels = array("d", bytes(8 * n * width * height))
    for k in range(n):
        channels[k::n] = data[k::per_pixel]
    return Frame(width, height, channels, data[n::per_pixel])


def _run_bands(scene: Scene, bands: list[tuple[int, int]], workers: int,
               parts: Parts = REFERENCE) -> Iterator[tuple[int, array]]:
    _start_worker(scene, parts)  # here first: a scene that cannot be shaded fails once, in this process
    if workers == 1 or len(bands) == 1:
        yield from map(_render_rows, bands)
        return
    yield from _pool(scene, bands, min(workers, len(bands)))


def _forked_bands(scene: Scene, bands: list[tuple[int, int]], workers: int,
                  parts: Parts) -> Iterator[tuple[int, array]]:
    """The bands shared among this process and ``workers - 1`` forked copies, every
    ``workers``-th band each.  A copy that fails leaves its bands to this process, which then
    raises the same error where it can be read (the grader names the learner's line)."""
    import tempfile

    _start_worker(scene, parts)
    children = []
    for k in range(1, workers):
        out = tempfile.TemporaryFile()  # noqa: SIM115 - read and closed below; a pipe would make the copy wait
        pid = os.fork()
        if pid == 0:  # the copy: its bands, as (start, length, doubles), then exit
            code = 0
            try:
                for start, data in map(_render_rows, bands[k::workers]):
                    out.write(array("q", (start, len(data))).tobytes() + data.tobytes())
                out.flush()
            except BaseException:  # reported by redoing the band in this process
                code = 1
            os._exit(code)
        children.append((pid, out, bands[k::workers]))
    try:
        yield from map(_render_rows, bands[0::workers])
    except BaseException:  # this process's bands failed: the copies' work is not wanted
        for pid, out, _ in children:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            out.close()
        raise
    for pid, out, mine in children:
        _, status = os.waitpid(pid, 0)
        out.seek(0)
        received = out.read()
        out.close()
        got = {}
        at = 0
        while at + 16 <= len(received):
            start, length = array("q", received[at:at + 16])
            at += 16
            got[start] = array("d", received[at:at + 8 * length])
            at += 8 * length
        for band in mine:
            yield (band[0], got[band[0]]) if band[0] in got and status == 0 else _render_rows(band)


# --- the worker processes ------------------------------------------------------------
# Not multiprocessing.Pool: it restarts a worker whose initializer fails, forever, and
# its terminate() can hang on a lock that a killed worker held.  Here each worker has
# its own pipe; the parent hands out one band at a time, and on any failure or
# interrupt it stops every worker and returns at once.

def _pool(scene: Scene, bands: list[tuple[int, int]], workers: int) -> Iterator[tuple[int, array]]:
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    context = multiprocessing.get_context(method)
    processes, idle = [], []
    owner: dict = {}
    try:
        with _signals_held():
            for _ in range(workers):
                mine, theirs = context.Pipe()
                process = context.Process(target=_work, args=(scene, theirs), daemon=True)
                process.start()
                theirs.close()
                processes.append(process)
                idle.append(mine)
                owner[mine] = process
        todo = list(reversed(bands))
        busy: dict = {}
        while todo or busy:
            while todo and idle:
                conn = idle.pop()
                try:
                    conn.send(todo.pop())
                except OSError:  # it ended already: its last words are still in the pipe
                    raise _ended(conn, owner[conn]) from None
                busy[conn] = True
            for conn in multiprocessing.connection.wait(list(busy)):
                try:
                    kind, payload = conn.recv()
                except (EOFError, OSError):
                    raise _ended(conn, owner[conn]) from None
                if kind == "error":
                    raise WorkerError(payload)
                del busy[conn]
                idle.append(conn)
                yield payload
    finally:
        _stop(processes)


def _last_words(conn) -> str:
    """What a worker that ended said before it did, if anything."""
    try:
        if conn.poll():
            kind, payload = conn.recv()
            if kind == "error":
                return payload
    except (EOFError, OSError):
        pass
    return "a worker process ended unexpectedly"


def _stop(processes: list) -> None:
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():  # pragma: no cover - a worker deaf to SIGTERM
            process.kill()
            process.join()


def _work(scene: Scene, conn) -> None:
    """A worker: shade the scene, then render each band it is sent until the pipe closes."""
    _quiet_signals()
    try:
        _start_worker(scene)
    except BaseException:
        conn.send(("error", f"a worker could not start:\n{traceback.format_exc()}"))
        return
    while True:
        try:
            rows = conn.recv()
        except (EOFError, OSError):
            return
        try:
            result = _render_rows(rows)
        except Exception:
            conn.send(("error", f"a worker failed on rows {rows[0]}..{rows[1] - 1}:\n{traceback.format_exc()}"))
            return
        conn.send(("rows", result))


def _quiet_signals() -> None:
    """In a worker: Ctrl-C is the parent's to handle (it stops the workers), SIGTERM simply
    ends the process, and so does the parent's death (Linux), so no orphan goes on computing."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # the parent held them while it started us
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover - no prctl
            pass


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM while the workers start: one that came now would reach a worker
    before it ignores it, or be lost.  Held (blocked), it waits; a worker starts with it
    blocked, sets its own handling and only then lets signals in, and the parent gets a
    held one as soon as the workers are started."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    held = {signal.SIGINT, signal.SIGTERM}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
