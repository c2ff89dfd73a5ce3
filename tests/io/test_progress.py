"""Progress of long searches on stderr: after 2 s, only on a terminal, never with --json or in CI."""

import fcntl
import io
import os
import pty
import select
import struct
import subprocess
import sys
import termios
import time

import pytest

import agrifly.io.progress as progress
from agrifly.io.progress import SearchProgress, progress_wanted


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_progress_line_counts_iterations_and_is_cleared(monkeypatch):
    monkeypatch.setattr(progress, "DELAY_S", 0.0)
    out = Terminal()
    with SearchProgress("planning", True, stream=out) as bar:
        for _ in range(3):
            time.sleep(0.12)  # past tqdm's 0.1 s between redraws
            assert bar(None) is False  # never stops the search
    text = out.getvalue()
    assert "planning: 3 iterations" in text and text.endswith("\r")  # the last write blanks the line
    quiet = Terminal()
    with SearchProgress("planning", False, stream=quiet) as bar:
        bar(None)
    assert quiet.getvalue() == ""


def test_progress_only_on_a_terminal_without_json_or_ci(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    assert progress_wanted(False, Terminal()) and not progress_wanted(True, Terminal())
    assert not progress_wanted(False, io.StringIO())
    monkeypatch.setenv("CI", "true")
    assert not progress_wanted(False, Terminal())


def _stderr_on_a_terminal(argv) -> bytes:
    """The stderr bytes of ``agrifly argv`` run with a 100-column terminal as its stderr."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen([sys.executable, "-m", "agrifly", *argv], stderr=slave, stdout=subprocess.PIPE, env=env)
    out = b""
    while True:
        ready, _, _ = select.select([master], [], [], 0.5)
        if ready:
            out += os.read(master, 65536)
        elif proc.poll() is not None:
            break
    proc.stdout.close()
    os.close(slave)
    os.close(master)
    assert proc.returncode == 0, out
    return out


@pytest.mark.parametrize("json_output", [False, True])
def test_a_long_plan_shows_its_progress_on_a_terminal_and_not_with_json(tmp_path, json_output):
    # 900 iterations without the anytime stop: about 4-6 s of search on this machine
    argv = ["plan", "--iters", "900", "--patience", "0", "--no-figure", "--export", "none", "--out", str(tmp_path / "p")]
    err = _stderr_on_a_terminal(argv + (["--json"] if json_output else []))
    assert (b"planning: " in err and b" iterations [" in err) != json_output
