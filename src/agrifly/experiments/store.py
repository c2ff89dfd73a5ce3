"""The run store: every run recorded as it finishes, so a reproduction can resume.

Layout under ``DIR/runs/``: for each configuration fingerprint ``K``, ``K.json`` holds
the configuration and ``K.jsonl`` one line per finished run.  Each line carries a
SHA-256 of its own payload; a line that does not parse or whose checksum fails
(an interrupted or damaged write) is ignored, so its run is simply run again.
Lines are appended and flushed to disk batch by batch; the store never rewrites a
line, and a repaired store is compacted atomically (temporary file, rename).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..errors import AgriflyInputError

from ..io.atomic import atomic_write_text
from .configs import RunConfig


def _digest(payload: str) -> str:
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


class RunStore:
    """Runs on disk, keyed by configuration fingerprint and seed."""

    def __init__(self, root: str | os.PathLike, code: str):
        self.root = Path(root) / "runs"
        self.code = code
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:  # e.g. DIR/runs is a file
            raise AgriflyInputError(f"cannot keep the runs in {str(self.root)!r}: {exc.strerror or exc}") from None
        self.broken_lines = 0

    def _paths(self, config: RunConfig) -> tuple[str, Path, Path]:
        key = config.key(self.code)
        return key, self.root / f"{key}.json", self.root / f"{key}.jsonl"

    def load(self, config: RunConfig) -> dict[int, dict]:
        """Valid records of ``config`` by seed (broken lines are counted and skipped)."""
        _, _, lines_path = self._paths(config)
        if not lines_path.exists():
            return {}
        if not lines_path.is_file():
            raise AgriflyInputError(f"the run store's {str(lines_path)!r} is not a file")
        records, broken = {}, 0
        with open(lines_path, "r", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                try:
                    outer = json.loads(line)
                    payload = outer["payload"]
                    if _digest(payload) != outer["sha"]:
                        raise ValueError("checksum")
                    rec = json.loads(payload)
                    records[int(rec["seed"])] = rec
                except (ValueError, KeyError, TypeError):
                    broken += 1
        if broken:
            self.broken_lines += broken
            self._compact(lines_path, records)
        return records

    def _compact(self, lines_path: Path, records: dict[int, dict]) -> None:
        text = "".join(self._line(rec) for rec in records.values())
        atomic_write_text(lines_path, text)

    @staticmethod
    def _line(record: dict) -> str:
        payload = json.dumps(record, sort_keys=True)
        return json.dumps({"sha": _digest(payload), "payload": payload}) + "\n"

    def append(self, config: RunConfig, records: list[dict]) -> None:
        """Record finished runs (flushed and synced before returning)."""
        _, config_path, lines_path = self._paths(config)
        if not config_path.exists():
            atomic_write_text(config_path, json.dumps({"config": config.to_json(), "code": self.code}, indent=1))
        with open(lines_path, "a", encoding="utf-8") as fh:
            fh.write("".join(self._line(r) for r in records))
            fh.flush()
            os.fsync(fh.fileno())
