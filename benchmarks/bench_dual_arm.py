"""Dual-arm benchmark: dual_puma_object's real-time factor against one Drake C++ controller per arm.

The machine these run on is shared and noisy, so every timing is reported as a ratio against a
baseline measured in the same process, interleaved with it (A B A B ...), over several repeats: the
median ratio and its spread (min, max). Absolute timings are printed for information only.

Baseline (IDC run): the scenario's own simulated plant, built by `opspace.diagrams.builder.AddScenarioPlant`
(the plant config, both robots, the object and its weld constraints, directives), simulated for
the scenario's duration with a state and a torque logger at the scenario's logging period, under
one C++ `InverseDynamicsController` per arm. Each runs on a single-arm controller plant
(`make_controller_plant(scenario.robots[i])`, no object) with kp, kd = the servo's kp, kv and
ki = 0, and tracks the joint trajectory that our own run logged for that arm (a shape-preserving
cubic through the logged q, fed as desired state and acceleration by a C++ TrajectorySource, as
`bench_single_arm.py` does).

What is measured:
    1. the real-time-factor ratio ours/IDC of the scenario as it is, as before the augmented
       servo's kernel (BEFORE: its tick in Drake's evaluation, the allocator's kinematics from
       pydrake, OSQP every tick), with every kernel off, with `allocator=null` (the servo's
       natural split, no QP), with the estimator at 50 Hz, and with options (VARIANTS below):
       ratio = geometric mean of the IDC walls just before and after / our wall; each variant's
       tracking and effort metrics from the same run, and how far its torques are from "as is";
    2. where our run's time goes: every Python callback (servo, estimator, allocator with its
       kinematics and QP inside, grasp wrist sensors) timed in unprofiled runs, the rest of the
       wall time split by py-spy's shares of the native samples (plant step with the weld
       constraints, framework, loggers); and py-spy's own shares (native frames, 100 Hz) for
       one run of ours and one IDC run, in a child process, in µs per 1 ms step;
    3. on the logged ticks of our reference run, offline: the allocator's warm QP, the closed
       form, and an active-set fast path (below), timed interleaved on the same data; how often
       the closed form already satisfies every bound; how far the fast path is from the QP.

The fast path (prototyped here first; now in systems/ as `allocator.active_set_first`, on by
default, whose solve `MinimumEffortQP` does with `active_set_solution`): the allocator keeps last
tick's multipliers y in its state; the rows they name (plus Σ F_i = F⊕) are taken as active,
the equality-constrained problem on them is solved in closed form (F = P⁻¹Aᵀ(AP⁻¹Aᵀ)⁻¹b with
P = 2 blockdiag(J_i W J_iᵀ)), and the result is accepted only if it satisfies the KKT conditions
of the whole QP (every row within its bounds, every multiplier of the right sign), which for this
strictly convex QP makes it the QP's unique optimum; otherwise OSQP runs as before. With no
inequality active this is the closed form itself, so "skip the QP when the closed form satisfies
every bound" is its special case.

Usage:
    python benchmarks/bench_dual_arm.py [--repeats N] [--out FILE.json] [--set KEY=VALUE ...]
                                        [--no-breakdown] [--py-spy-rate HZ]

Also measured: per-call costs in hot loops (plant step, servo and allocator updates, one grasp
sensor, load_wrench), for ranking, and the options of VARIANTS with their effect on tracking.
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import gc
import json
import math
import pathlib
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import types

import numpy as np
import pydrake
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput, MatrixGain, Multiplexer, TrajectorySource

import opspace.diagrams.builder
import opspace.systems.operational_space
import opspace.systems.wrist_force_sensor
from opspace.diagrams.builder import AddScenarioPlant, build_diagram, load_inertia
from opspace.diagrams.robot import make_controller_plant, robot_instance
from opspace.diagrams.run import collect_log, compute_metrics
from opspace.diagrams.scenario import load_scenario
from opspace.systems.allocator import AugmentedObjectAllocator
from opspace.systems.estimator import DynamicParameterEstimator
from opspace.systems.force_allocation import (
    AllocationInfo,
    AllocationStatus,
    MinimumEffortQP,
    grasp_map,
    minimum_effort_wrenches,
)
from opspace.systems.servo import OperationalSpaceServo
from opspace.systems.wrist_force_sensor import WristForceSensor

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from bench_single_arm import format_spread, joint_gains, joint_trajectory, spread, timed_advance  # noqa: E402

SCENARIO = "dual_puma_object"
# The target for ours/IDC real-time factor at the scenario's own settings.
TARGET_RATIO = 0.4
# Tolerance of the bound checks on recomputed allocations: OSQP's (1e-6 + 1e-6 · tens of N).
BOUND_TOLERANCE = 1e-4

# Variants of ours: label -> (overrides, prototypes). "sensors" stands for removing every robot's
# sensor_joint (the grasp wrist sensors, which only feed the `grasp_wrenches` log here).
# Prototypes, applied by this benchmark without editing systems/: "fast_path" (the allocator's QP
# tries last tick's active set first, see ActiveSetFirstQP; now in systems/ as
# `allocator.active_set_first`) and "scalar_cross" (np.cross of 3-vectors replaced by scalar
# arithmetic; now in systems/ too). No variant uses them any more; they stay for the offline
# comparison (section 3) and the per-call rows.
# BEFORE is the code before the augmented servo's kernel: its tick in Drake's evaluation, the
# allocator's kinematics from pydrake and OSQP on every tick (the estimator compiled, as it was).
BEFORE = ["servo.compiled=never", "allocator.compiled=never", "allocator.active_set_first=false"]
VARIANTS = {
    "as is": ([], ()),
    "before: servo and allocator kinematics in Python, OSQP every tick": (BEFORE, ()),
    "kernels off (Drake's evaluation and numpy everywhere), OSQP every tick": (
        [*BEFORE, "estimator.compiled=never"],
        (),
    ),
    "allocator=null (natural split)": (["allocator=null"], ()),
    "estimator 50 Hz": (["estimator.rate=50"], ()),
    "option: allocator polish off": (["allocator.polish=false"], ()),
    "option: allocator.active_set_first=false (OSQP every tick)": (["allocator.active_set_first=false"], ()),
    "option: allocator.compiled=never (kinematics from pydrake)": (["allocator.compiled=never"], ()),
    "option: no grasp wrist sensors": (["sensors"], ()),
    "options together: no grasp sensors, estimator 50 Hz": (["sensors", "estimator.rate=50"], ()),
}


# ---------------------------------------------------------------------------------------------
# The active-set fast path (an option, prototyped here; see the module docstring).


class ActiveSetFirstQP:
    """Wraps a MinimumEffortQP: tries last tick's active set in closed form, verified, before OSQP.

    Same `solve` signature and results as MinimumEffortQP; `hits`/`calls` count the ticks the
    fast path answered.
    """

    def __init__(self, qp: MinimumEffortQP, *, weights, torque_lower, torque_upper, eps_abs, eps_rel):
        self.qp = qp
        self.m, self.N = qp.m, qp.N
        self.rows = qp.torque_rows
        self.weights = np.asarray(weights, dtype=float)
        self.lower, self.upper = np.asarray(torque_lower)[self.rows], np.asarray(torque_upper)[self.rows]
        self.eps_abs, self.eps_rel = eps_abs, eps_rel
        self.G = grasp_map(self.N, self.m)
        self.hits = self.calls = 0

    def __getattr__(self, name):
        return getattr(self.qp, name)

    def try_active_set(self, J, F_plus, E, internal_lower, internal_upper, y):
        """(F, y) on the active set that y names, or None when it is not the QP's optimum."""
        m, N = self.m, self.N
        mN = m * N
        y = np.asarray(y, dtype=float)
        scale = float(np.abs(y).max()) if y.size else 0.0
        if not scale > 0 or not math.isfinite(scale):
            return None
        inequality = J[:, self.rows].T
        lower, upper = self.lower, self.upper
        if E is not None:
            inequality = np.vstack([inequality, E])
            lower = np.concatenate([lower, internal_lower])
            upper = np.concatenate([upper, internal_upper])
        y_inequality = y[m:]
        active = np.abs(y_inequality) > 1e-6 * scale
        y_active = y_inequality[active]
        A = np.vstack([self.G, inequality[active]])
        b = np.concatenate([F_plus, np.where(y_active > 0, upper[active], lower[active])])
        blocks = J.reshape(N, m, -1)
        H = (blocks * self.weights) @ blocks.transpose(0, 2, 1)
        P_inverse = 0.5 * np.linalg.inv(H)  # P = 2 blockdiag(H_i)
        P_inverse_At = (P_inverse @ A.T.reshape(N, m, -1)).reshape(mN, -1)
        try:
            lam = np.linalg.solve(A @ P_inverse_At, b)
        except np.linalg.LinAlgError:
            return None
        F = P_inverse_At @ lam
        values = inequality @ F
        tolerance = self.eps_abs + self.eps_rel * max(float(np.abs(values).max(initial=0.0)), float(np.abs(b).max()))
        if np.any(values > upper + tolerance) or np.any(values < lower - tolerance):
            return None
        multipliers = -lam  # OSQP's convention: P F + Aᵀ y = 0, y > 0 at an upper bound
        sign_tolerance = 1e-9 * float(np.abs(multipliers).max())
        at_upper = multipliers[m:][y_active > 0]
        at_lower = multipliers[m:][y_active < 0]
        if np.any(at_upper < -sign_tolerance) or np.any(at_lower > sign_tolerance):
            return None
        y_full = np.zeros(y.size)
        y_full[:m] = multipliers[:m]
        y_full[m + np.flatnonzero(active)] = multipliers[m:]
        return F, y_full

    def solve(
        self, *, J, F_plus, E=None, internal_lower=None, internal_upper=None, warm_start=None, soft_warm_start=None
    ):
        self.calls += 1
        if warm_start is not None and math.isfinite(float(np.sum(J)) + float(np.sum(F_plus))):
            result = self.try_active_set(
                J, np.asarray(F_plus, dtype=float), E, internal_lower, internal_upper, warm_start[1]
            )
            if result is not None:
                self.hits += 1
                F, y = result
                return F, AllocationStatus.EXACT, AllocationInfo(completed=True, y=y, F=F, F_plus=F_plus)
        return self.qp.solve(
            J=J,
            F_plus=F_plus,
            E=E,
            internal_lower=internal_lower,
            internal_upper=internal_upper,
            warm_start=warm_start,
            soft_warm_start=soft_warm_start,
        )


class FastPathAllocator(AugmentedObjectAllocator):
    """The AugmentedObjectAllocator with its QP wrapped by ActiveSetFirstQP (benchmark prototype:
    it reaches into the allocator's private `_qp` and `_config`)."""

    instances: list = []

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        lower, upper = self.torque_limits
        self._qp = ActiveSetFirstQP(
            self._qp,
            weights=self.joint_weights,
            torque_lower=lower,
            torque_upper=upper,
            eps_abs=self._config.eps_abs,
            eps_rel=self._config.eps_rel,
        )
        FastPathAllocator.instances.append(self)


@contextlib.contextmanager
def fast_path_allocator():
    """While active, diagrams.builder builds FastPathAllocator in place of AugmentedObjectAllocator."""
    original = opspace.diagrams.builder.AugmentedObjectAllocator
    opspace.diagrams.builder.AugmentedObjectAllocator = FastPathAllocator
    try:
        yield
    finally:
        opspace.diagrams.builder.AugmentedObjectAllocator = original


def cross3(a, b, *args, **kwargs):
    """np.cross for two 3-vectors in scalar arithmetic (the same operations, so the same bits)."""
    if args or kwargs or np.shape(a) != (3,) or np.shape(b) != (3,):
        return np.cross(a, b, *args, **kwargs)
    a0, a1, a2 = np.asarray(a, dtype=float).tolist()
    b0, b1, b2 = np.asarray(b, dtype=float).tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


# The modules whose 3-vector cross products the "scalar_cross" prototype replaces, and the
# namespace they then see as `np`: numpy's, with `cross` changed.
SCALAR_CROSS_MODULES = (opspace.systems.operational_space, opspace.systems.wrist_force_sensor)
NUMPY_WITH_SCALAR_CROSS = types.ModuleType("numpy_with_scalar_cross")
NUMPY_WITH_SCALAR_CROSS.__dict__.update(np.__dict__)
NUMPY_WITH_SCALAR_CROSS.cross = cross3


@contextlib.contextmanager
def scalar_cross():
    """While active, `np.cross` in SCALAR_CROSS_MODULES is cross3 (their `np` is a copy of numpy's
    namespace with that one name changed; nothing else in the process sees it)."""
    originals = [module.np for module in SCALAR_CROSS_MODULES]
    for module in SCALAR_CROSS_MODULES:
        module.np = NUMPY_WITH_SCALAR_CROSS
    try:
        yield
    finally:
        for module, original in zip(SCALAR_CROSS_MODULES, originals):
            module.np = original


def prototypes(names, *, at: str):
    """The context managers of the prototypes `names` that act at build time or at run time."""
    stack = contextlib.ExitStack()
    if "fast_path" in names and at == "build":
        stack.enter_context(fast_path_allocator())
    if "scalar_cross" in names and at == "run":
        stack.enter_context(scalar_cross())
    return stack


# ---------------------------------------------------------------------------------------------
# Diagrams.


def sensor_overrides(scenario) -> list[str]:
    return [f'robots[{i}].sensor_joint=""' for i in range(len(scenario.robots))]


def variant_overrides(overrides, scenario) -> list[str]:
    result = []
    for item in overrides:
        result.extend(sensor_overrides(scenario) if item == "sensors" else [item])
    return result


def reference_run(scenario):
    """Our own run: warms everything up; returns (built, wall, log)."""
    built = build_diagram(scenario=scenario)
    wall, simulator = timed_advance(built.diagram, scenario.duration)
    built.simulator = simulator
    return built, wall, collect_log(built, scenario)


def arm_trajectories(built, scenario, log):
    """Each arm's logged joint positions, as a shape-preserving cubic (bench_single_arm's)."""
    plant = built.controller_plant
    trajectories = []
    for config in scenario.robots:
        instance = robot_instance(plant, config)
        q = np.array([plant.GetPositionsFromArray(instance, row) for row in log["q"]]).T
        trajectories.append(joint_trajectory(log["time"], q, q.shape[0]))
    return trajectories


def build_idc_diagram(scenario, trajectories):
    """The scenario's plant (robots, object, weld constraints) under one IDC per arm.

    Returns (diagram, plant, robots, state_logger); the state logger logs both arms' [q; v].
    """
    builder = DiagramBuilder()
    simulated = AddScenarioPlant(builder, scenario)
    plant, robots = simulated.plant, simulated.robots
    task = scenario.servo.tasks[0]
    kp, kd = joint_gains(task.kp, "kp"), joint_gains(task.kv, "kv")
    states, controls = [], []
    for i, (instance, config) in enumerate(zip(robots, scenario.robots)):
        controller_plant = make_controller_plant(config)
        n = controller_plant.num_velocities()
        controller = builder.AddSystem(
            InverseDynamicsController(controller_plant, [kp] * n, [0.0] * n, [kd] * n, has_reference_acceleration=True)
        )
        controller.set_name(f"{config.name}_inverse_dynamics_controller")
        source = builder.AddSystem(
            TrajectorySource(trajectories[i], output_derivative_order=2, zero_derivatives_beyond_limits=True)
        )
        split = builder.AddSystem(Demultiplexer([2 * n, n]))
        builder.Connect(source.get_output_port(), split.get_input_port())
        builder.Connect(split.get_output_port(0), controller.get_input_port_desired_state())
        builder.Connect(split.get_output_port(1), controller.get_input_port_desired_acceleration())
        state = plant.get_state_output_port(instance)
        builder.Connect(state, controller.get_input_port_estimated_state())
        to_actuation = builder.AddSystem(MatrixGain(np.linalg.pinv(controller_plant.MakeActuationMatrix())))
        builder.Connect(controller.get_output_port_control(), to_actuation.get_input_port())
        builder.Connect(to_actuation.get_output_port(), plant.get_actuation_input_port(instance))
        states.append(state)
        controls.append(controller.get_output_port_control())
    period = scenario.logging.period
    loggers = []
    for ports in (states, controls):
        mux = builder.AddSystem(Multiplexer([port.size() for port in ports]))
        for k, port in enumerate(ports):
            builder.Connect(port, mux.get_input_port(k))
        loggers.append(LogVectorOutput(mux.get_output_port(), builder, period))
    return builder.Build(), plant, robots, loggers[0]


def idc_tracking_error(diagram, plant, robots, logger, trajectories, duration) -> float:
    """Warm-up run of the IDC diagram; the largest joint error against the tracked trajectories, rad."""
    _, simulator = timed_advance(diagram, duration)
    log = logger.FindLog(simulator.get_context())
    data, error, row = log.data(), 0.0, 0
    for instance, trajectory in zip(robots, trajectories):
        nq, nv = plant.num_positions(instance), plant.num_velocities(instance)
        desired = np.column_stack([trajectory.value(t).ravel() for t in log.sample_times()])
        error = max(error, float(np.max(np.abs(data[row : row + nq] - desired))))
        row += nq + nv
    return error


# ---------------------------------------------------------------------------------------------
# 1. Real-time factor.


def build_variant(scenario_name, overrides, names):
    variant = load_scenario(scenario_name, overrides)
    FastPathAllocator.instances.clear()
    with prototypes(names, at="build"):
        built = build_diagram(scenario=variant)
    return variant, built, list(FastPathAllocator.instances)


def variant_quality(built, scenario, simulator, wall) -> tuple[dict, dict]:
    """Tracking, torque and internal-wrench numbers of one timed run of a variant, and its log."""
    built.simulator = simulator
    log = collect_log(built, scenario)
    metrics = compute_metrics(log, built, scenario, wall)
    quality = {
        key: metrics[key] for key in ("position_error_max", "rotation_error_max", "torque_ratio_max") if key in metrics
    }
    if "internal_wrench" in log:
        quality["internal_wrench_min"] = log["internal_wrench"].min(axis=0).tolist()
        quality["internal_wrench_max"] = log["internal_wrench"].max(axis=0).tolist()
        quality["softened_ticks"] = int(np.sum(log["allocation_status"] != 0))
    return quality, log


def run_rtf(scenario_name, base_overrides, scenario, trajectories, repeats: int, only=()) -> dict:
    duration = scenario.duration
    idc_diagram, idc_plant, idc_robots, idc_logger = build_idc_diagram(scenario, trajectories)
    tracking = idc_tracking_error(idc_diagram, idc_plant, idc_robots, idc_logger, trajectories, duration)
    variants = {}
    for label, (overrides, names) in VARIANTS.items():
        if only and label not in only and label != "as is":  # "as is" is every variant's reference
            continue
        resolved = [*base_overrides, *variant_overrides(overrides, scenario)]
        variant, built, fast = build_variant(scenario_name, resolved, names)
        variants[label] = {
            "overrides": resolved,
            "prototypes": list(names),
            "scenario": variant,
            "built": built,
            "fast": fast,
        }
    labels = list(variants)
    idc_walls = []
    walls = {label: [] for label in labels}
    ratios = {label: [] for label in labels}
    quality, logs = {}, {}
    for r in range(repeats):
        order = labels[r % len(labels) :] + labels[: r % len(labels)]
        before, _ = timed_advance(idc_diagram, duration)
        idc_walls.append(before)
        for label in order:
            entry = variants[label]
            for allocator in entry["fast"]:
                allocator._qp.hits = allocator._qp.calls = 0
            with prototypes(entry["prototypes"], at="run"):
                ours, simulator = timed_advance(entry["built"].diagram, duration)
            after, _ = timed_advance(idc_diagram, duration)
            idc_walls.append(after)
            walls[label].append(ours)
            ratios[label].append(math.sqrt(before * after) / ours)
            before = after
            if label not in quality:
                quality[label], logs[label] = variant_quality(entry["built"], entry["scenario"], simulator, ours)
                if entry["fast"]:
                    qp = entry["fast"][0]._qp
                    quality[label]["fast_path_hit_share"] = qp.hits / max(qp.calls, 1)
            del simulator
        print(f"  repeat {r + 1}/{repeats} done", file=sys.stderr)
    # How far each variant's applied torques are from the run as is (0 where only the cost changed).
    reference = logs["as is"]["tau"]
    for label in labels:
        tau = logs[label]["tau"]
        if tau.shape == reference.shape:
            quality[label]["tau_max_difference_vs_as_is"] = float(np.abs(tau - reference).max())
    result = {
        "duration": duration,
        "repeats": repeats,
        "target_ratio": TARGET_RATIO,
        "idc_max_joint_tracking_error": tracking,
        "idc_real_time_factor": spread(duration / w for w in idc_walls),
        "variants": {},
    }
    for label in labels:
        result["variants"][label] = {
            "overrides": variants[label]["overrides"],
            "prototypes": variants[label]["prototypes"],
            "ratio": spread(ratios[label]),
            "real_time_factor": spread(duration / w for w in walls[label]),
            "quality": quality[label],
        }
    return result


# ---------------------------------------------------------------------------------------------
# 2. Per-step breakdown with py-spy.

PROFILE_MARK = "_profiled_run"
# Runs of the scenario the py-spy child records (more samples at a low, less intrusive rate).
PROFILE_RUNS = 3
# Unprofiled runs of the timed breakdown (median).
TIMED_BREAKDOWN_RUNS = 3


def _profiled_run(diagram, duration):
    return timed_advance(diagram, duration)


def profile_child(kind: str, scenario_name: str, overrides) -> None:
    """Runs in the child process py-spy records: one run of ours or of the IDC, inside PROFILE_MARK."""
    scenario = load_scenario(scenario_name, overrides)
    built, _, log = reference_run(scenario)
    if kind == "ours":
        diagram = build_diagram(scenario=scenario).diagram
    else:
        diagram = build_idc_diagram(scenario, arm_trajectories(built, scenario, log))[0]
    wall = sum(_profiled_run(diagram, scenario.duration)[0] for _ in range(PROFILE_RUNS))
    print(json.dumps({"wall": wall}))


# (category, test on one stack frame); the first project frame on a stack decides, else the
# first native marker found.
PYTHON_CATEGORIES = (
    ("servo", "(systems/servo.py"),
    ("estimator", "(systems/estimator.py"),
    ("allocator", "(systems/allocator.py"),
    ("grasp wrist sensors", "(systems/wrist_force_sensor.py"),
    ("dextrous null space", "(systems/dextrous_null_space.py"),
)
NATIVE_CATEGORIES = (
    ("plant step (SAP, weld constraints)", "MultibodyPlant"),
    ("InverseDynamicsController", "InverseDynamics"),
    ("InverseDynamicsController", "PidController"),
    ("loggers", "VectorLogSink"),
    ("integrator, time advance (the IDC's PID state)", "RungeKutta"),
    ("integrator, time advance (the IDC's PID state)", "IntegratorBase"),
)


def categorize(frames: list[str]) -> str:
    for k, frame in enumerate(frames):
        for category, marker in PYTHON_CATEGORIES:
            if marker in frame:
                if category == "allocator":
                    deeper = frames[k:]
                    if any("CalcKinematics" in f for f in deeper):
                        return "allocator: kinematics (J, poses, E)"
                    if any("osqp" in f.lower() for f in deeper):
                        return "allocator: OSQP (update, solve)"
                    if any("MinimumEffortQP" in f for f in deeper):
                        return "allocator: QP assembly (scaling, values, bounds)"
                    return "allocator: rest (ports, checks, state writes)"
                return category
        if "(systems/" in frame or "(diagrams/" in frame:
            return "other Python"
    for category, marker in NATIVE_CATEGORIES:
        if any(marker in frame for frame in frames):
            return category
    return "framework (events, caches, state copies, pybind)"


def run_breakdown(scenario_name, overrides, rate: int, our_wall: float, idc_wall: float, steps: int) -> dict:
    py_spy = shutil.which("py-spy") or str(pathlib.Path(sys.executable).parent / "py-spy")
    if not pathlib.Path(py_spy).exists():
        return {"error": "py-spy not found"}
    result = {"sample_rate_hz": rate, "steps": steps, "profiled_runs": PROFILE_RUNS}
    for kind, wall in (("ours", our_wall), ("idc", idc_wall)):
        with tempfile.TemporaryDirectory() as folder:
            raw = pathlib.Path(folder) / "raw.txt"
            command = [
                py_spy,
                "record",
                "--native",
                "--format",
                "raw",
                "--rate",
                str(rate),
                "--output",
                str(raw),
                "--",
                sys.executable,
                __file__,
                "--profile-child",
                kind,
                "--scenario",
                scenario_name,
            ]
            for item in overrides:
                command += ["--set", item]
            completed = subprocess.run(command, capture_output=True, text=True)
            if completed.returncode != 0 or not raw.exists():
                return {"error": f"py-spy failed: {completed.stderr.strip()[-300:]}"}
            counts = collections.Counter()
            for line in raw.read_text().splitlines():
                stack, _, count = line.rpartition(" ")
                frames = stack.split(";")
                marks = [i for i, f in enumerate(frames) if PROFILE_MARK in f]
                if not marks:
                    continue
                counts[categorize(frames[marks[0] + 1 :])] += int(count)
            # py-spy writes its own lines to stdout too: the child's result is the JSON line.
            child = [line for line in completed.stdout.splitlines() if line.startswith('{"wall"')]
            profiled_wall = json.loads(child[-1])["wall"] if child else math.nan
        total = sum(counts.values())
        # µs per step from the sample shares, scaled to the median unprofiled wall time.
        result[kind] = {
            "samples": total,
            "profiled_wall": profiled_wall,
            "unprofiled_wall_median": wall,
            "categories": {
                category: {"share": count / total, "us_per_step": 1e6 * wall * count / total / steps}
                for category, count in counts.most_common()
            },
        }
    return result


# ---------------------------------------------------------------------------------------------
# 2b. The same breakdown measured in unprofiled runs: every Python callback timed.

# (class, method, category): the Python callbacks of our diagram, wrapped with a wall-clock timer
# at class level before the diagram is built (a LeafSystem binds its callbacks when it declares
# them). The allocator's kinematics and QP are timed inside its update.
TIMED_CALLBACKS = (
    (OperationalSpaceServo, "_update", "servo"),
    (DynamicParameterEstimator, "_update", "estimator"),
    (AugmentedObjectAllocator, "_update", "allocator"),
    (AugmentedObjectAllocator, "CalcKinematics", "allocator: kinematics (J, poses, E)"),
    (MinimumEffortQP, "solve", "allocator: QP (assembly and OSQP)"),
    (WristForceSensor, "_calc", "grasp wrist sensors"),
)
# The native categories among which the time outside every Python callback is split (py-spy's).
NATIVE_SPLIT = (
    "plant step (SAP, weld constraints)",
    "framework (events, caches, state copies, pybind)",
    "loggers",
    "integrator, time advance (the IDC's PID state)",
)


@contextlib.contextmanager
def timed_callbacks(totals: dict):
    """While active, TIMED_CALLBACKS add their wall time (s) and call count to `totals`."""
    originals = []
    for cls, name, category in TIMED_CALLBACKS:
        original = getattr(cls, name)
        originals.append((cls, name, original))
        totals.setdefault(category, [0.0, 0])

        def wrapper(*args, _original=original, _entry=totals[category], **kwargs):
            start = time.perf_counter()
            try:
                return _original(*args, **kwargs)
            finally:
                _entry[0] += time.perf_counter() - start
                _entry[1] += 1

        setattr(cls, name, wrapper)
    try:
        yield
    finally:
        for cls, name, original in originals:
            setattr(cls, name, original)


def run_timed_breakdown(scenario, runs: int, native_shares: dict | None) -> dict:
    """µs per plant step of each Python callback in `runs` unprofiled runs of ours (median), and the
    rest of the wall time, split among NATIVE_SPLIT by py-spy's shares of the native samples."""
    steps = round(scenario.duration / scenario.plant.time_step)
    per_run = []
    for _ in range(runs):
        totals = {}
        with timed_callbacks(totals):
            built = build_diagram(scenario=scenario)
            simulator = Simulator(built.diagram)
            simulator.Initialize()
            for entry in totals.values():
                entry[0], entry[1] = 0.0, 0
            start = time.perf_counter()
            simulator.AdvanceTo(scenario.duration)
            wall = time.perf_counter() - start
        us = {category: 1e6 * seconds / steps for category, (seconds, _) in totals.items()}
        calls = {category: count / steps for category, (_, count) in totals.items()}
        us["allocator: rest (ports, checks, state writes)"] = (
            us["allocator"] - us["allocator: kinematics (J, poses, E)"] - us["allocator: QP (assembly and OSQP)"]
        )
        python = us["servo"] + us["estimator"] + us["allocator"] + us["grasp wrist sensors"]
        us["outside Python callbacks"] = 1e6 * wall / steps - python
        us["total"] = 1e6 * wall / steps
        per_run.append((us, calls))
    categories = list(per_run[0][0])
    result = {
        "runs": runs,
        "steps": steps,
        "us_per_step": {c: statistics.median(run[0][c] for run in per_run) for c in categories},
        "calls_per_step": {c: statistics.median(run[1][c] for run in per_run) for c in per_run[0][1]},
    }
    if native_shares:
        shares = {c: native_shares.get(c, {"share": 0.0})["share"] for c in NATIVE_SPLIT}
        total_share = sum(shares.values())
        if total_share > 0:
            outside = result["us_per_step"]["outside Python callbacks"]
            result["outside_split_us_per_step"] = {c: outside * share / total_share for c, share in shares.items()}
    return result


# ---------------------------------------------------------------------------------------------
# Per-call costs in hot loops (they rank the costs; inside a simulation each runs slower).

PER_CALL_BLOCK_SECONDS = 0.02
PER_CALL_ROUNDS_PER_REPEAT = 6
PER_CALL_STATE_TIME = 0.8  # s: the state the per-call benchmarks start from (mid-way through the first move)


def time_block(call, count: int) -> float:
    start = time.perf_counter()
    for _ in range(count):
        call()
    return (time.perf_counter() - start) / count


def run_per_call(scenario, rounds: int) -> dict:
    """µs per call of the plant step, the servo and allocator updates, a grasp sensor, load_wrench."""
    built = build_diagram(scenario=scenario)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    root = simulator.get_mutable_context()
    plant = built.plant
    plant_context = plant.GetMyMutableContextFromRoot(root)
    states = []  # the whole plant's state (robots and object) every 10 ms of the first move
    for k in range(1, round(PER_CALL_STATE_TIME / 0.01) + 1):
        simulator.AdvanceTo(0.01 * k)
        states.append(plant.GetPositionsAndVelocities(plant_context).copy())
    benchmarks = {}
    plant_state = plant.AllocateContext().get_mutable_state()
    cycle = {"k": 0}

    def plant_step():
        cycle["k"] = (cycle["k"] + 1) % len(states)
        plant.SetPositionsAndVelocities(plant_context, states[cycle["k"]])
        plant.CalcForcedUnrestrictedUpdate(plant_context, plant_state)

    benchmarks["plant step (forced unrestricted update, new state)"] = plant_step
    plant.SetPositionsAndVelocities(plant_context, states[-1])
    for name, system in (("servo update", built.servo), ("allocator update", built.allocator)):
        context = system.GetMyMutableContextFromRoot(root)

        def update(system=system, context=context):
            context.get_mutable_discrete_state(0)  # invalidates the cached update, not the inputs
            system.EvalUniquePeriodicDiscreteUpdate(context)

        benchmarks[name] = update
    if built.diagram.HasSubsystemNamed("grasp_sensors"):
        sensor = built.diagram.GetSubsystemByName("grasp_sensors")
        sensor_context = sensor.GetMyContextFromRoot(root)
        sensor_output = sensor.AllocateOutput()
        benchmarks["grasp sensors output (every grasp, one system)"] = lambda: sensor.CalcOutput(
            sensor_context, sensor_output
        )
    load = load_inertia(scenario, built.object_body)
    R = RotationMatrix(RollPitchYaw(0.2, -0.1, 0.3)).matrix()
    omega, acceleration, gravity = np.array([0.3, -0.2, 0.5]), np.arange(6.0), np.array([0.0, 0.0, -9.81])
    benchmarks["load_wrench"] = lambda: opspace.systems.operational_space.load_wrench(
        load, R, omega, acceleration, gravity
    )
    benchmarks["load_wrench, scalar cross"] = lambda: _with_scalar_cross(
        opspace.systems.operational_space.load_wrench, load, R, omega, acceleration, gravity
    )
    names = list(benchmarks)
    counts = {}
    for name in names:
        time_block(benchmarks[name], 20)
        counts[name] = max(20, int(PER_CALL_BLOCK_SECONDS / max(time_block(benchmarks[name], 50), 1e-7)))
    samples = {name: [] for name in names}
    for r in range(rounds):
        for name in names[r % len(names) :] + names[: r % len(names)]:
            samples[name].append(time_block(benchmarks[name], counts[name]))
    del simulator
    step = samples[names[0]]
    return {
        "rounds": rounds,
        "absolute_us": {name: spread(1e6 * t for t in values) for name, values in samples.items()},
        "over_plant_step": {name: spread(a / b for a, b in zip(values, step)) for name, values in samples.items()},
    }


def _with_scalar_cross(function, *args):
    """function(*args) with the scalar_cross prototype in place (two attribute swaps per module)."""
    originals = [module.np for module in SCALAR_CROSS_MODULES]
    for module in SCALAR_CROSS_MODULES:
        module.np = NUMPY_WITH_SCALAR_CROSS
    try:
        return function(*args)
    finally:
        for module, original in zip(SCALAR_CROSS_MODULES, originals):
            module.np = original


# ---------------------------------------------------------------------------------------------
# 3. The allocation on the logged ticks, offline.


def logged_ticks(built, log):
    allocator = built.allocator
    bounds = allocator.internal_bounds
    ticks = []
    for i in range(1, len(log["time"])):  # the first sample is the initial state
        x = np.concatenate([log["q"][i], log["v"][i]])
        J, _, _, E = allocator.CalcKinematics(x)
        offset = E @ log["effector_dynamics"][i]
        lower, upper = (None, None) if bounds is None else (bounds[0] + offset, bounds[1] + offset)
        ticks.append(
            {
                "J": J,
                "E": E if bounds is not None else None,
                "F_plus": log["operational_force"][i],
                "lower": lower,
                "upper": upper,
                "F_logged": log["effector_wrenches"][i],
            }
        )
    return ticks


def within_bounds(allocator, tick, F) -> bool:
    lower, upper = allocator.torque_limits
    Gamma = tick["J"].T @ F
    if np.any(Gamma > upper + BOUND_TOLERANCE) or np.any(Gamma < lower - BOUND_TOLERANCE):
        return False
    if tick["E"] is None:
        return True
    internal = tick["E"] @ F
    return bool(
        np.all(internal >= tick["lower"] - BOUND_TOLERANCE) and np.all(internal <= tick["upper"] + BOUND_TOLERANCE)
    )


def run_offline(built, scenario, log) -> dict:
    """QP, closed form and fast path on the logged ticks: timings (interleaved), hit rates, agreement."""
    allocator, config = built.allocator, scenario.allocator
    ticks = logged_ticks(built, log)
    weights = allocator.joint_weights
    lower, upper = allocator.torque_limits
    qp = allocator.MakeQP()
    fast = ActiveSetFirstQP(
        allocator.MakeQP(),
        weights=weights,
        torque_lower=lower,
        torque_upper=upper,
        eps_abs=config.eps_abs,
        eps_rel=config.eps_rel,
    )

    def solve_qp(tick):
        return qp.solve(
            J=tick["J"], F_plus=tick["F_plus"], E=tick["E"], internal_lower=tick["lower"], internal_upper=tick["upper"]
        )

    def closed(tick):
        return minimum_effort_wrenches(tick["J"], weights, tick["F_plus"])

    def fast_path(tick, y):
        return fast.try_active_set(tick["J"], tick["F_plus"], tick["E"], tick["lower"], tick["upper"], y)

    solve_qp(ticks[0])
    times = {"qp": [], "closed": [], "fast path": []}
    hits, deviations, logged_deviations, closed_feasible = 0, [], [], 0
    y = None
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for k, tick in enumerate(ticks):
            calls = [("qp", solve_qp, (tick,)), ("closed", closed, (tick,))]
            if y is not None:
                calls.append(("fast path", fast_path, (tick, y)))
            shift = k % len(calls)
            results = {}
            for name, call, arguments in calls[shift:] + calls[:shift]:
                start = time.perf_counter_ns()
                results[name] = call(*arguments)
                times[name].append((time.perf_counter_ns() - start) * 1e-3)
            F, status, info = results["qp"]
            logged_deviations.append(float(np.abs(F - tick["F_logged"]).max() / np.abs(F).max()))
            closed_feasible += within_bounds(allocator, tick, results["closed"])
            if results.get("fast path") is not None:
                hits += 1
                deviations.append(float(np.abs(results["fast path"][0] - F).max() / np.abs(F).max()))
            y = info.y if status == AllocationStatus.EXACT else None
    finally:
        if gc_was_enabled:
            gc.enable()
    # Without the internal bounds, the closed form satisfies every bound (the torques are far from
    # their limits) and is then the QP's optimum: compare it with OSQP's polished solution.
    unbounded = allocator.MakeQP(internal_bounds=False)
    unbounded_feasible, unbounded_deviation = 0, 0.0
    for tick in ticks:
        F_closed = closed(tick)
        free = dict(tick, E=None)
        if within_bounds(allocator, free, F_closed):
            unbounded_feasible += 1
            F, _, _ = unbounded.solve(J=tick["J"], F_plus=tick["F_plus"])
            unbounded_deviation = max(unbounded_deviation, float(np.abs(F - F_closed).max() / np.abs(F).max()))
    count = len(ticks)
    median = {name: statistics.median(values) for name, values in times.items() if values}
    return {
        "ticks": count,
        "median_us": median,
        "p90_us": {name: float(np.percentile(values, 90)) for name, values in times.items() if values},
        "qp_over_closed": median["qp"] / median["closed"],
        "fast_over_qp": median["fast path"] / median["qp"],
        "fast_over_closed": median["fast path"] / median["closed"],
        "qp_vs_logged_max_relative": max(logged_deviations),
        "closed_form_within_every_bound_share": closed_feasible / count,
        "fast_path_hit_share": hits / max(count - 1, 1),
        "fast_path_vs_qp_max_relative": max(deviations) if deviations else float("nan"),
        "without_internal_bounds": {
            "closed_form_within_every_bound_share": unbounded_feasible / count,
            "closed_form_vs_qp_max_relative": unbounded_deviation,
        },
    }


# ---------------------------------------------------------------------------------------------
# Output.


def print_report(report: dict) -> None:
    offline = report["offline"]
    print(f"\nAllocation on the {offline['ticks']} logged ticks of our run (interleaved; µs, this machine, info):")
    for name, value in offline["median_us"].items():
        print(f"  {name:<10} median {value:6.1f} µs, p90 {offline['p90_us'][name]:6.1f} µs")
    print(
        f"  qp / closed {offline['qp_over_closed']:.2f}; fast path / qp {offline['fast_over_qp']:.2f}; "
        f"fast path / closed {offline['fast_over_closed']:.2f}"
    )
    print(f"  re-solved QP vs logged split: max relative difference {offline['qp_vs_logged_max_relative']:.1e}")
    print(
        f"  closed form within every bound on {100 * offline['closed_form_within_every_bound_share']:.1f} % of ticks"
        f" (without internal bounds: "
        f"{100 * offline['without_internal_bounds']['closed_form_within_every_bound_share']:.1f} %, there equal to "
        f"the QP to {offline['without_internal_bounds']['closed_form_vs_qp_max_relative']:.1e} relative)"
    )
    print(
        f"  fast path answered {100 * offline['fast_path_hit_share']:.1f} % of ticks, within "
        f"{offline['fast_path_vs_qp_max_relative']:.1e} (relative) of OSQP's polished solution"
    )

    per_call = report["per_call"]
    print(f"\nPer-call cost in hot loops ({per_call['rounds']} interleaved rounds; µs, info; ratio to the plant step):")
    for name, value in per_call["absolute_us"].items():
        print(f"  {name:<52} {format_spread(value, 1):<24} {format_spread(per_call['over_plant_step'][name], 2)}")

    rtf = report["real_time_factor"]
    print(
        f"\nReal-time factor, ours / one Drake InverseDynamicsController per arm ({rtf['repeats']} interleaved "
        f"repeats of {rtf['duration']:g} s simulated; target >= {rtf['target_ratio']}):"
    )
    width = max(len(label) for label in rtf["variants"])
    print(
        f"  {'variant':<{width}}  {'ratio median [min, max]':<26}  RTF   pos.err mm  rot.err mrad  |tau|/lim"
        "  internal [min, max]; max |tau - tau as is| N·m"
    )
    for label, v in rtf["variants"].items():
        q = v["quality"]
        internal = ""
        if "internal_wrench_min" in q:
            bounds = zip(q["internal_wrench_min"], q["internal_wrench_max"])
            internal = ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in bounds)
        position, rotation = 1e3 * q.get("position_error_max", math.nan), 1e3 * q.get("rotation_error_max", math.nan)
        print(
            f"  {label:<{width}}  {format_spread(v['ratio']):<26}  {v['real_time_factor']['median']:.2f}"
            f"  {position:9.4f}  {rotation:11.4f}  {q.get('torque_ratio_max', math.nan):9.3f}  {internal}"
            + (f"  Δτ {q['tau_max_difference_vs_as_is']:.1e}" if "tau_max_difference_vs_as_is" in q else "")
            + (f"  fast path {100 * q['fast_path_hit_share']:.1f} %" if "fast_path_hit_share" in q else "")
        )
    print(f"  IDC real-time factor (info): {format_spread(rtf['idc_real_time_factor'], 2)}")
    print(f"  IDC max joint tracking error of the logged trajectories: {rtf['idc_max_joint_tracking_error']:.2e} rad")

    breakdown = report.get("breakdown")
    timed = report.get("timed_breakdown")
    if timed:
        print(
            f"\nWhere our time goes, measured: every Python callback timed in {timed['runs']} unprofiled runs "
            f"(median), µs per {1e3 * report['time_step']:g} ms step (info):"
        )
        for category, value in timed["us_per_step"].items():
            calls = timed["calls_per_step"].get(category)
            print(f"  {category:<52} {value:7.1f} µs" + (f"  ({calls:.2f} calls per step)" if calls else ""))
        for category, value in timed.get("outside_split_us_per_step", {}).items():
            print(f"    of which {category:<43} {value:7.1f} µs (py-spy's share of the native samples)")
    if breakdown and "error" not in breakdown:
        for kind, title in (("ours", "ours (as is)"), ("idc", "IDC run")):
            b = breakdown[kind]
            print(
                f"\nWhere the time goes, {title}: py-spy {breakdown['sample_rate_hz']} Hz, {b['samples']} samples "
                f"over {breakdown['profiled_runs']} runs ({b['profiled_wall']:.1f} s profiled); share, and µs per "
                f"step = share × the median unprofiled wall {b['unprofiled_wall_median']:.2f} s (info):"
            )
            for category, c in b["categories"].items():
                print(f"  {category:<52} {100 * c['share']:5.1f} %  {c['us_per_step']:7.1f} µs")
    elif breakdown:
        print(f"\nbreakdown: {breakdown['error']}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="interleaved repeats of every whole-run timing")
    parser.add_argument("--out", help="write the medians and spreads to this JSON file")
    parser.add_argument("--scenario", default=SCENARIO, help="a scenario with a held object")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="scenario override for ours (every variant) and the IDC run's plant (repeatable)",
    )
    parser.add_argument("--no-breakdown", action="store_true", help="skip the py-spy breakdown")
    parser.add_argument(
        "--variant",
        action="append",
        default=[],
        choices=list(VARIANTS),
        metavar="LABEL",
        help="time only this variant of ours (repeatable; default: every one of VARIANTS)",
    )
    parser.add_argument(
        "--py-spy-rate",
        type=int,
        default=100,
        help="py-spy samples per second (higher rates slow the Python code more than the C++)",
    )
    parser.add_argument("--profile-child", choices=("ours", "idc"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.profile_child:
        profile_child(args.profile_child, args.scenario, args.set)
        return 0
    if args.repeats < 1:
        parser.error(f"--repeats={args.repeats} must be at least 1")
    start = time.perf_counter()
    try:
        scenario = load_scenario(args.scenario, args.set)
    except ValueError as error:
        parser.error(str(error))
    if scenario.object is None or scenario.allocator is None:
        parser.error(f"--scenario={args.scenario!r} needs a held object and an allocator")
    built, reference_wall, log = reference_run(scenario)
    print(f"{args.scenario}: reference run, {scenario.duration:g} s in {reference_wall:.2f} s", file=sys.stderr)
    trajectories = arm_trajectories(built, scenario, log)
    offline = run_offline(built, scenario, log)
    print("offline allocation timings done", file=sys.stderr)
    per_call = run_per_call(scenario, PER_CALL_ROUNDS_PER_REPEAT * args.repeats)
    print("per-call timings done", file=sys.stderr)
    rtf = run_rtf(args.scenario, args.set, scenario, trajectories, args.repeats, args.variant)
    report = {
        "benchmark": "bench_dual_arm",
        "scenario": args.scenario,
        "overrides": args.set,
        "drake_version": getattr(pydrake, "__version__", "unknown"),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "time_step": scenario.plant.time_step,
        "offline": offline,
        "per_call": per_call,
        "real_time_factor": rtf,
    }
    if not args.no_breakdown:
        steps = round(scenario.duration / scenario.plant.time_step)
        our_wall = scenario.duration / rtf["variants"]["as is"]["real_time_factor"]["median"]
        idc_wall = scenario.duration / rtf["idc_real_time_factor"]["median"]
        report["breakdown"] = run_breakdown(args.scenario, args.set, args.py_spy_rate, our_wall, idc_wall, steps)
        native = report["breakdown"].get("ours", {}).get("categories")
        report["timed_breakdown"] = run_timed_breakdown(scenario, TIMED_BREAKDOWN_RUNS, native)
    report["wall_time_of_benchmark"] = time.perf_counter() - start
    print_report(report)
    print(f"\n(benchmark took {report['wall_time_of_benchmark']:.0f} s)")
    if args.out:
        with open(args.out, "w") as file:
            json.dump(report, file, indent=2, default=float)
            file.write("\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
