"""The command line's parser: argparse as agrifly wants it (:class:`Parser`, :class:`Formatter`), and the
commands with their one-line help.  A command's flags are declared by :mod:`.flags` for the command run only
(all of them when none is named), so that ``agrifly --help`` lists the commands without loading NumPy.
"""

from __future__ import annotations

import argparse
import difflib

from ..errors import AgriflyInputError

EXIT_USAGE, EXIT_INFEASIBLE = 2, 3  # a user mistake (one line on stderr); an infeasible plan or incomplete job
_UNITS = {"M": " m", "M/S": " m/s", "L/MIN": " L/min", "DEG": " deg", "S": " s", "LITRES": " L"}  # metavar -> unit


class Formatter(argparse.HelpFormatter):
    """Appends a flag's default to its help (with the unit its metavar names), unless the help names one."""

    def _get_help_string(self, action):
        d = action.default
        if d is None or d is False or d is argparse.SUPPRESS or not action.option_strings or "default" in action.help:
            return action.help
        shown = (f"{d:g}" if isinstance(d, float) else str(d)).replace("%", "%%")  # the help is %-formatted
        return f"{action.help} (default {shown}{_UNITS.get(action.metavar, '')})"


class Parser(argparse.ArgumentParser):
    """argparse that reports a usage mistake as one line and exit status 2, takes options only spelled
    out in full (``--win`` is not ``--window``) and values that start with a minus (``--start -5,0,10``)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # noqa: D401 - argparse API
        raise AgriflyInputError(message)

    def parse_args(self, args=None, namespace=None):
        """As argparse's, but an option the command lacks is refused first, by name, with the options it
        abbreviates or the nearest one (argparse would report a required option missing instead); and the
        token after an option that takes a value is its value, even "-5,0,10" (argparse takes it for an option)."""
        args, options = list(args or []), dict(self._option_string_actions)
        for sub in (a for a in self._actions if isinstance(a, argparse._SubParsersAction)):
            command = next((a for a in args if not a.startswith("-")), None)
            if command is not None and command not in sub.choices:  # not "unknown option" for its first flag
                raise AgriflyInputError(f"unknown command {command!r}; choose one of {', '.join(sub.choices)}")
            options.update(sub.choices[command]._option_string_actions if command in sub.choices else {})
        flags = [t.split("=", 1)[0] for t in args if t.startswith("--") and len(t) > 2]
        for flag in flags:
            if flag not in options:
                near = sorted(o for o in options if o.startswith(flag))[:4] or difflib.get_close_matches(flag, sorted(options), 1, 0.6)
                raise AgriflyInputError(f"unknown option {flag}" + (f"; did you mean {' or '.join(near)}?" if near else ""))
            if flags.count(flag) > 1:  # argparse keeps the last silently
                raise AgriflyInputError(f"{flag} given twice")
        joined = []
        for token in args:
            takes_value = joined and joined[-1] in options and options[joined[-1]].nargs is None
            if takes_value and len(token) > 1 and token[0] == "-" and (token[1].isdigit() or token[1] == "."):
                token = f"{joined.pop()}={token}"
            joined.append(token)
        return super().parse_args(joined, namespace)


#: Every command, in the order of ``agrifly --help``, and its help; :mod:`.flags` has a function of the same
#: name declaring its flags, if it has any.
COMMANDS = {
    "plan": "plan one flight and write path.csv, summary.json, figures and mission files",
    "cover": "spray a whole field lane by lane: lanes, turns, transit, evaluation, files",
    "bench": "run optimisers on the paper's test functions F1-F9 (Table 2/3)",
    "evaluate": "irrigation metrics of an existing path file (CSV with x,y,z)",
    "export": "convert a path CSV (x,y,z) into mission and geometry files",
    "reproduce": "re-run the paper's tables and figures, with statistics, into DIR",
    "simulate": "fly mission files (.plan, .waypoints) or a path CSV in JSBSim and judge the flight",
    "view": "regenerate a run's mission.html and open it in the browser",
    "algorithms": "list the registered optimisers",
    "maps": "list the preset maps"}


def build_parser(commands=None) -> argparse.ArgumentParser:
    """The parser of every ``agrifly`` command, with the flags of ``commands`` (names; default all)."""
    parser = Parser(prog="agrifly", description="3D flight planning for fixed-wing irrigation UAVs.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name, help_ in COMMANDS.items():
        p = sub.add_parser(name, help=help_)
        if commands is None or name in commands:
            from . import flags  # lazy, and only for the command run: `agrifly --help` needs no NumPy (issue 26)
            getattr(flags, name, lambda p: None)(p)  # algorithms and maps take none
    return parser
