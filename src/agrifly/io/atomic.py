"""Writing files atomically: each under a temporary name in its directory, then renamed into place.

A reader sees the old file or the new one, never half of one; a run directory that did not
exist and whose outputs cannot all be written is removed again (:func:`write_files`).
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

from ..errors import AgriflyInputError


def _umask() -> int:
    """The process's umask (Python 3.11 has no ``os.getumask``: set and restore it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename, with the mode a plain
    ``open(path, "w")`` would give (0666 less the umask; :func:`tempfile.mkstemp` makes it 0600)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


#: An export's files (mission files, their parameters, the path's geometry): when an export writes any, those
#: of an earlier one into the same directory that it does not write again are removed (a tank mission's
#: ``mission-2.plan`` beside a later single ``mission.plan`` would be flown as part of it, and an export of
#: the geometry alone had left the mission files of another path beside it).
MISSION_FILE = re.compile(r"^(mission(-\d+)?\.(plan|waypoints|rally)|mission\.param|path\.(geojson|kml))$")
#: Every output of a plan or cover run (its ``path.csv`` and ``summary.json`` aside): a run writing those
#: removes the others an earlier run left that it does not write again (a run with ``--export none`` had
#: left the mission files of the map1 run before it beside its own map2 path, there to be flown).
RUN_FILE = re.compile(r"^(mission(-\d+)?\.(plan|waypoints|rally)|mission\.(param|html)|path\.(geojson|kml)"
                      r"|(plan|coverage|cover|flight)\.png|flown\.csv|simulation\.json)$")


def out_directory(out_dir: str | os.PathLike) -> Path:
    """``out_dir`` as a directory to write into, refused when it is a file or empty (``Path("")`` is ".":
    the outputs would land in the working directory)."""
    if not os.fspath(out_dir).strip():
        raise AgriflyInputError("the output directory is empty; give one")
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise AgriflyInputError(f"output path {str(out_dir)!r} exists and is not a directory")
    return out_dir


def write_files(out_dir: str | os.PathLike, contents: dict[str, bytes]) -> dict[str, Path]:
    """Write prepared contents into ``out_dir`` (created if needed), each file atomically.

    If ``out_dir`` did not exist and a write fails, it is removed again.  The outputs of an earlier
    run that this one does not rewrite are removed: all of them for a run's outputs (:data:`RUN_FILE`),
    an export's for an export's files (:data:`MISSION_FILE`).
    """
    out_dir = out_directory(out_dir)
    created = not out_dir.exists()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        family = RUN_FILE if {"path.csv", "summary.json"} <= set(contents) else \
            MISSION_FILE if any(MISSION_FILE.match(name) for name in contents) else None
        for stale in out_dir.iterdir() if family else ():
            if family.match(stale.name) and stale.name not in contents:
                stale.unlink()
        written = {}
        for name, data in contents.items():
            atomic_write_bytes(out_dir / name, data)
            written[name] = out_dir / name
    except OSError as exc:
        if created:
            shutil.rmtree(out_dir, ignore_errors=True)
        raise AgriflyInputError(f"cannot write outputs to {str(out_dir)!r}: {exc.strerror or exc}") from None
    return written
