"""The ``agrifly`` command line: :mod:`.parser` and :mod:`.flags` declare the commands and their flags,
:mod:`.spec` builds the :class:`~agrifly.spec.MissionSpec` from them (the only code that knows flag names),
:mod:`.commands` calls the public API, the writers and :mod:`agrifly.io.report`.  Nothing below this
package sees the arguments.

Exit status: 0 success; 2 a user mistake (one line on stderr); 3 the best plan found
is infeasible (unless ``--allow-infeasible``) or a simulated flight left its tolerance;
1 an internal error (a bug; the traceback only with ``--debug``); 141 the reader of stdout left (``| head``), the files written.
"""

from __future__ import annotations

import os
import sys
import traceback
import warnings

from ..errors import AgriflyInputError
from .parser import COMMANDS as COMMAND_HELP, EXIT_INFEASIBLE, EXIT_USAGE, build_parser

__all__ = ["EXIT_INFEASIBLE", "EXIT_USAGE", "build_parser", "main"]


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"agrifly: warning: {message}", file=sys.stderr)


def main(argv=None) -> int:
    """Run one command; its exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    warnings.showwarning = _show_warning
    try:
        command = next((a for a in argv if not a.startswith("-")), None)  # the only option before it is --debug
        parser = build_parser([command])
        args = parser.parse_args(argv)
        if args.command is None:  # a mistake: one line, as every other (the help had gone to stdout)
            raise AgriflyInputError(f"give a command: {', '.join(COMMAND_HELP)} (agrifly --help says what each does)")
        from .commands import COMMANDS  # lazy: the domain modules load after the arguments parse
        return COMMANDS[args.command](args)
    except AgriflyInputError as exc:
        print(f"agrifly: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("agrifly: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of stdout left (`agrifly plan ... | head`): the files are written
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so that exit's flush does not fail again
        return 141  # 128 + SIGPIPE, as a shell reports a pipe's writer stopped by it
    except Exception as exc:  # a bug, not a user mistake
        if debug:
            traceback.print_exc()
        print(f"agrifly: internal error: {type(exc).__name__}: {exc} (this is a bug; rerun with --debug "
              "for the traceback)", file=sys.stderr)
        return 1
