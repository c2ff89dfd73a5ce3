"""One handler per command: arguments -> spec -> the public API -> writers -> the report and exit status."""

from __future__ import annotations

import json
import sys
import webbrowser

from ..experiments import reproduce
from ..flight.presets import get_aircraft
from ..flightplan import flight_plan_of
from ..flightplan.replan import cover_mission, plan_mission
from ..io import report as text
from ..io.figures import FigureWorker, render_cover_pngs, render_plan_pngs
from ..io.jsonio import summary_json
from ..io.missionfiles import parse_formats
from ..io.pathcsv import PATH_COLUMNS, read_path_csv
from ..io.progress import SearchProgress, progress_wanted
from ..io.rundir import (evaluate_path_file, view_run, write_cover_outputs, write_export, write_plan_outputs,
                         write_simulation_outputs)
from ..optimizers.bench import run_bench, summary_table
from ..simulation.files import simulate_files, simulate_result
from ..spray.evaluate import IrrigationSettings
from ..spray.target import parse_vertices
from . import spec as build
from .parser import EXIT_INFEASIBLE


def _fly(args, result, written: dict) -> dict | None:
    """--simulate: fly the mission files just written with --aircraft's model, their spray beside the
    plan's; flown.csv, simulation.json, flight.png."""
    if not args.simulate:
        return None
    sims, flight = simulate_result(result, get_aircraft(args.aircraft), written)
    written.update(write_simulation_outputs(sims, flight, args.out, figure=not args.no_figure))
    return flight


def _report(args, result, describe, what: str, flight: dict | None, plan=None) -> int:
    """Print the summary (JSON with --json, else ``describe()``); exit 3 when not flyable, or its
    mission files fail their checks, unless allowed; or when --simulate's flight was not within tolerance."""
    if args.json:
        summary = {**result.summary(), **({"flight_plan": plan.to_dict(result.geo)} if plan else {})}
        sys.stdout.write(summary_json({**summary, **({"simulation": flight} if flight else {})}))
    else:
        lines = [describe()] + ([text.flight_plan_line(plan)] if plan else []) + ([text.flight_line(flight)] if flight else [])
        lines += [text.generic_aircraft_line(result.spec.aircraft)] if getattr(args, "aircraft", None) is None else []
        print("\n".join(lines))
    why = text.mission_faults(result, what, plan)
    if why and not args.allow_infeasible:
        return _exit([f"{'; '.join(why)} (--allow-infeasible accepts it)"])
    incomplete = getattr(result, "why_incomplete", lambda: "")()
    if incomplete and not args.allow_incomplete:
        return _exit([f"the job is not done: {incomplete} (--allow-incomplete accepts it)"])
    return _exit([f"not flown within tolerance in JSBSim: {flight['reason']}"] if flight and not flight["flown_ok"] else [])


def _exit(why: list[str]) -> int:
    """0 when ``why`` is empty; else 3, its reasons on one line of stderr."""
    if why:
        print("agrifly: " + "; ".join(why), file=sys.stderr)
    return EXIT_INFEASIBLE if why else 0


def _mission(args, build_spec, search, label: str, write, render, describe, what: str) -> int:
    """``plan`` and ``cover`` alike: the spec, the search with its progress, the files (the PNGs drawn by a
    worker started first, which imports matplotlib while this process searches), --simulate, the report."""
    with FigureWorker.unless(args.no_figure, render) as worker:
        spec = build_spec(args)
        with SearchProgress(label, progress_wanted(args.json)) as progress:
            result = search(spec, callback=progress)
        fp = flight_plan_of(result) if {"plan", "waypoints"} & set(parse_formats(args.export)) else None  # files asked for
        written = write(result, args.out, figure=not args.no_figure, exports=parse_formats(args.export),
                        flight_plan=fp, figure_worker=worker)
    flight = _fly(args, result, written)
    return _report(args, result, lambda: describe(result, written), what, flight, fp)


def cmd_plan(args) -> int:
    return _mission(args, build.plan_spec, plan_mission, "planning", write_plan_outputs, render_plan_pngs,
                    text.plan_text, "the best path found is not flyable")


def cmd_cover(args) -> int:
    return _mission(args, build.cover_spec, cover_mission, "transits", write_cover_outputs, render_cover_pngs, text.cover_text,
                    "the mission is not flyable")


def cmd_evaluate(args) -> int:
    path, columns = read_path_csv(args.path_csv, PATH_COLUMNS)
    site = build.path_site(args, path)
    settings = IrrigationSettings(swath_m=args.swath, cell_m=args.cell, counting=args.counting, c_ideal=args.c_ideal,
                                  swath_model=args.swath_model, profile=args.profile)
    report = evaluate_path_file(path, columns, site, settings, source=args.path_csv, airspeed_mps=args.airspeed,
                                polygon=parse_vertices(args.polygon, "--polygon") if args.polygon else None,
                                weather=build.weather(args, limit=False))
    sys.stdout.write(summary_json(report) if args.json else
                     text.evaluate_text(args.path_csv, path.shape[0], site.name, report) + "\n")
    return 0


def cmd_export(args) -> int:
    path, columns = read_path_csv(args.path_csv, PATH_COLUMNS)
    spec = build.export_spec(args, path)
    written, fp, f = write_export(path, spec, parse_formats(args.export), args.out, source=str(args.path_csv), columns=columns)
    print(text.export_text(repr(str(args.path_csv)), f, fp, written, spec.site.geo))
    return _exit(text.export_faults(f, fp, spec.site.geo))


def cmd_simulate(args) -> int:
    sims, flight = simulate_files(build.flight_spec(args), args.files)
    written = write_simulation_outputs(sims, flight, args.out, figure=not args.no_figure)
    sys.stdout.write(summary_json(flight) if args.json else f"{text.flight_line(flight)}\n{text.written_line(written)}\n")
    return _exit([] if flight["flown_ok"] else [f"not flown within tolerance: {flight['reason']}"])


def cmd_bench(args) -> int:
    records = run_bench(args.function, args.algorithm, args.runs, args.pop, args.iters, args.seed)
    print(json.dumps([r.to_dict() for r in records]) if args.json else summary_table(records))
    return 0


def cmd_reproduce(args) -> int:
    res = reproduce(args.out, runs=args.runs, only=args.only, jobs=args.jobs, executor=args.executor,
                    scheduler=args.scheduler, quick=args.quick)
    print(text.reproduce_text(res, args.out))
    return 0


def cmd_view(args) -> int:
    written = view_run(args.run_dir)
    if args.no_open:
        print(written)
    elif not webbrowser.open(written.resolve().as_uri()):
        print(f"agrifly: no browser to open; the view is {written}", file=sys.stderr)
    else:
        print(f"opened {written}")
    return 0


def cmd_list(args) -> int:
    """``algorithms`` and ``maps``: the registered optimisers or the preset maps, one a line."""
    print(text.algorithms_text() if args.command == "algorithms" else text.maps_text())
    return 0


COMMANDS = {"plan": cmd_plan, "cover": cmd_cover, "bench": cmd_bench, "evaluate": cmd_evaluate, "export": cmd_export,
            "reproduce": cmd_reproduce, "view": cmd_view, "simulate": cmd_simulate, "algorithms": cmd_list,
            "maps": cmd_list}
