"""Reference against gl, pixel for pixel (the ``images`` and ``gl`` extras).

**The tolerance.** The reference computes in float64; the fast path in float32,
whose rounding (about 6e-8 relative) moves the hit points by roughly
``epsilon`` and the normals by about ``ulp(p) / normal_epsilon``.  That is far
below one 8-bit step, except where a tiny change flips a discrete outcome: a ray
grazing a silhouette hits in one engine and misses in the other, a shadow ray
grazing an occluder, a mirror ray grazing an edge.  Those pixels lie on edges.
So a comparison passes when:

* float32: every channel of the linear colour, clamped to [0, 1], is within
  1/255 of the reference on at least 99.9% of the pixels, and no pixel outside
  the 1-pixel edge band disagrees (colour beyond 1/255, or hit against miss);
* float64 (``--precision double``): outside the edge band every channel is within
  1e-5 and no hit disagrees.  (GLSL has no double ``pow``; the highlight's pow is
  taken in float32, about 1e-7 relative.)

**The edge band** is every pixel within one pixel of a discontinuity of the
reference: hit against miss (silhouettes); a colour jump of over 0.05 in a
channel to a neighbour; or a kink, a second difference |c(p-e) - 2 c(p) + c(p+e)|
of over 2/255 along a row, column or diagonal, which finds the faint edges too
(a shadow or silhouette seen in a mirror of reflectivity 0.15, a material seam).
With shading "steps", every change of the step count is an edge.  Depth is no
guide: on a receding floor it jumps from row to row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..image import frame_array, srgb_encode, write_pixels
from ..render import Frame

TOLERANCE = 1.0 / 255.0
PASS_FRACTION = 0.999
DOUBLE_TOLERANCE = 1e-5
EDGE_COLOUR_JUMP = 0.05
EDGE_CURVATURE = 2.0 / 255.0


def neighbours(a: np.ndarray):
    """The 8 shifted copies of a 2-D (or 2-D + channels) array, edges repeated."""
    pad = [(1, 1), (1, 1)] + [(0, 0)] * (a.ndim - 2)
    p = np.pad(a, pad, mode="edge")
    h, w = a.shape[:2]
    for dj in (-1, 0, 1):
        for di in (-1, 0, 1):
            if di or dj:
                yield p[1 + dj:1 + dj + h, 1 + di:1 + di + w]


def edge_band(ref: np.ndarray, steps_shading: bool = False) -> np.ndarray:
    """Pixels next to a discontinuity of the reference (see the module text)."""
    colour = np.clip(ref[..., :3], 0.0, 1.0)
    hit = ref[..., 3] > 0.5
    steps = ref[..., 5]
    edge = np.zeros(hit.shape, dtype=bool)
    pad = np.pad(colour, [(1, 1), (1, 1), (0, 0)], mode="edge")
    h, w = hit.shape
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        before = pad[1 - dj:1 - dj + h, 1 - di:1 - di + w]
        after = pad[1 + dj:1 + dj + h, 1 + di:1 + di + w]
        edge |= (np.abs(before - 2.0 * colour + after) > EDGE_CURVATURE).any(axis=2)
    for n_hit, n_colour, n_steps in zip(neighbours(hit), neighbours(colour), neighbours(steps), strict=True):
        edge |= n_hit != hit
        edge |= (np.abs(n_colour - colour) > EDGE_COLOUR_JUMP).any(axis=2)
        if steps_shading:
            edge |= n_steps != steps
    band = edge.copy()
    for n_edge in neighbours(edge):
        band |= n_edge
    return band


@dataclass
class Comparison:
    width: int
    height: int
    precision: str
    channel_max: tuple[float, float, float]
    channel_mean: tuple[float, float, float]
    fraction_over: float
    psnr: float
    hit_disagreements: int
    depth_mean: float
    depth_max: float
    band_pixels: int
    disagree_in_band: int
    disagree_outside_band: int
    max_outside_band: float
    reference_seconds: float = math.nan
    gl_seconds: float = math.nan

    @property
    def passed(self) -> bool:
        if self.precision == "double":
            return self.max_outside_band <= DOUBLE_TOLERANCE and self.disagree_outside_band == 0
        return self.pixels_over <= self.pixels_allowed and self.disagree_outside_band == 0

    @property
    def pixels_over(self) -> int:
        return round(self.fraction_over * self.width * self.height)

    @property
    def pixels_allowed(self) -> float:
        """0.1% of the pixels, and never less than one: at 8x6, 0.1% is a twentieth of a pixel."""
        return max(1.0, (1.0 - PASS_FRACTION) * self.width * self.height)

    def report(self) -> str:
        pixels = self.width * self.height
        rgb = "  ".join(f"{c} max {m:.2e} mean {a:.2e}" for c, m, a in zip("RGB", self.channel_max,
                                                                            self.channel_mean, strict=True))
        limit = f"{DOUBLE_TOLERANCE:g}" if self.precision == "double" else "1/255"
        lines = [
            f"size         {self.width}x{self.height}, gl in {self.precision} precision",
            f"colour       {rgb}",
            f"             {100 * self.fraction_over:.3f}% of pixels over 1/255, PSNR {self.psnr:.1f} dB",
            f"hits         {self.hit_disagreements} of {pixels} pixels hit in one engine and miss in the other",
            f"depth        |dZ| mean {self.depth_mean:.2e}, max {self.depth_max:.2e} on pixels both hit",
            f"where        {self.disagree_in_band} disagreeing pixels inside the 1-pixel edge band "
            f"({self.band_pixels} pixels), {self.disagree_outside_band} outside it "
            f"(max |diff| outside {self.max_outside_band:.2e}, limit {limit})",
        ]
        if not math.isnan(self.reference_seconds):
            ratio = self.reference_seconds / self.gl_seconds if self.gl_seconds > 0 else math.inf
            lines.append(f"time         reference {self.reference_seconds:.3f} s, gl {self.gl_seconds:.4f} s: "
                         f"gl is {ratio:,.0f}x faster")
        lines.append("result       " + ("PASS" if self.passed else "FAIL"))
        return "\n".join(lines)


def compare_frames(reference: Frame, gl: Frame, precision: str = "single",
                   steps_shading: bool = False) -> tuple[Comparison, np.ndarray]:
    """The figures, and the per-pixel disagreement (max channel |diff|, inf where hits differ)."""
    ref, fast = frame_array(reference), frame_array(gl)
    diff = np.abs(np.clip(fast[..., :3], 0, 1) - np.clip(ref[..., :3], 0, 1))
    worst = diff.max(axis=2)
    hit_ref, hit_gl = ref[..., 3] > 0.5, fast[..., 3] > 0.5
    mismatch = hit_ref != hit_gl
    both = hit_ref & hit_gl
    dz = np.abs(fast[..., 4][both] - ref[..., 4][both])
    limit = DOUBLE_TOLERANCE if precision == "double" else TOLERANCE
    disagree = (worst > limit) | mismatch
    band = edge_band(ref, steps_shading)
    mse = float((diff**2).mean())
    outside = np.where(band, 0.0, worst)
    comparison = Comparison(
        width=reference.width, height=reference.height, precision=precision,
        channel_max=tuple(float(v) for v in diff.reshape(-1, 3).max(axis=0)),
        channel_mean=tuple(float(v) for v in diff.reshape(-1, 3).mean(axis=0)),
        fraction_over=float(((worst > TOLERANCE) | mismatch).mean()),
        psnr=math.inf if mse == 0 else 10.0 * math.log10(1.0 / mse),
        hit_disagreements=int(mismatch.sum()),
        depth_mean=float(dz.mean()) if dz.size else 0.0,
        depth_max=float(dz.max()) if dz.size else 0.0,
        band_pixels=int(band.sum()),
        disagree_in_band=int((disagree & band).sum()),
        disagree_outside_band=int((disagree & ~band).sum()),
        max_outside_band=float(np.where(mismatch & ~band, np.inf, outside).max()),
    )
    return comparison, np.where(mismatch, np.inf, worst)


def heatmap(disagreement: np.ndarray, band: np.ndarray, limit: float) -> np.ndarray:
    """8-bit RGB: black where equal, red to yellow up to the limit and beyond, magenta where
    the hits differ; the edge band is tinted dark blue."""
    v = np.clip(np.where(np.isinf(disagreement), 0.0, disagreement) / limit, 0.0, 2.0) / 2.0
    image = np.stack([np.minimum(1.0, 2.0 * v), np.clip(2.0 * v - 1.0, 0.0, 1.0), np.zeros_like(v)], axis=2)
    image[band & (v == 0)] = (0.0, 0.0, 0.25)
    image[np.isinf(disagreement)] = (1.0, 0.0, 1.0)
    return np.round(image * 255).astype(np.uint8)


def write_comparison(reference: Frame, gl: Frame, disagreement: np.ndarray, folder: Path,
                     precision: str, steps_shading: bool = False) -> list[Path]:
    """reference.png, gl.png and diff.png (the heatmap) in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    limit = DOUBLE_TOLERANCE if precision == "double" else TOLERANCE
    band = edge_band(frame_array(reference), steps_shading)
    written = []
    for name, pixels in (("reference.png", srgb_encode(frame_array(reference)[..., :3])),
                         ("gl.png", srgb_encode(frame_array(gl)[..., :3])),
                         ("diff.png", heatmap(disagreement, band, limit))):
        written.append(write_pixels(pixels, folder / name, ("R", "G", "B")))
    return written
