"""Image files, through OpenImageIO: PNG (8-bit sRGB) and EXR (float, linear).

This module needs the ``images`` extra (OpenImageIO and numpy); the marcher
itself does not, so it is imported only when a file is read or written.

Files are written to a temporary name beside the target and renamed into place,
so an interrupted or failed write never leaves a half-written image.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from .render import Frame

FORMATS = (".png", ".exr")


class ImageError(RuntimeError):
    pass


def _oiio():
    try:
        import OpenImageIO as oiio  # noqa: N813 - the name its documentation uses
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImageError(
            "writing images needs OpenImageIO: pip install 'raymarch-workbook[images]' "
            f"(import failed: {err})") from None
    return oiio


def frame_array(frame: Frame) -> np.ndarray:
    """The frame as a (height, width, 6) array over its own buffer (float64 from the
    reference, float32 from gl: no copy), top row first."""
    import numpy as np

    dtype = np.float32 if frame.data.typecode == "f" else np.float64
    return np.frombuffer(frame.data, dtype=dtype).reshape(frame.height, frame.width, 6)


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """Linear [0, 1] -> 8-bit sRGB (IEC 61966-2-1), clamped first."""
    import numpy as np

    c = np.clip(linear, 0.0, 1.0)
    encoded = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)
    return np.round(encoded * 255.0).astype(np.uint8)


def srgb_decode(encoded: np.ndarray) -> np.ndarray:
    """8-bit sRGB -> linear floats, the inverse of :func:`srgb_encode`."""
    import numpy as np

    c = encoded.astype(np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, np.power((c + 0.055) / 1.055, 2.4))


def check_output_path(path: str | Path, inputs: tuple[str | Path, ...] = (), option: str = "-o") -> Path:
    """Refuse an output image we cannot write, before any rendering starts (files.OutputError)."""
    from .files import check_output_file

    return check_output_file(path, FORMATS, inputs, option)


def write_frame(frame: Frame, path: str | Path) -> Path:
    """PNG: sRGB-encoded RGB.  EXR: float R G B A Z steps, linear, and coverage with
    anti-aliasing (render.samples > 1: the share of each pixel's rays that hit)."""
    path = check_output_path(path)
    pixels = frame_array(frame)
    if path.suffix.lower() == ".png":
        return write_pixels(srgb_encode(pixels[:, :, :3]), path, ("R", "G", "B"))
    import numpy as np

    from .render import CHANNELS

    if frame.coverage is None:
        return write_pixels(pixels.astype(np.float32), path, CHANNELS)
    coverage = np.asarray(frame.coverage, dtype=np.float32).reshape(frame.height, frame.width, 1)
    return write_pixels(np.concatenate([pixels.astype(np.float32), coverage], axis=2), path,
                        (*CHANNELS, "coverage"))


EXR_DATE = "2000:01:01 00:00:00"
"""The DateTime written into every EXR (OpenImageIO would write the clock's), so that the
same scene gives the same bytes whatever the run; SOURCE_DATE_EPOCH overrides it."""


def _date_time() -> str:
    import time

    epoch = os.environ.get("SOURCE_DATE_EPOCH", "")
    if epoch.isdigit():
        return time.strftime("%Y:%m:%d %H:%M:%S", time.gmtime(int(epoch)))
    return EXR_DATE


def write_pixels(pixels: np.ndarray, path: str | Path, channels: tuple[str, ...]) -> Path:
    """Write an (h, w, c) uint8 or float32 array atomically (see files.atomic_path)."""
    from .files import atomic_path, resolve_link

    oiio = _oiio()
    path = Path(path)
    height, width, nchannels = pixels.shape
    kind = oiio.UINT8 if pixels.dtype.name == "uint8" else oiio.FLOAT
    spec = oiio.ImageSpec(width, height, nchannels, kind)
    spec.channelnames = tuple(channels)
    if path.suffix.lower() == ".exr":
        spec.attribute("compression", "zip")
        spec.attribute("DateTime", _date_time())
    with atomic_path(path) as temporary:
        out = oiio.ImageOutput.create(str(temporary))
        if out is None:
            raise ImageError(f"{path}: OpenImageIO cannot write this format: {oiio.geterror()}")
        try:
            if not out.open(str(temporary), spec) or not out.write_image(pixels):
                raise ImageError(f"{path}: could not write it ({out.geterror()}); nothing was written")
        finally:
            out.close()
        _check_written(oiio, temporary, path)
    return resolve_link(path)


def _check_written(oiio, temporary: Path, path: Path) -> None:
    """Read the file back whole: a writer may report success on a file a full disk cut short
    (OpenEXR's does, once its last chunk fails at close)."""
    check = oiio.ImageInput.open(str(temporary))
    complete = check is not None and check.read_image() is not None
    problem = oiio.geterror() if check is None else check.geterror()
    if check is not None:
        check.close()
    if not complete:
        raise ImageError(f"{path}: could not write it (the file came out incomplete: {problem or 'unreadable'}; "
                         "is the disk full?); nothing was written")


def read_image(path: str | Path) -> tuple[np.ndarray, tuple[str, ...]]:
    """(pixels as an (h, w, c) array in the file's own type, channel names)."""
    oiio = _oiio()
    image = oiio.ImageInput.open(str(path))
    if image is None:
        raise ImageError(f"{path}: {oiio.geterror()}")
    try:
        spec = image.spec()
        pixels = image.read_image(spec.format)
        return pixels.reshape(spec.height, spec.width, spec.nchannels), tuple(spec.channelnames)
    finally:
        image.close()
