"""What several benchmarks share: writing their docs page."""

from __future__ import annotations

from pathlib import Path


def write_page(path, method: str, marker: str, results: str) -> None:
    """Write a benchmark's markdown page: the text above ``marker`` kept if the page exists (else
    ``method``), then the marker and ``results`` under a ``## Results`` heading."""
    f = Path(path)
    old = f.read_text() if f.exists() else ""
    head = old[:old.index(marker)] if marker in old else method
    f.write_text(head + marker + "\n\n## Results\n\n" + results)
