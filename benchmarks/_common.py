"""What several benchmarks share: running agrifly as a user does, writing their output and docs
page, reading agrifly's CSV outputs."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def run_agrifly(command: str, args: list[str]) -> tuple[int, float, dict | None, list[str]]:
    """``python -m agrifly COMMAND ARGS --json`` in a subprocess: exit status, wall time (s), the JSON
    summary it printed (None when it printed none) and its stderr lines."""
    began = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "agrifly", command, *args, "--json"], capture_output=True, text=True)
    wall = time.perf_counter() - began
    try:
        summary = json.loads(proc.stdout)
    except json.JSONDecodeError:
        summary = None
    return proc.returncode, wall, summary, proc.stderr.strip().splitlines()


def emit(lines: list[str], write: str | None) -> None:
    """Print a benchmark's report and, with ``--write FILE``, write it there too."""
    text = "\n".join(lines) + "\n"
    print(text)
    if write:
        Path(write).write_text(text)


def write_page(path, method: str, marker: str, results: str) -> None:
    """Write a benchmark's markdown page: the text above ``marker`` kept if the page exists (else
    ``method``), then the marker and ``results`` under a ``## Results`` heading."""
    f = Path(path)
    old = f.read_text() if f.exists() else ""
    head = old[:old.index(marker)] if marker in old else method
    f.write_text(head + marker + "\n\n## Results\n\n" + results)


def read_columns(path) -> dict[str, np.ndarray]:
    """A CSV written by agrifly (``path.csv``, ``flown.csv``) as one array per column: numbers where
    every value of the column is one, else strings."""
    with Path(path).open() as fh:
        rows = list(csv.DictReader(fh))
    out = {}
    for key in rows[0]:
        try:
            out[key] = np.array([float(r[key]) for r in rows])
        except ValueError:
            out[key] = np.array([r[key] for r in rows])
    return out
