"""What several benchmarks share: writing their docs page, reading agrifly's CSV outputs."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np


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
