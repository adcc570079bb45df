"""A run as the report's pages see it: what its folder holds, and what follows from its scenario.

Every page is drawn from the three files a run folder holds, `scenario.yaml`, `log.npz` and
`metrics.json`, never from the systems that simulated it, so any run can be redrawn, on any
machine that has its folder: the built-in report (`opspace report`) reads back the folders it has
just written, `opspace report RUN_DIR...` the folders a user gives, and both draw the same pages.

What a page needs of the controller's model (joint limits, effort limits, the singularity bound,
the dextrous joints, the allocator's kinematics) `RunModel` derives from the saved scenario as the
builder does (`make_controller_plant`, `diagrams.builder.controller_systems`: the systems
constructed, in no Diagram). The operational frames' rows and Ω need only the scenario
(`specification_matrices`, as the servo forms them), so the tracking pages draw even where the
robots' files are gone; what needs the model says so then.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import pathlib

import numpy as np

from opspace.diagrams.builder import build_diagram, controller_systems, operational_frames, task_frames
from opspace.diagrams.scenario import Scenario, load_scenario
from opspace.systems.operational_frames import OperationalFrameConfig
from opspace.systems.operational_space import (
    SPATIAL_DIRECTIONS,
    direction_indices,
    frame_rotation,
    specification_matrices,
)

RUN_FILES = ("scenario.yaml", "log.npz", "metrics.json")
# Arrays every page relies on (a log written by `opspace run` has them all).
REQUIRED_LOG_ARRAYS = ("time", "q", "tau", "p_desired", "p_measured")


def tasks_of_frames(scenario: Scenario) -> list:
    """The servo task of each task frame (one task entry may serve every frame)."""
    return scenario.servo.tasks_of_frames(len(task_frames(scenario)))


class FrameRows:
    """The operational directions of each frame and their slices in the stacked operational vector,
    from the frames' configuration alone (no plant): what `OperationalFrames` offers of them."""

    def __init__(self, configs: list[OperationalFrameConfig]):
        self.configs = list(configs)
        self._rows = [direction_indices(config.directions) for config in self.configs]
        starts = np.cumsum([0] + [len(rows) for rows in self._rows])
        self.slices = [slice(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:])]
        self.num_frames = len(self.configs)
        self.num_directions = int(starts[-1])

    def rows(self, k: int) -> np.ndarray:
        """The spatial rows (into [ω; v]) kept for frame k."""
        return self._rows[k]


class RunModel:
    """What the pages need of a run's controller, derived from its saved scenario.

    It offers what `diagrams.run.motion_position_errors` and `rotation_errors` ask of a servo
    (`operational_frames`, `task_frame_count`, `specification()`), from the scenario alone; the
    rest (`controller_plant`, the `controller`'s systems and what they tell: `torque_limits`,
    `singularity_bound`, `dextrous`, `allocator`; the `diagram`) is built on first use from the
    robots' files the scenario names, and raises where they cannot be loaded.
    """

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.augmented_object = scenario.object is not None
        self.frame_configs = operational_frames(scenario)
        self.operational_frames = FrameRows(self.frame_configs)
        self.task_frame_count = 1 if self.augmented_object else self.operational_frames.num_frames
        m = self.operational_frames.slices[self.task_frame_count - 1].stop
        self._Omega, self._Omega_bar = np.zeros((m, m)), np.zeros((m, m))
        for k, task in enumerate(tasks_of_frames(scenario)):
            s = self.operational_frames.slices[k]
            directions = [SPATIAL_DIRECTIONS[i] for i in self.operational_frames.rows(k)]
            self._Omega[s, s], self._Omega_bar[s, s] = specification_matrices(
                frame_rotation(task.task_frame_rpy), task.force_directions, directions
            )  # eq. (6), as the servo forms them

    def specification(self) -> tuple[np.ndarray, np.ndarray]:
        """(Ω, Ω̄) of eq. (6) over the stacked directions with references, world coordinates."""
        return self._Omega.copy(), self._Omega_bar.copy()

    @functools.cached_property
    def controller_plant(self):
        """The controller's model of the robots, as the run built it (its model errors included)."""
        from opspace.diagrams.robot import make_controller_plant

        return make_controller_plant(self.scenario.robots, model_error=self.scenario.controller_model)

    @functools.cached_property
    def controller(self):
        """The controller's systems (estimator, servo, dextrous section, allocator) constructed
        from the saved scenario on `controller_plant`, as the builder constructs them
        (`diagrams.builder.controller_systems`); in no Diagram, never simulated."""
        return controller_systems(self.scenario, self.controller_plant)

    @property
    def torque_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) effort limit per generalized velocity (±inf where unactuated)."""
        return self.controller.servo.torque_limits

    @property
    def singularity_bound(self) -> tuple[float, float]:
        """(M_max in kg, L in m) of the estimator's singularity bound."""
        estimator = self.controller.estimator
        return estimator.max_effective_inertia, estimator.characteristic_length

    @property
    def dextrous(self):
        """The DextrousNullSpace of the scenario's `dextrous` section (its joints and centre), or None."""
        return self.controller.dextrous

    @property
    def allocator(self):
        """The AugmentedObjectAllocator set up as the run's (its kinematics and QP), or None."""
        return self.controller.allocator

    @functools.cached_property
    def diagram(self):
        """The scenario's Diagram, built again from the saved scenario: for the block drawing only."""
        return build_diagram(scenario=self.scenario).diagram


@dataclasses.dataclass
class ScenarioRun:
    """One run as the report uses it: what its folder holds.

    Attributes:
        label: the run's name in the report (the scenario name, or e.g. `estimator.rate=50`).
        scenario: scenario.yaml, loaded (and validated) as `opspace run` loads a file.
        log: log.npz's arrays.
        metrics: metrics.json.
        out_dir: the run folder.
    """

    label: str
    scenario: Scenario
    log: dict
    metrics: dict
    out_dir: pathlib.Path

    @functools.cached_property
    def model(self) -> RunModel:
        """What the pages need of the controller, derived from `scenario`."""
        return RunModel(self.scenario)

    @functools.cached_property
    def model_note(self) -> str:
        """Why the controller's model cannot be loaded ('' when it can): the pages then label the
        joints from the log and leave out what needs the model."""
        try:
            plant = self.model.controller_plant
        except (ValueError, RuntimeError) as error:  # a file gone, or one Drake cannot parse
            return f"the robots' files could not be loaded ({error})"
        if plant.num_positions() != self.log["q"].shape[1]:
            return "the robots' files no longer match the log"
        return ""


def read_run(folder: pathlib.Path, *, label: str | None = None) -> ScenarioRun:
    """The run a folder holds (scenario.yaml, log.npz, metrics.json), checked.

    Raises:
        ValueError: a folder that does not exist, or is not a complete run, naming the folder and
            what is missing or unreadable.
    """
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        raise ValueError(f"run folder {str(folder)!r} does not exist (give folders `opspace run` wrote)")
    for name in RUN_FILES:
        if not (folder / name).is_file():
            raise ValueError(f"run folder {str(folder)!r} has no {name} (it is not a complete opspace run)")
    scenario = load_scenario(str(folder / "scenario.yaml"))
    try:
        with np.load(folder / "log.npz") as data:
            log = {key: data[key] for key in data.files}
    except (OSError, ValueError) as error:
        raise ValueError(f"run folder {str(folder)!r}: log.npz cannot be read: {error}") from None
    try:
        metrics = json.loads((folder / "metrics.json").read_text())
    except (OSError, ValueError) as error:
        raise ValueError(f"run folder {str(folder)!r}: metrics.json cannot be read: {error}") from None
    for key in REQUIRED_LOG_ARRAYS:
        if key not in log:
            raise ValueError(f"run folder {str(folder)!r}: log.npz has no {key!r} array")
    return ScenarioRun(
        label=label or scenario.name or folder.name, scenario=scenario, log=log, metrics=metrics, out_dir=folder
    )
