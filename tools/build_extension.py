"""Build the Blender extension with Blender's own tool, and validate it with the same.

    python tools/build_extension.py [-o dist/] [--platforms linux-x64,windows-x64,...] [--split]

1. Downloads the manifold3d wheels for Blender's Python (CPython 3.11: Blender 4.2 up
   to, not including, 5.1) and each platform asked for (default: this machine's,
   linux-x64) into blender_addon/wheels/ (pip download; skipped when they are there).
   The version is the one the Blender suite is pinned to (constraints/blender.txt), so
   the zip ships what tests/blender ran with.
2. Lays out a staging folder: the add-on's files that run inside Blender (not
   headless.py, which runs the bpy module from a checkout), the wheels, the
   standard-library-only modules of raymarch_core as the subpackage ``raymarch_core``
   (the add-on reads scenes through the same code, copied by this script, never by
   hand), and the manifest with ``platforms`` and ``wheels`` set to exactly what is
   shipped.
3. Runs ``blender_ext.py build`` (shipped inside the bpy wheel) on it, one zip for all
   the platforms or, with --split, one per platform, then ``blender_ext.py validate``
   on each zip.

`make extension PLATFORMS=linux-x64,windows-x64,macos-arm64,macos-x64` makes them all.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ADDON = ROOT / "blender_addon"
CORE = ROOT / "raymarch_core"
VENDORED = ["__init__", "vec", "limits", "schema", "axes", "nodes", "spans", "sdf", "shapes", "operators", "transform",
            "cull", "csg", "node_types", "camera", "scene", "compile", "budget", "engines/__init__", "engines/mesh"]
"""The modules the add-on needs; all standard library only (tests/test_imports.py checks)."""
NOT_SHIPPED = {"headless.py", "README.md", "blender_manifest.toml"}
"""headless.py drives the bpy module from a checkout; it cannot run inside Blender."""
BLENDER_LOCK = ROOT / "constraints" / "blender.txt"
PLATFORMS = {
    # Blender's platform name: the wheel's platform tag on PyPI, as pip download asks for it
    "linux-x64": ("manylinux_2_27_x86_64.manylinux_2_28_x86_64", ["manylinux_2_28_x86_64"]),
    "windows-x64": ("win_amd64", ["win_amd64"]),
    "macos-arm64": ("macosx_11_0_arm64", ["macosx_11_0_arm64"]),
    "macos-x64": ("macosx_10_14_x86_64", ["macosx_10_14_x86_64"]),
}


def manifold3d_version(lock: Path = BLENDER_LOCK) -> str:
    """The manifold3d version pinned in the Blender environment's lock file."""
    for line in lock.read_text().splitlines():
        name, _, version = line.split("#", 1)[0].strip().partition("==")
        if name.lower() == "manifold3d" and version:
            return version
    raise SystemExit(f"build_extension: {lock} pins no manifold3d version (a line manifold3d==X.Y.Z)")


def manifest_text() -> str:
    return (ADDON / "blender_manifest.toml").read_text()


def blender_ext() -> Path:
    """Blender's extension tool, inside the bpy wheel of .venv-blender (or of $RAYMARCH_BLENDER_VENV, or
    the file $RAYMARCH_BLENDER_EXT)."""
    if os.environ.get("RAYMARCH_BLENDER_EXT"):
        return Path(os.environ["RAYMARCH_BLENDER_EXT"])
    venv = Path(os.environ.get("RAYMARCH_BLENDER_VENV") or ROOT / ".venv-blender")
    found = sorted(venv.glob("lib/python*/site-packages/bpy/*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not found:
        raise SystemExit("build_extension: Blender's blender_ext.py was not found: run `make blender-env` "
                         "(it ships inside the bpy wheel), or set RAYMARCH_BLENDER_EXT")
    return found[-1]


def wheel_for(platform: str) -> Path:
    """The manifold3d wheel for one platform, downloaded once."""
    folder = ADDON / "wheels"
    folder.mkdir(exist_ok=True)
    tag, asked = PLATFORMS[platform]
    version = manifold3d_version()
    pattern = f"manifold3d-{version}-cp311-cp311-*{tag.split('.')[0].split('_')[0]}*.whl"
    for existing in sorted(folder.glob(pattern)):
        if _fits(existing.name, platform):
            return existing
    command = [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--only-binary=:all:",
               "--python-version", "3.11", "--implementation", "cp", "-d", str(folder), f"manifold3d=={version}"]
    for name in asked:
        command += ["--platform", name]
    subprocess.run(command, check=True)
    for existing in sorted(folder.glob(f"manifold3d-{version}-*.whl")):
        if _fits(existing.name, platform):
            return existing
    raise SystemExit(f"build_extension: pip gave no manifold3d {version} wheel for {platform}")


def _fits(name: str, platform: str) -> bool:
    return {"linux-x64": "linux" in name and "x86_64" in name, "windows-x64": "win_amd64" in name,
            "macos-arm64": "macosx" in name and "arm64" in name,
            "macos-x64": "macosx" in name and "x86_64" in name}[platform]


def stage(folder: Path, platforms: list[str]) -> None:
    """The extension's source folder, as blender_ext.py build expects it."""
    for path in sorted(ADDON.rglob("*")):
        rel = path.relative_to(ADDON)
        if path.is_dir() or "__pycache__" in rel.parts or rel.parts[0] == "wheels" or rel.name in NOT_SHIPPED:
            continue
        target = folder / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(path, target)
    for name in VENDORED:
        target = folder / "raymarch_core" / f"{name}.py"
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(CORE / f"{name}.py", target)
    (folder / "wheels").mkdir()
    wheels = []
    for platform in platforms:
        wheel = wheel_for(platform)
        shutil.copy2(wheel, folder / "wheels" / wheel.name)
        wheels.append(f"./wheels/{wheel.name}")
    text = manifest_text()
    listed = "".join(f'  "{w}",\n' for w in wheels)
    text = re.sub(r"(?ms)^wheels = \[.*?^\]\n", f"wheels = [\n{listed}]\n", text)
    text = re.sub(r"(?m)^platforms = \[.*\]\n", "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]\n",
                  text)
    (folder / "blender_manifest.toml").write_text(text)


def build(out: Path, platforms: list[str], split: bool = False) -> list[Path]:
    unknown = [p for p in platforms if p not in PLATFORMS]
    if unknown:
        raise SystemExit(f"build_extension: unknown platform {unknown[0]}: expected {', '.join(PLATFORMS)}")
    info = tomllib.loads(manifest_text())
    tool = blender_ext()
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        source = Path(scratch) / info["id"]
        source.mkdir()
        stage(source, platforms)
        built = Path(scratch) / "built"
        built.mkdir()
        command = [sys.executable, str(tool), "build", "--source-dir", str(source), "--output-dir", str(built)]
        subprocess.run(command + (["--split-platforms"] if split else []), check=True, stdout=subprocess.DEVNULL)
        made = []
        for archive in sorted(built.glob("*.zip")):
            subprocess.run([sys.executable, str(tool), "validate", str(archive)], check=True)
            target = out / archive.name
            shutil.move(archive, target)
            made.append(target)
    return made


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--out", default=str(ROOT / "dist"), help="output folder (default dist/)")
    parser.add_argument("--platforms", default="linux-x64",
                        help=f"comma-separated, of {', '.join(PLATFORMS)} (default linux-x64)")
    parser.add_argument("--split", action="store_true", help="one zip per platform")
    args = parser.parse_args()
    for path in build(Path(args.out), [p for p in args.platforms.split(",") if p], args.split):
        print(path)


if __name__ == "__main__":
    main()
