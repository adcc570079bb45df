"""The `opspace` command line.

    opspace list
    opspace run SCENARIO_OR_YAML_FILE [--set dotted.key=value]... [--out DIR] [--meshcat]
    opspace export RUN_DIR --csv [--out FILE]
    opspace report [RUN_DIR]... [--out DIR]
    opspace sweep SPEC.yaml [--out DIR] [--scheduler ADDRESS] [--workers N]
    opspace tree MODEL_FILE [--effector FRAME]... [--package NAME=FOLDER]...

Bad input (an unknown scenario or key, a missing or broken file, an unknown frame, gains of the
wrong shape, a NaN in a setting, a run past --max-ticks or --max-memory, an unusable --out) prints
one line naming the setting as written on stderr and exits with status 2, before anything is
simulated or written. Ctrl-C (SIGINT) and SIGTERM exit quietly with 130 and 143, leaving the
output folder as it was. Log lines (the actuators added to a model, Drake's warnings) go to
stderr only once the input is accepted, all of them with --verbose.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import pathlib
import signal
import sys

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1


class _Parser(argparse.ArgumentParser):
    """argparse, with its usage errors as one line and exit status 2 like every other bad input."""

    def error(self, message):
        print(f"opspace: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _positive(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(text)
    return value


_positive.__name__ = "positive number"


def _version() -> str:
    """The installed distribution's version, with the Drake it was pinned to and runs on."""
    from importlib import metadata

    try:
        ours = metadata.version("opspace")
    except metadata.PackageNotFoundError:
        ours = "(not installed)"
    try:
        drake = metadata.version("drake")
    except metadata.PackageNotFoundError:
        drake = "(not installed)"
    return f"{ours} (drake {drake})"


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="opspace", description="Operational-space control as Drake systems.")
    parser.add_argument("--version", action="version", version=f"opspace {_version()}")
    parser.add_argument("--traceback", action="store_true", help="show the full traceback of an error")
    parser.add_argument("--verbose", action="store_true", help="log every step (INFO), as it happens")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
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
    run.add_argument(
        "--max-ticks",
        type=_positive,
        default=WORK_LIMITS_DEFAULT["max_ticks"],
        help="refuse a run needing more periodic updates (plant steps, servo and estimator ticks, logged samples)"
        " than this (default %(default).3g)",
    )
    run.add_argument(
        "--max-memory",
        type=_positive,
        default=WORK_LIMITS_DEFAULT["max_memory_mb"],
        metavar="MB",
        help="refuse a run whose logs would need more memory than this, MB (default %(default)g)",
    )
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
    from opspace.diagrams.tree import tree_report_text

    packages = {}
    for item in args.packages:
        if "=" not in item:
            raise ValueError(f"--package {item!r} is not of the form NAME=FOLDER")
        name, folder = item.split("=", 1)
        packages[name] = folder
    print(tree_report_text(args.model_file, packages or None, args.effectors), end="")
    return 0


def _list() -> int:
    from opspace.diagrams.scenario import builtin_scenarios, load_scenario

    for name in builtin_scenarios():
        scenario = load_scenario(name)
        print(f"{name:24s} {scenario.duration:6.1f} s  {scenario.description}")
    return 0


def _run(args) -> int:
    from opspace.diagrams.outputs import check_output_folder
    from opspace.diagrams.scenario import load_scenario

    scenario = load_scenario(args.scenario, args.overrides)
    out = args.out if args.out is not None else pathlib.Path("runs") / scenario.name
    check_output_folder(out, setting="--out" if args.out is not None else "output folder")

    from opspace.diagrams.run import run_scenario
    from opspace.diagrams.validation import WorkLimits

    meshcat = None
    if args.meshcat:
        from opspace.diagrams.visualization import MakeMeshcat

        meshcat = MakeMeshcat(live=True)
        print(f"meshcat: {meshcat.web_url()}", flush=True)
    limits = WorkLimits(max_ticks=args.max_ticks, max_memory_mb=args.max_memory)
    result = run_scenario(scenario, out, progress=not args.quiet, meshcat=meshcat, limits=limits, on_start=_LOG.accept)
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
    from opspace.diagrams.export import export_csv

    print(f"wrote {export_csv(args.run_dir, args.out)}")
    return 0


def _report(args) -> int:
    if args.runs:
        from opspace.reports.run_report import build_run_report

        path = build_run_report(run_dirs=args.runs, out_dir=args.out if args.out is not None else args.runs[0])
        print(f"wrote {path}")
        return 0
    from opspace.diagrams.sweep import engine
    from opspace.reports.report import build_report

    out = args.out if args.out is not None else pathlib.Path("reports/out")
    with engine(scheduler=args.scheduler, workers=args.workers) as client:
        path = build_report(out_dir=out, progress=True, client=client)
    print(f"wrote {path}")
    return 0


# The defaults of diagrams.validation.WorkLimits, without importing pydrake to build the parser.
WORK_LIMITS_DEFAULT = {"max_ticks": 5e6, "max_memory_mb": 2000.0}


class _HeldLog(logging.Handler):
    """Holds log records until the input is accepted (`accept`), then writes them as they come.

    An error in the input is then exactly one line on stderr, without the warnings and notes
    that loading the bad input produced on the way.
    """

    def __init__(self):
        super().__init__()
        self.setFormatter(logging.Formatter("opspace: %(message)s"))
        self._held = []
        self._holding = True

    def emit(self, record):
        if self._holding:
            self._held.append(record)
        else:
            print(self.format(record), file=sys.stderr, flush=True)

    def accept(self):
        self._holding = False
        held, self._held = self._held, []
        for record in held:
            self.emit(record)

    def drop(self):
        self._held = []


_LOG = _HeldLog()
_SIGNALS = {signal.SIGINT: 130, signal.SIGTERM: 143}
_received = []  # the first interrupting signal, once one arrived


def _on_signal(signum, frame):
    """The first SIGINT or SIGTERM interrupts (cleanup runs in `finally` blocks); later ones
    wait for that cleanup to finish."""
    if _received:
        return
    _received.append(signum)
    raise KeyboardInterrupt


def _configure_logging(verbose: bool) -> None:
    root = logging.getLogger()
    for handler in list(root.handlers):
        if isinstance(handler, _HeldLog):
            root.removeHandler(handler)
    _LOG.drop()
    _LOG._holding = not verbose
    _LOG.setLevel(logging.INFO if verbose else logging.WARNING)
    root.addHandler(_LOG)
    root.setLevel(logging.INFO)
    logging.getLogger("drake").setLevel(logging.INFO if verbose else logging.WARNING)


def _one_line(error: BaseException) -> str:
    return next((line.strip() for line in str(error).strip().splitlines() if line.strip()), type(error).__name__)


def _sweep(args) -> int:
    from opspace.diagrams.sweep import engine, load_sweep_spec, print_progress, run_sweep

    spec = load_sweep_spec(args.spec)
    out = args.out if args.out is not None else pathlib.Path("runs") / spec.name
    with engine(scheduler=args.scheduler, workers=args.workers) as client:
        result = run_sweep(spec, out, client=client, progress=print_progress)
    print(f"{spec.name}: {len(result.outcomes) - len(result.failed)} done, {len(result.failed)} failed")
    print(f"wrote {out / 'sweep.csv'}, {out / 'sweep.yaml'}, {out / 'sweep_report.pdf'}")
    return 1 if result.failed else 0


def main(argv=None) -> int:
    """The command line. SIGINT and SIGTERM interrupt it quietly (exit 130, 143) from the start;
    called as the program (`argv` None) it keeps ignoring them once its work is done, until the
    process exits; called with `argv` (in-process) it restores the handlers it replaced."""
    _received.clear()
    previous = {number: signal.signal(number, _on_signal) for number in _SIGNALS}
    try:
        code = _main(argv)
    finally:
        if argv is None:
            _received.append(0)  # done: a late signal no longer interrupts anything
        else:
            for number, handler in previous.items():
                signal.signal(number, handler)
    if argv is None and code in _SIGNALS.values():
        # An interrupt inside Python code that an extension runs (pybind11's exec, in pydrake's
        # import) marks it unhandled in the interpreter, which would then kill itself with SIGINT
        # at exit, whatever we return: leave with our own status instead.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def _main(argv) -> int:
    try:
        args = _parser().parse_args(argv)
    except KeyboardInterrupt:
        return _interrupted()
    _configure_logging(args.verbose)
    try:
        _import_uninterrupted(args.command)
        if args.command == "list":
            return _list()
        if args.command == "run":
            return _run(args)
        if args.command == "export":
            return _export(args)
        if args.command == "report":
            _LOG.accept()  # a long job: its warnings as they come
            return _report(args)
        if args.command == "tree":
            return _tree(args)
        if args.command == "sweep":
            return _sweep(args)
    except KeyboardInterrupt:
        return _interrupted()
    except BrokenPipeError:
        # The reader went away (`opspace list | head`): what it read is what it wanted.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except BaseException as error:
        if _received:  # an interrupt that surfaced as another error (an ImportError in pydrake's import)
            return _interrupted()
        if isinstance(error, SystemExit) and (error.code is None or isinstance(error.code, int)):
            raise  # argparse, or an explicit exit
        if args.traceback:
            raise
        _LOG.drop()
        if isinstance(error, ValueError):
            print(f"opspace: error: {_one_line(error)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        if isinstance(error, (RuntimeError, OSError, SystemExit)):  # Drake at run time; the disk while writing
            print(f"opspace: error: {_one_line(error)}", file=sys.stderr)
            return EXIT_FAILED
        print(
            f"opspace: internal error: {type(error).__name__}: {_one_line(error)} (--traceback shows where)",
            file=sys.stderr,
        )
        return EXIT_FAILED
    finally:
        _LOG.accept()
    return EXIT_FAILED


# What each command imports: pydrake's C++ initialisation reports an interrupt during its import
# as a crash on stderr (and the import fails), so these are imported with the signals held back.
_IMPORTS = {
    "list": ("opspace.diagrams.scenario",),
    "run": ("opspace.diagrams.scenario", "opspace.diagrams.run"),
    "report": ("opspace.diagrams.run", "opspace.reports.report", "opspace.reports.run_report"),
    "tree": ("opspace.diagrams.tree",),
    "sweep": ("opspace.diagrams.sweep", "opspace.diagrams.run"),
    "export": ("opspace.diagrams.run",),
}


def _import_uninterrupted(command: str) -> None:
    """Imports a command's modules with SIGINT and SIGTERM blocked; one that arrives meanwhile is
    delivered once the imports are done (a second or two later) and ends the run quietly then."""
    import importlib

    held = signal.pthread_sigmask(signal.SIG_BLOCK, set(_SIGNALS))
    try:
        for module in _IMPORTS.get(command, ()):
            importlib.import_module(module)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)


def _interrupted() -> int:
    signum = _received[0] if _received else signal.SIGINT
    _LOG.drop()
    print("opspace: interrupted", file=sys.stderr)
    return _SIGNALS[signum]


if __name__ == "__main__":
    sys.exit(main())
