"""Where a scene's gl frame goes: the scene pass at 640x480 as the scene has it, and without its
ambient occlusion, without its shadows, without both, with the "depth" shading (the primary
march alone), and as the preview's still frame draws it (straight into the window's 8-bit
pixels, encoding them itself: preview.straight_source), each the median of --repeats draws
taken in turns; then the preview's display pass (the sRGB encode, and the text strip blended
over the top rows) for a whole frame and for a drag's smaller one scaled up.  The
differences are what each part costs.

    python benchmarks/gl_parts.py [--repeats 15] [--markdown FILE] lesson6/workshop lesson4/mirrors ...

Headless (EGL): Mesa llvmpipe on a machine without a GPU.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.engines.gl import context, renderer_name, set_uniforms  # noqa: E402
from raymarch_core.engines.glsl import VERTEX_SHADER, generate  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402

SIZE = (640, 480)


def timed(draws: dict, repeats: int) -> dict[str, float]:
    """Milliseconds per draw, the median of ``repeats``, the draws taken in turns."""
    ctx = context()
    for draw in draws.values():  # the first draw of a program compiles it
        draw()
        ctx.finish()
    times: dict[str, list[float]] = {name: [] for name in draws}
    for _ in range(repeats):
        for name, draw in draws.items():
            start = time.perf_counter()
            draw()
            ctx.finish()
            times[name].append(time.perf_counter() - start)
    return {name: 1000.0 * statistics.median(t) for name, t in times.items()}


def scene_parts(path: Path, repeats: int) -> dict[str, float]:
    ctx = context()
    scene = load_scene(path).with_render(width=SIZE[0], height=SIZE[1])
    r = scene.render
    variants = {"as it is": scene}
    if r.shading == "lit" and r.ambient_occlusion is not None:
        variants["no AO"] = scene.with_render(ambient_occlusion=None)
    if r.shading == "lit" and scene.lights and r.shadows != "none":
        variants["no shadows"] = scene.with_render(shadows="none")
        if "no AO" in variants:
            variants["neither"] = scene.with_render(ambient_occlusion=None, shadows="none")
    variants["depth (the primary march)"] = scene.with_render(shading="depth")
    colour, aux = ctx.texture(SIZE, 4, dtype="f4"), ctx.texture(SIZE, 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[colour, aux])
    draws = {}
    for name, variant in variants.items():
        prog = ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=generate(variant, "single"))
        set_uniforms(prog, variant, *SIZE)
        vao = ctx.vertex_array(prog, [])

        def draw(vao=vao) -> None:
            fbo.use()
            vao.render(vertices=3)

        draws[name] = draw
    from raymarch_core.course.preview import straight_source

    window = ctx.framebuffer(color_attachments=[ctx.renderbuffer(SIZE, 4)])
    straight = ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=straight_source(generate(scene, "single")))
    set_uniforms(straight, scene, *SIZE)
    straight_quad = ctx.vertex_array(straight, [])

    def draw_straight() -> None:
        window.use()
        straight_quad.render(vertices=3)

    draws["as it is, straight into an 8-bit target (the preview's still frame)"] = draw_straight
    return timed(draws, repeats)


def display_parts(repeats: int) -> dict[str, float]:
    """The preview's display programs, drawn into a window-sized target as its on_render does."""
    import moderngl

    from raymarch_core.course.preview import DISPLAY_FRAGMENT, DISPLAY_VERTEX, OVERLAY_FRAGMENT, SCALED, WHOLE

    ctx = context()
    image, strip = ctx.texture(SIZE, 4, dtype="f4"), ctx.texture((SIZE[0], 16), 4)
    window = ctx.framebuffer(color_attachments=[ctx.renderbuffer(SIZE, 4)])
    text = ctx.program(vertex_shader=DISPLAY_VERTEX, fragment_shader=OVERLAY_FRAGMENT)
    text_quad = ctx.vertex_array(text, [])
    draws = {}
    for name, read, part in (("display pass + text strip, whole frame", WHOLE, (1.0, 1.0)),
                             ("display pass + text strip, a drag's half-size frame", SCALED, (0.5, 0.5))):
        prog = ctx.program(vertex_shader=DISPLAY_VERTEX, fragment_shader=DISPLAY_FRAGMENT.replace("LINEAR", read))
        quad = ctx.vertex_array(prog, [])

        def draw(prog=prog, quad=quad, part=part) -> None:
            window.use()
            ctx.viewport = (0, 0, *SIZE)
            image.use(0)
            prog["image"], prog["weight"] = 0, 1.0
            if "part" in prog:
                prog["part"], prog["texel"] = part, (1.0 / SIZE[0], 1.0 / SIZE[1])
            quad.render(vertices=3)
            strip.use(1)
            text["overlay"], text["top"] = 1, SIZE[1]
            ctx.viewport = (0, SIZE[1] - 16, SIZE[0], 16)
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            text_quad.render(vertices=3)
            ctx.disable(moderngl.BLEND)

        draws[name] = draw
    return timed(draws, repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+", metavar="SCENE", help="e.g. lesson6/workshop")
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--markdown")
    args = parser.parse_args()
    lines = [f"Machine: {machine()}; GL: {renderer_name()}; {SIZE[0]}x{SIZE[1]}, float, median of "
             f"{args.repeats} draws taken in turns.", "", "| scene | part | ms |", "|---|---|---:|"]
    for name in args.scenes:
        for part, ms in scene_parts(ROOT / "scenes" / f"{name}.toml", args.repeats).items():
            lines.append(f"| {name} | {part} | {ms:.1f} |")
            print(lines[-1], flush=True)
    for part, ms in display_parts(args.repeats).items():
        lines.append(f"| (the preview) | {part} | {ms:.2f} |")
        print(lines[-1], flush=True)
    print("\n".join(lines[:2]))
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
