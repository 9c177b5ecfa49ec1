"""The fast path: the generated shader, run by moderngl (the ``gl`` extra).

Headless by default: ``moderngl.create_standalone_context(backend="egl")`` needs
no display (Mesa llvmpipe on a machine without a GPU, the GPU where there is
one).  The fragment shader writes two float32 targets, read back as a
:class:`~raymarch_core.render.Frame` like the reference's: colour + hit, and
Z + steps.  Programs are cached by their source.
"""

from __future__ import annotations

import os
import re
import time
from array import array
from functools import lru_cache

from ..camera import sub_pixels
from ..render import Frame, view_of
from ..scene import Scene
from ..schema import printable
from ..vec import length, sub
from .glsl import VERTEX_SHADER, Generator, generate
from .glsl.tree import UnwritableNumber

FP64 = "GL_ARB_gpu_shader_fp64"
SYSTEM_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"


class GLUnavailableError(RuntimeError):
    """No usable OpenGL context (or no fp64 for double precision)."""


class GLLimitError(ValueError):
    """An image larger than the GL driver can draw: bad input for this engine (exit code 2)."""


def check_size(width: int, height: int, ctx=None) -> None:
    """Refuse, before drawing, a size past the driver's texture or viewport limits."""
    ctx = ctx or context()
    info = ctx.info
    side = int(info.get("GL_MAX_TEXTURE_SIZE", 0) or 0)
    viewport = info.get("GL_MAX_VIEWPORT_DIMS", (side, side)) or (side, side)
    most_w, most_h = min(side, int(viewport[0])), min(side, int(viewport[1]))
    if side and (width > most_w or height > most_h):
        raise GLLimitError(f"{width}x{height}: the gl engine's driver ({info['GL_RENDERER']}) draws at most "
                           f"{most_w}x{most_h} (GL_MAX_TEXTURE_SIZE, GL_MAX_VIEWPORT_DIMS); use a smaller "
                           "--size, or --engine reference")


class ShaderError(RuntimeError):
    """The driver refused the generated shader; the message shows the source around the error."""


def forked_from_a_context() -> bool:
    """Whether this process is a fork of one that opened the headless context: the copy's
    context has none of llvmpipe's threads, and drawing with it waits for them for ever."""
    return context.cache_info().currsize > 0 and _opened_in[0] != os.getpid()


_opened_in = [0]


@lru_cache(maxsize=1)
def context():
    _opened_in[0] = os.getpid()
    try:
        import moderngl
    except ImportError as err:
        raise GLUnavailableError(f"the gl engine needs moderngl: pip install 'raymarch-workbook[gl]' ({err})") from None
    try:
        return moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as err:
        raise GLUnavailableError(
            f"no OpenGL 3.3 context through EGL ({err}). On Debian/Ubuntu install the EGL and Mesa "
            f"libraries: sudo apt-get install {SYSTEM_PACKAGES}. The reference engine still works: "
            "--engine reference") from None


def renderer_name() -> str:
    info = context().info
    return f"{info['GL_RENDERER']} ({info['GL_VERSION']})"


_programs: dict[tuple[int, str], object] = {}


def program(source: str, ctx=None):
    """Compile (or fetch from the cache) the program for a fragment shader source, in the
    headless context or in ``ctx`` (the preview's window)."""
    ctx = ctx or context()
    key = (id(ctx), source)
    if key not in _programs:
        if "GL_ARB_gpu_shader_fp64" in source and FP64 not in ctx.extensions:
            name = f"{ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']})"
            raise GLUnavailableError(f"--precision double needs {FP64}, which {name} does not offer")
        try:
            _programs[key] = ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=source)
        except Exception as err:
            raise ShaderError(explain_compile_error(str(err), source)) from None
    return _programs[key]


def forget_programs() -> None:
    """Release every cached program (a long run over many scenes would keep them all)."""
    for prog in _programs.values():
        prog.release()
    _programs.clear()


def explain_compile_error(message: str, source: str, around: int = 3) -> str:
    """The driver's message, then the generated lines around each line it names."""
    lines = source.splitlines()
    shown = [message.strip(), ""]
    for number in sorted({int(n) for n in re.findall(r"\b0[:(](\d+)", message)}):
        for k in range(max(1, number - around), min(len(lines), number + around) + 1):
            shown.append(f"{'>>' if k == number else '  '} {k:4d} | {lines[k - 1]}")
        shown.append("")
    return "\n".join(shown)


def uniform_values(scene: Scene, width: int, height: int) -> dict:
    """The shader's uniforms for the scene at a size (a live page starts from the same)."""
    view = view_of(scene.with_render(width=width, height=height))
    r = scene.render
    return {
        "u_origin": view.origin, "u_right": view.right, "u_up": view.true_up, "u_forward": view.forward,
        "u_h": view.h, "u_aspect": view.aspect, "u_size": (float(width), float(height)),
        "u_focus": length(sub(scene.camera.target, scene.camera.position)),
        "u_background": r.background, "u_epsilon": r.epsilon, "u_max_distance": r.max_distance,
        "u_normal_epsilon": r.normal_epsilon, "u_soft_k": r.soft_shadow_k,
        "u_relaxation": r.relaxation,
        "u_jitter": (0.0, 0.0),  # the pixel's centre (a cached program keeps the last pass's offset)
    }


def set_uniform(prog, name: str, value) -> None:
    """Set one uniform, if the shader kept it: the compiler drops those it does not use (a
    scene with no objects reads no jitter)."""
    if name in prog:
        prog[name].value = value


def set_uniforms(prog, scene: Scene, width: int, height: int, extra: dict | None = None) -> None:
    values = uniform_values(scene, width, height)
    values.update(extra or {})
    for name, value in values.items():
        set_uniform(prog, name, value)


def render_gl(scene: Scene, precision: str = "single", generator: type[Generator] = Generator) -> Frame:
    """Render the scene on the GPU; the same channels as the reference.  ``generator``: a
    variant of the shader's assembly (the benchmarks' unspecialised baselines)."""
    import numpy as np

    from ..budget import check_render

    check_render(scene, "gl")  # before the compile: the shader's size, and the work
    ctx = context()
    width, height = scene.render.width, scene.render.height
    check_size(width, height, ctx)
    try:
        source = generate(scene, precision, generator)
    except UnwritableNumber as err:
        raise GLLimitError(f"{printable(scene.source)}: a number derived from the scene is past the gl engine's range "
                           f"({err}); use --engine reference") from None
    prog = program(source)
    try:
        colour = ctx.texture((width, height), 4, dtype="f4")
        aux = ctx.texture((width, height), 4, dtype="f4")
        fbo = ctx.framebuffer(color_attachments=[colour, aux])
    except Exception as err:
        raise GLLimitError(f"{width}x{height}: the GL driver could not make the float targets ({err}); "
                           "use a smaller --size, or --engine reference") from None
    vao = ctx.vertex_array(prog, [])
    try:
        set_uniforms(prog, scene, width, height, generator.uniforms(scene))
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        vao.render(vertices=3)
        data = array("f", bytes(4 * 6 * width * height))
        pixels = np.frombuffer(data, dtype=np.float32).reshape(height, width, 6)
        rgba = np.frombuffer(colour.read(), dtype=np.float32).reshape(height, width, 4)
        z_steps = np.frombuffer(aux.read(), dtype=np.float32).reshape(height, width, 4)
        pixels[..., :4] = rgba[::-1]  # the float32 read-back straight into the frame's buffer,
        pixels[..., 4:] = z_steps[::-1, :, :2]  # rows from the top
        coverage = None
        if scene.render.samples > 1:
            coverage = antialias(prog, vao, colour, pixels, scene.render.samples)
    finally:
        for thing in (vao, fbo, colour, aux):
            thing.release()
    return Frame(width, height, data, coverage)


def antialias(prog, vao, colour, pixels, n: int) -> array:
    """render_gl's anti-aliasing: one pass per sub-pixel offset of camera.sub_pixels (u_jitter),
    their colours averaged in linear light into ``pixels``, whose A, Z and steps stay the centre
    pass's (drawn already); returns the coverage, the share of the passes that hit."""
    import numpy as np

    height, width = pixels.shape[:2]
    total = np.zeros((height, width, 3))
    hits = np.zeros((height, width))
    offsets = sub_pixels(n)
    for du, dv in offsets:
        if du == 0.0 and dv == 0.0:
            rgba = pixels[..., :4]  # the centre pass
        else:
            set_uniform(prog, "u_jitter", (du, dv))
            vao.render(vertices=3)
            rgba = np.frombuffer(colour.read(), dtype=np.float32).reshape(height, width, 4)[::-1]
        total += rgba[..., :3]
        hits += rgba[..., 3]
    pixels[..., :3] = total / len(offsets)
    return array("d", (hits / len(offsets)).ravel())


def time_gl(scene: Scene, precision: str = "single", repeats: int = 1,
            generator: type[Generator] = Generator) -> tuple[Frame, float]:
    """Render (once to compile and warm up, then ``repeats`` times); the best time in seconds,
    read-back included."""
    frame = render_gl(scene, precision, generator)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        frame = render_gl(scene, precision, generator)
        best = min(best, time.perf_counter() - start)
    return frame, best


def frame_time(scene: Scene, precision: str = "single", repeats: int = 5,
               generator: type[Generator] = Generator) -> float:
    """Seconds to draw one frame at the scene's size (best of ``repeats``, after a warm-up),
    waiting for the GPU to finish but reading nothing back: the preview's cost."""
    ctx = context()
    prog = program(generate(scene, precision, generator))
    width, height = scene.render.width, scene.render.height
    check_size(width, height, ctx)
    targets = [ctx.texture((width, height), 4, dtype="f4") for _ in range(2)]
    fbo = ctx.framebuffer(color_attachments=targets)
    vao = ctx.vertex_array(prog, [])
    try:
        set_uniforms(prog, scene, width, height, generator.uniforms(scene))
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        best = float("inf")
        for k in range(repeats + 1):
            start = time.perf_counter()
            vao.render(vertices=3)
            ctx.finish()
            if k:
                best = min(best, time.perf_counter() - start)
        return best
    finally:
        for thing in (vao, fbo, *targets):
            thing.release()
