"""A progress line on stderr for long searches (tqdm): iterations done and time, shown only
after 2 s, only on a terminal, never with ``--json`` or under CI."""

from __future__ import annotations

import os
import sys

#: Seconds a search runs before its progress line appears.
DELAY_S = 2.0


def progress_wanted(json_output: bool, stream=None) -> bool:
    """Whether a command shows progress: its stderr is a terminal, it prints no JSON, and no
    ``CI`` variable is set."""
    stream = stream or sys.stderr
    return bool(getattr(stream, "isatty", lambda: False)()) and not json_output and not os.environ.get("CI")


class SearchProgress:
    """``callback(search)`` of :func:`agrifly.plan` and :func:`agrifly.cover` that counts the
    search's iterations on one line (nothing when ``enabled`` is False); a context manager that
    clears the line at the end."""

    def __init__(self, label: str, enabled: bool, stream=None):
        self.bar = None
        if enabled:
            from tqdm import tqdm  # only for a terminal

            self.bar = tqdm(desc=label, unit=" iterations", delay=DELAY_S, leave=False, file=stream or sys.stderr,
                            dynamic_ncols=True)

    def __call__(self, search) -> bool:
        if self.bar is not None:
            self.bar.update(1)
        return False  # never stops the search

    def __enter__(self) -> "SearchProgress":
        return self

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.close()
