"""Tile the PNGs of a folder into one picture (for the README).

    python tools/contact_sheet.py out/ docs/images/lessons.png [--columns 4]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from raymarch_core.image import read_image, write_pixels


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder")
    parser.add_argument("output")
    parser.add_argument("--columns", type=int, default=4)
    args = parser.parse_args()
    images = [read_image(p)[0][..., :3] for p in sorted(Path(args.folder).rglob("*.png"))]
    h, w = images[0].shape[:2]
    rows = -(-len(images) // args.columns)
    sheet = np.zeros((rows * h, args.columns * w, 3), dtype=np.uint8)
    for k, image in enumerate(images):
        r, c = divmod(k, args.columns)
        sheet[r * h:(r + 1) * h, c * w:(c + 1) * w] = image[:h, :w]
    write_pixels(sheet, args.output, ("R", "G", "B"))


if __name__ == "__main__":
    main()
