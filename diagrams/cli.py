"""The `opspace` command line.

    opspace list
    opspace run SCENARIO_OR_YAML_FILE [--set dotted.key=value]... [--out DIR] [--meshcat]
    opspace export RUN_DIR --csv [--out FILE]
    opspace report [RUN_DIR]... [--out DIR]
    opspace sweep SPEC.yaml [--out DIR] [--scheduler ADDRESS] [--workers N]
    opspace tree MODEL_FILE [--effector FRAME]... [--package NAME=FOLDER]...

Bad input (an unknown scenario or key, a missing file, an unknown frame, gains of the wrong shape,
a NaN in a setting) prints one line naming the bad value on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import logging
import math
import pathlib
import sys

EXIT_BAD_INPUT = 2


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="opspace", description="Operational-space control as Drake systems.")
    parser.add_argument("--traceback", action="store_true", help="show the full traceback of an error")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="list the built-in scenarios")
    run = commands.add_parser("run", help="simulate a scenario and write scenario.yaml, log.npz, metrics.json")
    run.add_argument("scenario", help="a built-in scenario name or a YAML scenario file")
    run.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario value, e.g. servo.rate=500 or estimator.rate=50",
    )
    run.add_argument("--out", type=pathlib.Path, default=None, help="output folder (default: runs/<scenario>)")
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    run.add_argument("--meshcat", action="store_true", help="watch the run live in Drake's Meshcat (prints its URL)")
    export = commands.add_parser("export", help="write a run's log.npz as labelled columns")
    export.add_argument("run_dir", type=pathlib.Path, help="a folder `opspace run` wrote")
    export.add_argument("--csv", action="store_true", required=True, help="one CSV, a header per column")
    export.add_argument("--out", type=pathlib.Path, default=None, help="output file (default: RUN_DIR/log.csv)")
    report = commands.add_parser(
        "report",
        help="run every built-in scenario and write the PDF report; or, given run folders, a report of those runs",
    )
    report.add_argument(
        "runs", nargs="*", type=pathlib.Path, metavar="RUN_DIR", help="folders `opspace run` wrote (your own runs)"
    )
    report.add_argument(
        "--out", type=pathlib.Path, default=None, help="output folder (default: reports/out; with RUN_DIRs: the first)"
    )
    report.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run on an existing Dask cluster")
    report.add_argument("--workers", type=int, default=None, help="local worker processes (default: cores; 0: serial)")
    sweep = commands.add_parser("sweep", help="run a sweep spec's variations on a Dask cluster; write sweep.csv")
    sweep.add_argument("spec", help="a sweep spec YAML file (diagrams/sweep.py: SweepSpec)")
    sweep.add_argument("--out", type=pathlib.Path, default=None, help="output folder (default: runs/<spec name>)")
    sweep.add_argument(
        "--scheduler", default=None, metavar="ADDRESS", help="an existing Dask scheduler, tcp://host:8786"
    )
    sweep.add_argument("--workers", type=int, default=None, help="local worker processes (default: cores; 0: serial)")
    tree = commands.add_parser(
        "tree", help="print a model's tree topology, per-effector sub-models and kinematics operation counts"
    )
    tree.add_argument("model_file", help="a URDF or SDFormat file, or a package:// URI")
    tree.add_argument(
        "--effector",
        dest="effectors",
        action="append",
        default=None,
        metavar="FRAME",
        help="an end-effector frame (default: the tree's leaves)",
    )
    tree.add_argument(
        "--package",
        dest="packages",
        action="append",
        default=[],
        metavar="NAME=FOLDER",
        help="a package the model's package:// URIs refer to",
    )
    return parser


def _tree(args) -> int:
    from diagrams.tree import tree_report_text

    packages = {}
    for item in args.packages:
        if "=" not in item:
            raise ValueError(f"--package {item!r} is not of the form NAME=FOLDER")
        name, folder = item.split("=", 1)
        packages[name] = folder
    print(tree_report_text(args.model_file, packages or None, args.effectors), end="")
    return 0


def _list() -> int:
    from diagrams.scenario import builtin_scenarios, load_scenario

    for name in builtin_scenarios():
        scenario = load_scenario(name)
        print(f"{name:24s} {scenario.duration:6.1f} s  {scenario.description}")
    return 0


def _run(args) -> int:
    from diagrams.run import run_scenario
    from diagrams.scenario import load_scenario

    scenario = load_scenario(args.scenario, args.overrides)
    out = args.out if args.out is not None else pathlib.Path("runs") / scenario.name
    meshcat = None
    if args.meshcat:
        from diagrams.visualization import MakeMeshcat

        meshcat = MakeMeshcat(live=True)
        print(f"meshcat: {meshcat.web_url()}", flush=True)
    result = run_scenario(scenario, out, progress=not args.quiet, meshcat=meshcat)
    metrics = result.metrics
    summary = ", ".join(
        f"{key}={metrics[key]:.4g}"
        for key in (
            "position_error_rms",
            "position_error_max",
            "rotation_error_max",
            "force_error_rms",
            "torque_ratio_max",
            "real_time_factor",
        )
        if key in metrics and isinstance(metrics[key], float) and math.isfinite(metrics[key])
    )
    print(f"{scenario.name}: {summary}")
    print(f"wrote {out / 'scenario.yaml'}, {out / 'log.npz'}, {out / 'metrics.json'}, {out / 'replay.html'}")
    if meshcat is not None and sys.stdin.isatty():
        input(f"the run replays at {meshcat.web_url()}; press Enter to quit ")
    return 0


def _export(args) -> int:
    from diagrams.export import export_csv

    print(f"wrote {export_csv(args.run_dir, args.out)}")
    return 0


def _report(args) -> int:
    if args.runs:
        from reports.run_report import build_run_report

        path = build_run_report(run_dirs=args.runs, out_dir=args.out if args.out is not None else args.runs[0])
        print(f"wrote {path}")
        return 0
    from diagrams.sweep import engine
    from reports.report import build_report

    out = args.out if args.out is not None else pathlib.Path("reports/out")
    with engine(scheduler=args.scheduler, workers=args.workers) as client:
        path = build_report(out_dir=out, progress=True, client=client)
    print(f"wrote {path}")
    return 0


def _sweep(args) -> int:
    from diagrams.sweep import engine, load_sweep_spec, print_progress, run_sweep

    spec = load_sweep_spec(args.spec)
    out = args.out if args.out is not None else pathlib.Path("runs") / spec.name
    with engine(scheduler=args.scheduler, workers=args.workers) as client:
        result = run_sweep(spec, out, client=client, progress=print_progress)
    print(f"{spec.name}: {len(result.outcomes) - len(result.failed)} done, {len(result.failed)} failed")
    print(f"wrote {out / 'sweep.csv'}, {out / 'sweep.yaml'}, {out / 'sweep_report.pdf'}")
    return 1 if result.failed else 0


def main(argv=None) -> int:
    logging.basicConfig(level=logging.INFO, format="opspace: %(message)s", stream=sys.stderr)
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            return _list()
        if args.command == "run":
            return _run(args)
        if args.command == "export":
            return _export(args)
        if args.command == "report":
            return _report(args)
        if args.command == "tree":
            return _tree(args)
        if args.command == "sweep":
            return _sweep(args)
    except ValueError as error:
        if args.traceback:
            raise
        print(f"opspace: error: {str(error).strip().splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RuntimeError as error:  # Drake refused something the checks above let through
        if args.traceback:
            raise
        first = next((line for line in str(error).strip().splitlines() if line.strip()), type(error).__name__)
        print(f"opspace: error: {first}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("opspace: interrupted", file=sys.stderr)
        return 130
    return 1


if __name__ == "__main__":
    sys.exit(main())
