"""Output files: checked before the work, written atomically, and accounted for.

Every command that writes checks each output path before it starts
(:func:`check_output_file`, :func:`check_output_dir`), so a bad path is found in
a second, not after a long render.  Files are written to a temporary name in the
same folder and renamed into place (:func:`atomic_path`), so an interrupted or
failed write leaves nothing half-written.  Each finished file is recorded in
:data:`WRITTEN`, so that after an interrupt a command can say exactly what it
kept.

An output path that is a symbolic link is written through: the file the link
points to is replaced, and the link stays.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

from .schema import printable

WRITTEN: list[Path] = []
"""Every file finished by this process, in order (an interrupted command reports them)."""


class OutputError(ValueError):
    """An output path that cannot be written: reported in one line, exit code 2, nothing written."""


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def temporary_name(path: Path) -> Path:
    return path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")


def resolve_link(path: Path) -> Path:
    """A symbolic link is written through: the path it points to."""
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def check_output_file(path: str | Path, suffixes: Iterable[str] = (), inputs: Iterable[str | Path] = (),
                      option: str = "-o") -> Path:
    """Refuse, before any work, an output file we could not write: the wrong suffix, a missing
    or read-only folder, a directory, a name too long for its temporary twin, or an input."""
    shown = Path(path)
    path = resolve_link(shown)
    where = f"{option} {printable(str(shown))}"
    suffixes = tuple(suffixes)
    if suffixes and path.suffix.lower() not in suffixes:
        raise OutputError(f"{where}: expected a file ending in {' or '.join(suffixes)}")
    if path.is_dir():
        raise OutputError(f"{where}: this is a folder; expected a file name")
    folder = path.parent
    if not folder.is_dir():
        raise OutputError(f"{where}: the folder {printable(str(folder))} does not exist")
    if not writable(folder):
        raise OutputError(f"{where}: the folder {printable(str(folder))} is not writable")
    longest = len(os.fsencode(temporary_name(path).name))
    if longest > _name_max(folder):
        raise OutputError(f"{where}: the file name is too long (its temporary name needs {longest} bytes, "
                          f"the file system allows {_name_max(folder)})")
    if path.exists() and not os.access(path, os.W_OK) and not os.access(folder, os.W_OK):
        raise OutputError(f"{where}: the file is read-only")
    for source in inputs:
        if _same_file(path, Path(source)):
            raise OutputError(f"{where}: this is an input of the command ({printable(str(source))}); "
                              "writing it would overwrite it")
    return path


def check_output_dir(path: str | Path, inputs: Iterable[str | Path] = (), option: str = "-o") -> Path:
    """Refuse an output folder we could not write into; a missing one is fine if it can be made."""
    path = Path(path)
    where = f"{option} {printable(str(path))}"
    if path.exists() and not path.is_dir():
        raise OutputError(f"{where}: this is a file; expected a folder")
    existing = path
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"{where}: {printable(str(existing))} is a file, so the folder cannot be made")
    if not writable(existing):
        raise OutputError(f"{where}: {printable(str(existing))} is not writable")
    for source in inputs:
        source = Path(source)
        if _same_file(path, source):
            raise OutputError(f"{where}: this is an input of the command ({printable(str(source))})")
    return path


def writable(folder: Path) -> bool:
    """Whether a file can be made in ``folder``: tried, since permission bits do not tell
    (root ignores them; a read-only mount does not show in them)."""
    try:
        handle, name = tempfile.mkstemp(dir=folder, prefix=".raymarch-probe-")
    except OSError:
        return False
    os.close(handle)
    os.unlink(name)
    return True


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it into place, on any failure
    (or an interrupt) remove it.  Write failures (a full disk) become an :class:`OutputError`."""
    path = resolve_link(Path(path))
    temporary = temporary_name(path)
    try:
        yield temporary
        os.replace(temporary, path)
    except OSError as err:
        raise OutputError(f"{printable(str(path))}: could not write it ({err.strerror or err}); "
                          "nothing was written") from None
    finally:
        with contextlib.suppress(OSError):
            temporary.unlink()
    WRITTEN.append(path)


def write_text(path: str | Path, text: str) -> Path:
    """Write a text file atomically (see :func:`atomic_path`)."""
    with atomic_path(path) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return resolve_link(Path(path))


NOTES: dict[Path, str] = {}


def record(path: str | Path, note: str = "") -> None:
    """Record a file written some other way (a CSV written row by row, kept on purpose)."""
    WRITTEN.append(Path(path))
    if note:
        NOTES[Path(path)] = note


def kept_summary() -> str:
    """What an interrupted command leaves: 'nothing was written', or the files it kept."""
    kept = list(dict.fromkeys(WRITTEN))
    if not kept:
        return "nothing was written"
    if len(kept) <= 4:
        named = ", ".join(printable(str(p)) + (f" ({NOTES[p]})" if p in NOTES else "") for p in kept)
        return f"kept what was finished before it: {named}; nothing is half-written"
    folders: dict[Path, int] = {}
    for path in kept:
        folders[path.parent] = folders.get(path.parent, 0) + 1
    places = ", ".join(f"{n} in {printable(str(folder))}/" for folder, n in folders.items())
    return f"kept the {len(kept)} files finished before it ({places}); nothing is half-written"


def forget() -> None:
    """Start a new account (each command run starts one)."""
    WRITTEN.clear()
    NOTES.clear()
