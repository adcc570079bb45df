"""`opspace sweep`: many runs of one scenario's variations, on a Dask cluster.

A sweep spec (`SweepSpec`, a YAML file loaded with Drake's `yaml_load_typed`) names one or more
base scenarios and their variations: a grid over any `--set` key, seeded random draws of numbers
(scaled or offset), and lists of whole override sets. Each variation is a list of `key=value`
overrides applied with the scenario loader's own mechanism (`diagrams.scenario.load_scenario`),
so it is exactly what `opspace run BASE --set ...` would simulate, and each writes one ordinary
run folder (scenario.yaml, log.npz, metrics.json) that `opspace run DIR/scenario.yaml` re-runs.

The engine is Dask's `distributed`: a `LocalCluster` of worker processes (one thread each) on
this machine by default, or any existing cluster through its scheduler's address. Tasks carry a
resolved scenario as YAML text and the folder to write, never Drake objects; each worker builds
and simulates its own diagram. `map_runs` is the one function that runs a list of such tasks,
used by the sweep and by `opspace report`.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclasses' field types.

import contextlib
import copy
import csv
import dataclasses
import itertools
import json
import logging
import math
import os
import pathlib
import shutil
import sys
import tempfile
import time
import typing
import uuid
from collections.abc import Callable, Iterator, Sequence

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from opspace.diagrams.scenario import Scenario, builtin_scenarios, load_scenario, parse_key, validate_scenario

SWEEP_DIR = pathlib.Path(__file__).resolve().parent / "sweeps"  # the example specs
SWEEP_TABLE = "sweep.csv"
SWEEP_RESOLVED = "sweep.yaml"
RUN_FILES = ("scenario.yaml", "log.npz", "metrics.json")
# Metrics that measure the machine, not the simulation: left out when comparing runs.
TIMING_METRICS = ("wall_time", "real_time_factor")
PROGRESS_PERIOD = 10.0  # s between progress lines while nothing finishes


# --------------------------------------------------------------------------------------------
# The spec.


@dataclasses.dataclass
class GridAxis:
    """One axis of the grid; the grid is the Cartesian product of its axes (the last varies fastest).

    Give either `key` and `values`, or `settings`.

    Attributes:
        key: a `--set` key, e.g. `servo.tasks[0].kp` or `robots[0].file`.
        values: the values the key takes, written as in YAML (numbers, lists, maps, strings).
        settings: one list of `key=value` overrides per point of the axis, for several keys that
            change together (e.g. `[servo.tasks[0].kp=[900.0], servo.tasks[0].kv=[60.0]]`).
    """

    key: str = ""
    values: list[str] = dataclasses.field(default_factory=list)
    settings: list[list[str]] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class RandomParameter:
    """A number (or every number of a list) drawn at random in each draw.

    Attributes:
        key: a `--set` key whose value in the variation (after the grid's overrides) is a number or
            a list of numbers.
        distribution: `uniform` (δ uniform in [−spread, spread]) or `normal` (δ ~ N(0, spread²)).
        spread: the half width or standard deviation of δ.
        relative: the drawn value is value·(1 + δ) (a scale); false: value + δ (an offset, in the
            key's unit).
        per_element: draw one δ per element of a list (false: one δ for the whole list).
    """

    key: str = ""
    distribution: str = "uniform"
    spread: float = 0.2
    relative: bool = True
    per_element: bool = False


@dataclasses.dataclass
class RandomDraws:
    """Seeded random draws: `count` variations per grid point, the same draws at every point.

    Draw k of parameter j uses its own generator seeded with (seed, k, j), so a spec gives the same
    numbers on every machine and whatever else changes in it.
    """

    count: int = 0
    seed: int = 0
    parameters: list[RandomParameter] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class SweepSpec:
    """What a sweep runs: base scenarios × grid points × random draws.

    Attributes:
        name: the sweep's name (default: the spec file's stem).
        description: one sentence for the report page.
        scenarios: the base scenarios, built-in names or YAML files (relative to the spec file).
        overrides: `key=value` overrides applied to every variation first.
        grid: the grid's axes (none: one point).
        draws: random draws at every grid point (none: one variation per point).
    """

    name: str = ""
    description: str = ""
    scenarios: list[str] = dataclasses.field(default_factory=list)
    overrides: list[str] = dataclasses.field(default_factory=list)
    grid: list[GridAxis] = dataclasses.field(default_factory=list)
    draws: typing.Optional[RandomDraws] = None


@dataclasses.dataclass
class Variation:
    """One run of a sweep.

    Attributes:
        id: its name and folder, `v0000`, `v0001`, ... in the order of expansion.
        scenario: the base scenario it varies.
        overrides: every override applied to the base, in order.
    """

    id: str = ""
    scenario: str = ""
    overrides: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class ResolvedSweep:
    """`sweep.yaml`: the spec as written and every variation it expands to."""

    spec: SweepSpec = dataclasses.field(default_factory=SweepSpec)
    variations: list[Variation] = dataclasses.field(default_factory=list)


def load_sweep_spec(path: str | os.PathLike) -> SweepSpec:
    """Loads a sweep spec file; base scenario files are resolved relative to it.

    Raises:
        ValueError: a missing file, invalid YAML, an unknown key, or a bad setting, named as
            written in the spec.
    """
    import yaml

    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"sweep spec {str(path)!r} does not exist")
    try:
        tree = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as error:
        first = str(error).strip().splitlines()[0]
        raise ValueError(f"sweep spec {str(path)!r} is not valid YAML: {first}") from None
    if not isinstance(tree, dict):
        raise ValueError(f"sweep spec {str(path)!r} does not hold a YAML map")
    # Grid values may be any YAML value; they are kept as their YAML text (what `--set` parses).
    for k, axis in enumerate(tree.get("grid") or []):
        if isinstance(axis, dict) and isinstance(axis.get("values"), list):
            axis["values"] = [_yaml_text(value) for value in axis["values"]]
        elif isinstance(axis, dict) and "values" in axis:
            raise ValueError(f"grid[{k}].values={axis['values']!r} is not a list")
    try:
        spec = yaml_load_typed(schema=SweepSpec, data=yaml.safe_dump(tree))
    except Exception as error:
        first = str(error).strip().splitlines()[0]
        raise ValueError(f"sweep spec {str(path)!r}: {first}") from None
    if not spec.name:
        spec.name = path.stem
    builtins = builtin_scenarios()
    written_scenarios = list(spec.scenarios)
    spec.scenarios = [
        name if name in builtins or pathlib.Path(name).is_absolute() else str((path.parent / name).resolve())
        for name in spec.scenarios
    ]
    for k, (written, name) in enumerate(zip(written_scenarios, spec.scenarios)):
        if name not in builtins and not pathlib.Path(name).is_file():
            raise ValueError(
                f"scenarios[{k}]={written!r} is neither a built-in scenario ({', '.join(builtins)}) nor a file"
            )
    validate_sweep_spec(spec)
    return spec


def _yaml_text(value) -> str:
    """A value as one line of flow-style YAML, as it would be written after `--set key=`."""
    import yaml

    if isinstance(value, str):
        return value
    return yaml.safe_dump(value, default_flow_style=True, width=math.inf).strip().removesuffix("...").strip()


def validate_sweep_spec(spec: SweepSpec) -> None:
    """Checks the spec's own settings (the scenarios' are checked when a variation is resolved)."""
    if not spec.scenarios:
        raise ValueError("scenarios is empty: name at least one base scenario")
    for k, axis in enumerate(spec.grid):
        if bool(axis.key) == bool(axis.settings):
            raise ValueError(f"grid[{k}]: give either key and values, or settings")
        if axis.key:
            parse_key(axis.key, where=f"grid[{k}].key={axis.key!r}")
            if not axis.values:
                raise ValueError(f"grid[{k}].values is empty: give the values of {axis.key!r}")
        if axis.values and not axis.key:
            raise ValueError(f"grid[{k}].values needs a key")
        for j, setting in enumerate(axis.settings):
            for override in setting:
                if "=" not in override:
                    raise ValueError(f"grid[{k}].settings[{j}]: {override!r} is not of the form key=value")
    if spec.draws is not None:
        draws = spec.draws
        if draws.count < 1:
            raise ValueError(f"draws.count={draws.count!r} must be at least 1")
        if not draws.parameters:
            raise ValueError("draws.parameters is empty: name at least one key to draw")
        for j, parameter in enumerate(draws.parameters):
            where = f"draws.parameters[{j}]"
            parse_key(parameter.key, where=f"{where}.key={parameter.key!r}")
            if parameter.distribution not in ("uniform", "normal"):
                raise ValueError(f"{where}.distribution={parameter.distribution!r} is not uniform or normal")
            if not (math.isfinite(parameter.spread) and parameter.spread >= 0):
                raise ValueError(f"{where}.spread={parameter.spread!r} must be finite and non-negative")


# --------------------------------------------------------------------------------------------
# Expansion: the spec's variations, each a base scenario and a list of overrides.


def expand_variations(spec: SweepSpec) -> list[Variation]:
    """Every variation of the spec, in order: scenarios, then grid points, then draws.

    Random draws are resolved here, against each variation's value of the key (after the spec's
    and the grid point's overrides), and written as overrides with exact (round-trip) numbers.

    Raises:
        ValueError: a draw whose key holds no number in a base scenario, naming the parameter.
    """
    axes = []
    for axis in spec.grid:
        if axis.key:
            axes.append([[f"{axis.key}={value}"] for value in axis.values])
        else:
            axes.append([list(setting) for setting in axis.settings])
    points = [sum(point, []) for point in itertools.product(*axes)] if axes else [[]]
    variations = []
    for scenario in spec.scenarios:
        for point in points:
            overrides = [*spec.overrides, *point]
            for drawn in _draws(spec.draws, scenario, overrides):
                variations.append(
                    Variation(id=f"v{len(variations):04d}", scenario=scenario, overrides=[*overrides, *drawn])
                )
    return variations


def _draws(draws: RandomDraws | None, scenario: str, overrides: list[str]) -> Iterator[list[str]]:
    if draws is None:
        yield []
        return
    try:
        base = load_scenario(scenario, overrides)
    except ValueError as error:
        raise ValueError(f"draws on {scenario} with {overrides}: {error}") from None
    values = []
    for j, parameter in enumerate(draws.parameters):
        value = _value_at(base, parameter.key, where=f"draws.parameters[{j}].key={parameter.key!r}")
        values.append(value)
    for k in range(draws.count):
        drawn = []
        for j, (parameter, value) in enumerate(zip(draws.parameters, values)):
            rng = np.random.default_rng([draws.seed, k, j])
            array = np.atleast_1d(np.asarray(value, dtype=float))
            size = array.size if parameter.per_element else 1
            if parameter.distribution == "uniform":
                delta = rng.uniform(-parameter.spread, parameter.spread, size)
            else:
                delta = rng.normal(0.0, parameter.spread, size)
            new = array * (1.0 + delta) if parameter.relative else array + delta
            text = repr(float(new[0])) if np.ndim(value) == 0 else "[" + ", ".join(repr(float(x)) for x in new) + "]"
            drawn.append(f"{parameter.key}={text}")
        yield drawn


def _value_at(scenario: Scenario, key: str, *, where: str):
    """The number or list of numbers at a `--set` key of a resolved scenario."""
    node = scenario
    for part in parse_key(key, where=where):
        try:
            if isinstance(part, int):
                node = node[part]
            elif isinstance(node, dict):
                node = node[part]
            else:
                node = getattr(node, part)
        except (IndexError, KeyError, AttributeError, TypeError):
            raise ValueError(f"{where}: the scenario {scenario.name!r} has no {part!r} there") from None
    if isinstance(node, np.ndarray):
        node = node.tolist()
    numbers = node if isinstance(node, list) else [node]
    if not numbers or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in numbers):
        raise ValueError(f"{where}: the value {node!r} is not a number or a list of numbers")
    return node


# --------------------------------------------------------------------------------------------
# Tasks and the engine.


@dataclasses.dataclass
class RunTask:
    """What a worker needs for one run: the resolved scenario as YAML text and its folder."""

    id: str
    scenario_yaml: str
    out_dir: str
    replay: bool = False  # also write replay.html (about 2 MB a run)


@dataclasses.dataclass
class RunOutcome:
    """A task's result: `done` with its metrics (as metrics.json holds them) or `failed` with one line.

    `skipped` is true for a run found finished in its folder and not simulated again. `files` holds
    the run's files (name -> bytes) on their way from the worker to the client.
    """

    id: str
    status: str
    error: str = ""
    metrics: dict = dataclasses.field(default_factory=dict)
    skipped: bool = False
    files: dict = dataclasses.field(default_factory=dict, repr=False)


def run_task(task: RunTask) -> RunOutcome:
    """Loads, builds and simulates one task's scenario (on a worker).

    The run is written into a temporary folder of the worker's and its files come back in the
    outcome; the client writes them into `task.out_dir` (`publish_run`). So a cluster's workers
    need no file system in common with the client, only opspace and the model files.
    """
    from opspace.diagrams.run import run_scenario

    with tempfile.TemporaryDirectory(prefix="opspace-run-") as folder:
        folder = pathlib.Path(folder)
        try:
            scenario = yaml_load_typed(schema=Scenario, data=task.scenario_yaml)
            validate_scenario(scenario)
            run_scenario(scenario, folder, replay=task.replay)
            files = {path.name: path.read_bytes() for path in folder.iterdir() if path.is_file()}
            metrics = json.loads(files["metrics.json"])
        except (Exception, SystemExit) as error:  # pydrake's setters raise SystemExit on NaN
            return RunOutcome(id=task.id, status="failed", error=error_line(error))
    return RunOutcome(id=task.id, status="done", metrics=metrics, files=files)


def publish_run(out_dir: str | os.PathLike, files: dict) -> None:
    """Writes a run's files into its folder so that a half-written folder never looks finished:
    the old metrics.json goes first, the new one comes last."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    staging = pathlib.Path(tempfile.mkdtemp(prefix=".staging-", dir=out_dir))
    try:
        for name, data in files.items():
            (staging / name).write_bytes(data)
        (out_dir / "metrics.json").unlink(missing_ok=True)
        for name in sorted(files, key=lambda name: name == "metrics.json"):  # metrics.json last
            os.replace(staging / name, out_dir / name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def error_line(error: BaseException) -> str:
    lines = [line for line in str(error).strip().splitlines() if line.strip()]
    return f"{type(error).__name__}: {lines[0].strip() if lines else ''}".rstrip(": ")


def finished_metrics(task: RunTask) -> dict | None:
    """The metrics of a complete run folder whose scenario.yaml is the task's; None otherwise."""
    folder = pathlib.Path(task.out_dir)
    if not all((folder / name).is_file() for name in RUN_FILES):
        return None
    try:
        if (folder / "scenario.yaml").read_text() != task.scenario_yaml:
            return None
        return json.loads((folder / "metrics.json").read_text())
    except (OSError, ValueError):
        return None


@contextlib.contextmanager
def engine(*, scheduler: str | None = None, workers: int | None = None) -> Iterator[typing.Any]:
    """A Dask Client for the runs, closed on exit; None for serial runs in this process.

    Args:
        scheduler: the address of an existing cluster's scheduler (`tcp://host:8786`); its
            workers need opspace installed (the same version) and its model files.
        workers: with no scheduler, the worker processes of a LocalCluster on this machine, one
            thread each (default: one per core); 0 runs everything serially in this process.
    """
    if scheduler is None and workers == 0:
        yield None
        return
    from distributed import Client, LocalCluster

    # The engine's own lines (workers starting and stopping) are not the user's business; what
    # happens to a task is in its outcome.
    logging.getLogger("distributed").setLevel(logging.ERROR)
    if scheduler is not None:
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    if workers is not None and workers < 0:
        raise ValueError(f"--workers={workers} must be 0 (serial) or more")
    count = workers or os.cpu_count() or 1
    # A worker's import of pydrake and its diagrams takes a few seconds; the nanny restarts a
    # killed worker, and the scheduler moves its task to another.
    cluster = LocalCluster(
        n_workers=count, threads_per_worker=1, processes=True, dashboard_address=":0", memory_limit=0
    )
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def map_runs(
    tasks: Sequence[RunTask],
    *,
    client=None,
    skip_finished: bool = True,
    refused: int = 0,
    progress: Callable[[str], None] | None = None,
    on_outcome: Callable[[RunOutcome], None] | None = None,
) -> list[RunOutcome]:
    """Runs every task on the client's cluster (serially in this process with none).

    A task whose folder already holds its finished run is skipped (`skip_finished`). A task that
    fails, or whose worker dies more often than the scheduler allows, gives a `failed` outcome
    with its one-line error; the others go on. Outcomes come back in the order of `tasks`.

    Args:
        refused: variations refused before any task was made, counted as failed in the
            progress lines.
        progress: called with a line (done, running, failed, time left) as runs finish, and every
            PROGRESS_PERIOD s meanwhile.
        on_outcome: called with each outcome as it arrives.
    """
    outcomes: dict[str, RunOutcome] = {}
    pending: list[RunTask] = []
    for task in tasks:
        metrics = finished_metrics(task) if skip_finished else None
        if metrics is not None:
            outcomes[task.id] = RunOutcome(id=task.id, status="done", metrics=metrics, skipped=True)
        else:
            pending.append(task)
    meter = _Progress(total=len(tasks) + refused, skipped=len(outcomes), refused=refused, report=progress)

    folders = {task.id: task.out_dir for task in pending}

    def arrived(outcome: RunOutcome) -> None:
        if outcome.status == "done":
            publish_run(folders[outcome.id], outcome.files)
            outcome.files = {}
        outcomes[outcome.id] = outcome
        meter.count(outcome)
        if on_outcome is not None:
            on_outcome(outcome)

    if client is None:
        meter.line(running=min(1, len(pending)))
        for task in pending:
            arrived(run_task(task))
            if meter.finished < len(pending):
                meter.line(running=1)
    elif pending:
        from distributed import wait

        batch = uuid.uuid4().hex[:8]
        futures = {
            client.submit(run_task, task, key=f"opspace-run-{task.id}-{batch}", pure=False, retries=0): task
            for task in pending
        }
        slots = max(1, sum(client.nthreads().values()))
        waiting = set(futures)
        meter.line(running=min(len(waiting), slots))
        while waiting:
            try:
                finished, waiting = wait(waiting, timeout=PROGRESS_PERIOD, return_when="FIRST_COMPLETED")
            except TimeoutError:  # nothing finished meanwhile
                meter.line(running=min(len(waiting), slots))
                continue
            for future in finished:
                task = futures[future]
                if future.status == "finished":
                    arrived(future.result())
                else:  # the task never returned: e.g. KilledWorker after its workers died
                    arrived(RunOutcome(id=task.id, status="failed", error=error_line(future.exception())))
                future.release()
            if waiting:
                meter.line(running=min(len(waiting), slots))
    if pending:
        meter.line(running=0, final=True)
    return [outcomes[task.id] for task in tasks]


class _Progress:
    """Counts outcomes and writes the progress lines."""

    def __init__(self, *, total: int, skipped: int, refused: int, report):
        self.total, self.skipped, self.refused, self.report = total, skipped, refused, report
        self.done = self.failed = 0
        self.start = time.perf_counter()

    def count(self, outcome: RunOutcome) -> None:
        if outcome.status == "done":
            self.done += 1
        else:
            self.failed += 1

    @property
    def finished(self) -> int:
        return self.done + self.failed

    def line(self, *, running: int, final: bool = False) -> None:
        if self.report is None:
            return
        finished = self.finished
        left = self.total - self.skipped - self.refused - finished
        elapsed = time.perf_counter() - self.start
        if final:
            eta = f"took {_duration(elapsed)}"
        elif left == 0:
            eta = "0 s left"
        elif finished:
            eta = f"~{_duration(elapsed / finished * left)} left"
        else:
            eta = "time left unknown"
        skipped = f" (+{self.skipped} finished before)" if self.skipped else ""
        self.report(
            f"{self.done + self.skipped}/{self.total} done{skipped}, {running} running, "
            f"{self.failed + self.refused} failed, {eta}"
        )


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds // 60 % 60:02d} min"


# --------------------------------------------------------------------------------------------
# The sweep.


@dataclasses.dataclass
class SweepResult:
    """What `run_sweep` wrote: the folder, the variations and their outcomes (in order)."""

    out_dir: pathlib.Path
    variations: list[Variation]
    outcomes: list[RunOutcome]

    @property
    def failed(self) -> list[RunOutcome]:
        return [outcome for outcome in self.outcomes if outcome.status != "done"]


def run_sweep(
    spec: SweepSpec,
    out_dir: str | os.PathLike,
    *,
    client=None,
    progress: Callable[[str], None] | None = None,
    on_outcome: Callable[[RunOutcome], None] | None = None,
    report: bool = True,
) -> SweepResult:
    """Runs every variation of `spec` into `out_dir/<id>/` and writes sweep.yaml, sweep.csv and
    the report page `sweep_report.pdf`.

    A variation whose overrides do not give a valid scenario is `failed` with its one-line error
    and not run; finished variations (a complete folder with the same scenario.yaml) are kept.
    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    variations = expand_variations(spec)
    _write_atomically(out_dir / SWEEP_RESOLVED, yaml_dump_typed(ResolvedSweep(spec=spec, variations=variations)))
    tasks, refused = [], {}
    for variation in variations:
        try:
            scenario = load_scenario(variation.scenario, variation.overrides)
        except ValueError as error:
            refused[variation.id] = RunOutcome(id=variation.id, status="failed", error=error_line(error))
            continue
        tasks.append(
            RunTask(id=variation.id, scenario_yaml=yaml_dump_typed(scenario), out_dir=str(out_dir / variation.id))
        )
    for outcome in refused.values():
        if progress is not None:
            progress(f"{outcome.id}: {outcome.error}")
        if on_outcome is not None:
            on_outcome(outcome)

    def arrived(outcome: RunOutcome) -> None:
        if outcome.status != "done" and progress is not None:
            progress(f"{outcome.id}: {outcome.error}")
        if on_outcome is not None:
            on_outcome(outcome)

    ran = {o.id: o for o in map_runs(tasks, client=client, refused=len(refused), progress=progress, on_outcome=arrived)}
    outcomes = [ran.get(v.id) or refused[v.id] for v in variations]
    write_sweep_table(out_dir / SWEEP_TABLE, variations, outcomes)
    if report:
        from opspace.reports.sweep_page import write_sweep_report

        write_sweep_report(out_dir)
    return SweepResult(out_dir=out_dir, variations=variations, outcomes=outcomes)


def write_sweep_table(path: pathlib.Path, variations: Sequence[Variation], outcomes: Sequence[RunOutcome]) -> None:
    """sweep.csv: one row per variation: id, scenario, overrides (joined by `; `), status, error,
    then every metric any run reported (sorted by name; empty where a run has none)."""
    metric_names = sorted({name for outcome in outcomes for name in outcome.metrics})
    lines = _CsvLines()
    writer = csv.writer(lines, lineterminator="\n")
    writer.writerow(["id", "scenario", "overrides", "status", "error", *metric_names])
    for variation, outcome in zip(variations, outcomes):
        values = [_csv_value(outcome.metrics.get(name)) for name in metric_names]
        writer.writerow(
            [variation.id, variation.scenario, "; ".join(variation.overrides), outcome.status, outcome.error, *values]
        )
    _write_atomically(path, "".join(lines.parts))


class _CsvLines:
    def __init__(self):
        self.parts = []

    def write(self, text):
        self.parts.append(text)


def _csv_value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):  # a flag metric (torque_chatter): 0 or 1, numeric like the rest
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    return str(value)


def read_sweep_table(path: str | os.PathLike) -> list[dict]:
    """sweep.csv's rows as dicts; metrics as floats (NaN where empty), overrides as a list."""
    rows = []
    with open(path, newline="") as file:
        for row in csv.DictReader(file):
            parsed = dict(row)
            parsed["overrides"] = row["overrides"].split("; ") if row["overrides"] else []
            for name in row:
                if name not in ("id", "scenario", "overrides", "status", "error"):
                    parsed[name] = float(row[name]) if row[name] != "" else math.nan
            rows.append(parsed)
    return rows


def load_resolved_sweep(path: str | os.PathLike) -> ResolvedSweep:
    return yaml_load_typed(schema=ResolvedSweep, data=pathlib.Path(path).read_text())


def _write_atomically(path: pathlib.Path, text: str) -> None:
    temporary = path.with_name(f".{path.name}.{os.getpid()}-{uuid.uuid4().hex[:8]}.partial")
    try:
        temporary.write_text(text)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def comparable_metrics(metrics: dict) -> dict:
    """A run's metrics without the machine's timings (what serial and distributed runs share)."""
    return {name: value for name, value in copy.deepcopy(metrics).items() if name not in TIMING_METRICS}


def print_progress(line: str) -> None:
    print(f"sweep: {line}", file=sys.stderr, flush=True)
