"""The package's shape, held: no import cycles (function-local imports counted), few top-level
modules, no overgrown file, a thin command line.  The layer order itself is import-linter's
contract (``pyproject.toml``), run by ``.ci/run``."""

import ast
from pathlib import Path

import pytest

grimp = pytest.importorskip("grimp")  # installed with import-linter (the test extra)

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "agrifly"


def _cycles(edges: dict) -> list:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in edges:
        if v not in index:
            visit(v)
    return found


def test_no_module_imports_itself_round_a_cycle():
    graph = grimp.build_graph("agrifly")
    edges = {m: set(graph.find_modules_directly_imported_by(m)) for m in graph.modules}
    assert _cycles(edges) == []


def test_the_top_level_holds_the_api_the_errors_and_the_spec_only():
    assert sorted(p.name for p in PACKAGE.glob("*.py")) == ["__init__.py", "__main__.py", "errors.py", "spec.py"]


def test_no_source_file_is_overgrown_and_the_command_line_is_thin():
    sizes = {p: len(p.read_text().splitlines()) for p in PACKAGE.rglob("*.py")}
    assert max(sizes.values()) <= 600, max(sizes, key=sizes.get)
    cli = [p for p in sizes if "cli" in p.parts]
    # 700 at the redesign (issue 22's target, missed since: its closing note says so); the flight-plan and
    # simulation flags of issue 23 (autopilot, launch, finish, altitude frame, pump, tracking allowance,
    # simulate's safety and parameter flags), --helices and the unknown-option hint followed
    # + --min-coverage, --allow-incomplete, a latitude refused by flag; + issue 24's sortie flags (--endurance,
    # --reserve, --rate, --max-flow, --tank none) and the DEM read far enough for the take-off and landing;
    # + the flags declared for the command run only (issue 26: `agrifly --help` without NumPy); simulate's
    # --max-agl (its ceiling judged, issue 25) paid for by a one-use helper folded into its caller; - the DEM
    # read and the obstacles' placement moved into the library (read_for_mission, mission_safety); + the refusal
    # naming --launch air / --finish rtl where the terrain allows no take-off or landing; - the aircraft's
    # overrides moved into FixedWing.overridden; - a path wholly off the map refused by terrain.site.samples_inside,
    # --simulate's flight by simulation.files.simulate_result; + an option given twice refused (argparse kept the
    # last), an unknown command named as one, --cross-track-allowance on terrain without cell maxima warned,
    # evaluate's path file placed by --origin as export's is; - the text forms of numbers, places and the wind
    # moved beside their types (errors.comma_numbers, terrain.geo.lat_lon_text, Wind.parse), choices declared in
    # the flag tables' metavar place, simulate's terrain read round its files by simulation.files.files_around;
    # - the verdicts' and listings' words moved to io.report, evaluate's path file scored by io.rundir's
    # evaluate_path_file;
    # - algorithms and maps listed by one handler (cmd_list)
    assert sum(sizes[p] for p in cli) < 758
    handlers = [n for p in cli for n in ast.parse(p.read_text()).body
                if isinstance(n, ast.FunctionDef) and n.name.startswith("cmd_")]
    assert handlers and max(n.end_lineno - n.lineno + 1 for n in handlers) <= 30
