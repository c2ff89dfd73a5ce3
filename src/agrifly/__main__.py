"""The ``agrifly`` command and ``python -m agrifly``: :func:`console`."""

import gc
import sys

from .cli import main


def console(argv=None) -> int:
    """Run one command as the process's last work (:func:`agrifly.cli.main`); its exit status.

    The objects left are then frozen out of the garbage collector (``gc.freeze``), so that the
    collections the interpreter runs as it exits do not traverse them again: about 0.15 s of a
    1 s plan (issue 26).  Nothing is skipped: atexit handlers still run, and every output was
    closed when it was written.  Not for callers that go on running (tests call ``main``).
    """
    status = main(argv)
    gc.freeze()
    return status


if __name__ == "__main__":  # not when a spawned worker process imports the parent's main module
    sys.exit(console())
