"""How our cost grows with DoF and with arms: whole runs against Drake's C++ controller, and the tick.

Every timing is a ratio against a baseline measured in the same process, interleaved with it,
over several repeats: median and spread (min, max). Absolute timings are printed for information.

Models (each a scenario as `opspace run` builds it, the compiled kernels on, the default):
    n = 6:   puma_free_motion (1 PUMA 560, one 6-D frame);
    n = 7:   iiwa_redundant (KUKA iiwa 14, a posture task in the null space);
    n = 16:  torso_bimanual (a torso with two iiwa arms, two 6-D frames, a posture task);
    arms:    2 and 3 PUMAs, built here from puma_free_motion: the same robot, trajectory and gains
             per arm, the arms 2 m apart along y (each key pose moved with its arm), one
             controller for all (n = 12, 18; one 6-D frame per arm).

Whole run (the real-time factor, as bench_single_arm.py): ours, then Drake's
`InverseDynamicsController` on the same controller plant (every robot of the scenario) and the
same simulated station as ours (`AddSimulatedStation`), kp = the servo's
kp, kd = its kv, tracking the joint trajectory our run logged. Per repeat, every model in turn
(rotated): IDC, ours, IDC; ratio ours/IDC RTF = (geometric mean of the two IDC walls) / our wall.
"ours / ours 1 PUMA" is our wall per simulated second over the n = 6 run's of the same repeat.

Tick (hot loop, bench_kernels.py's method): the servo's tick as the Simulator runs it (a lone
servo with fixed inputs, advanced one period) against one discrete step of the scenario's
simulated plant at a new state, and against one C++ IDC evaluation at a new state; interleaved.

Usage:
    python benchmarks/bench_scaling.py [--repeats N] [--duration SECONDS] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import math
import pathlib
import platform
import sys
import time

import numpy as np
import pydrake
from pydrake.common.schema import Transform
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput, TrajectorySource

from opspace.diagrams.builder import AddSimulatedStation, build_diagram, operational_frames
from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import load_scenario, validate_scenario

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from bench_kernels import idc_eval, lone_servo_tick  # noqa: E402
from bench_single_arm import joint_gains, joint_trajectory, spread, time_block, timed_advance, write_report  # noqa: E402

# Distance between the arms of the several-arm models, m (the PUMA reaches about 0.9 m).
ARM_SPACING = 2.0
BLOCK_SECONDS = 0.02
TICK_ROUNDS_PER_REPEAT = 5


def several_pumas(arms: int, duration: float | None):
    """puma_free_motion with `arms` copies of its robot, frame and trajectory, ARM_SPACING apart."""
    base = load_scenario("puma_free_motion")
    scenario = copy.deepcopy(base)
    robot, frame, trajectory = base.robots[0], base.operational_frames[0], base.trajectories[0]
    scenario.robots, scenario.operational_frames, scenario.trajectories = [], [], []
    for i in range(arms):
        offset = np.array([0.0, ARM_SPACING * i, 0.0])
        scenario.robots.append(
            dataclasses.replace(copy.deepcopy(robot), name=f"puma{i}", X_WB=Transform(translation=offset))
        )
        scenario.operational_frames.append(dataclasses.replace(copy.deepcopy(frame), model_instance=f"puma{i}"))
        moved = copy.deepcopy(trajectory)
        for key in moved.key_poses:
            key.xyz = list(np.asarray(key.xyz) + offset)
        scenario.trajectories.append(moved)
    scenario.name = f"{arms}_pumas"
    if duration is not None:
        scenario.duration = duration
    validate_scenario(scenario)
    return scenario


def models(duration: float | None):
    overrides = [f"duration={duration!r}"] if duration is not None else []
    return {
        "PUMA 560, n=6 (1 arm)": load_scenario("puma_free_motion", overrides),
        "iiwa 14, n=7": load_scenario("iiwa_redundant", overrides),
        "torso + 2 iiwa, n=16": load_scenario("torso_bimanual", overrides),
        "2 PUMAs, n=12": several_pumas(2, duration),
        "3 PUMAs, n=18": several_pumas(3, duration),
    }


def build_idc(scenario, trajectory):
    """The scenario's simulated station under one C++ InverseDynamicsController for all its robots."""
    builder = DiagramBuilder()
    controller_plant = make_controller_plant(scenario.robots)
    station = AddSimulatedStation(builder, scenario, controller_plant=controller_plant)
    n = controller_plant.num_velocities()
    task = scenario.servo.tasks[0]
    kp, kd = joint_gains(task.kp, "kp"), joint_gains(task.kv, "kv")
    controller = builder.AddSystem(
        InverseDynamicsController(controller_plant, [kp] * n, [0.0] * n, [kd] * n, has_reference_acceleration=True)
    )
    source = builder.AddSystem(
        TrajectorySource(trajectory, output_derivative_order=2, zero_derivatives_beyond_limits=True)
    )
    split = builder.AddSystem(Demultiplexer([2 * n, n]))
    builder.Connect(source.get_output_port(), split.get_input_port())
    builder.Connect(split.get_output_port(0), controller.get_input_port_desired_state())
    builder.Connect(split.get_output_port(1), controller.get_input_port_desired_acceleration())
    builder.Connect(station.state, controller.get_input_port_estimated_state())
    builder.Connect(controller.get_output_port_control(), station.generalized_force)
    period = scenario.logging.period or scenario.plant.time_step
    logger = LogVectorOutput(station.state, builder, period)
    LogVectorOutput(controller.get_output_port_control(), builder, period)
    return builder.Build(), logger, controller_plant


def plant_step(built, states):
    """One discrete step of the built diagram's simulated plant at a new state per call."""
    plant = built.plant
    root = built.diagram.CreateDefaultContext()  # the plant's geometry query needs its SceneGraph
    context = plant.GetMyMutableContextFromRoot(root)
    state = plant.AllocateContext().get_mutable_state()
    discrete_values = plant.AllocateDiscreteVariables()
    cycle = {"k": 0}

    def unrestricted_step():
        cycle["k"] = (cycle["k"] + 1) % len(states)
        plant.SetPositionsAndVelocities(context, states[cycle["k"]])
        plant.CalcForcedUnrestrictedUpdate(context, state)
        return state.get_discrete_state().get_vector(0).get_value()

    def discrete_step():
        cycle["k"] = (cycle["k"] + 1) % len(states)
        plant.SetPositionsAndVelocities(context, states[cycle["k"]])
        plant.CalcForcedDiscreteVariableUpdate(context, discrete_values)
        return discrete_values.get_vector(0).get_value()

    for step in (unrestricted_step, discrete_step):
        before = states[(cycle["k"] + 1) % len(states)]
        if not np.array_equal(step(), before):
            return step, root
    raise RuntimeError("neither forced update of the plant steps it")


def run(repeats: int, duration: float | None) -> dict:
    rng = np.random.default_rng(0)
    entries = {}
    for label, scenario in models(duration).items():
        print(f"{label}: building", file=sys.stderr)
        built = build_diagram(scenario=scenario)
        wall, simulator = timed_advance(built.diagram, scenario.duration)  # also compiles or loads the kernels
        log = built.loggers["state"].FindLog(simulator.get_context())
        nq = built.controller_plant.num_positions()
        trajectory = joint_trajectory(log.sample_times(), log.data(), nq)
        idc_diagram, idc_logger, controller_plant = build_idc(scenario, trajectory)
        idc_wall, idc_simulator = timed_advance(idc_diagram, scenario.duration)
        idc_log = idc_logger.FindLog(idc_simulator.get_context())
        q_desired = np.column_stack([trajectory.value(t).ravel() for t in idc_log.sample_times()])
        idc_tracking = float(np.max(np.abs(idc_log.data()[:nq] - q_desired)))
        # Tick benchmarks at states near the initial one.
        plant = built.plant
        x0 = plant.GetPositionsAndVelocities(plant.CreateDefaultContext())
        plant_nq, plant_nv = plant.num_positions(), plant.num_velocities()
        plant_states = [
            x0 + np.r_[rng.normal(scale=0.02, size=plant_nq), rng.normal(scale=0.2, size=plant_nv)] for _ in range(50)
        ]
        controller_states = [
            np.r_[q + rng.normal(scale=0.05, size=nq), rng.normal(scale=0.5, size=nq)]
            for q in [controller_plant.GetPositions(controller_plant.CreateDefaultContext())] * 50
        ]
        tick, keep_tick = lone_servo_tick(
            built.controller_plant, operational_frames(scenario), scenario.servo, controller_states[0], "auto"
        )
        idc_call, keep_idc = idc_eval(built.controller_plant, controller_states[0], controller_states)
        step, keep_step = plant_step(built, plant_states)
        entries[label] = {
            "scenario": scenario,
            "built": built,
            "idc": idc_diagram,
            "num_velocities": built.controller_plant.num_velocities(),
            "idc_joint_tracking_error": idc_tracking,
            "calls": {"servo tick": tick, "plant step": step, "IDC eval": idc_call},
            "keep": (keep_tick, keep_idc, keep_step, simulator, idc_simulator),
        }
        del wall, idc_wall

    labels = list(entries)
    ours_walls = {label: [] for label in labels}
    idc_walls = {label: [] for label in labels}
    ratios = {label: [] for label in labels}
    tick_samples = {label: {name: [] for name in entries[label]["calls"]} for label in labels}
    counts = {}
    for label in labels:
        for name, call in entries[label]["calls"].items():
            time_block(call, 20)
            counts[(label, name)] = max(20, int(BLOCK_SECONDS / max(time_block(call, 50), 1e-7)))
    for r in range(repeats):
        order = labels[r % len(labels) :] + labels[: r % len(labels)]
        for label in order:
            entry = entries[label]
            duration_s = entry["scenario"].duration
            before, _ = timed_advance(entry["idc"], duration_s)
            ours, _ = timed_advance(entry["built"].diagram, duration_s)
            after, _ = timed_advance(entry["idc"], duration_s)
            ours_walls[label].append(ours / duration_s)
            idc_walls[label].append(math.sqrt(before * after) / duration_s)
            ratios[label].append(math.sqrt(before * after) / ours)
            names = list(entry["calls"])
            for round_ in range(TICK_ROUNDS_PER_REPEAT):
                shift = (r + round_) % len(names)
                for name in names[shift:] + names[:shift]:
                    tick_samples[label][name].append(time_block(entry["calls"][name], counts[(label, name)]))
    first = labels[0]
    results = {}
    for label in labels:
        ticks = tick_samples[label]
        results[label] = {
            "num_velocities": entries[label]["num_velocities"],
            "duration": entries[label]["scenario"].duration,
            "ours / IDC real-time factor": spread(ratios[label]),
            "ours / ours 1 PUMA (wall per simulated second)": spread(
                a / b for a, b in zip(ours_walls[label], ours_walls[first])
            ),
            "IDC / IDC 1 PUMA (wall per simulated second)": spread(
                a / b for a, b in zip(idc_walls[label], idc_walls[first])
            ),
            "servo tick / plant step": spread(a / b for a, b in zip(ticks["servo tick"], ticks["plant step"])),
            "servo tick / IDC eval": spread(a / b for a, b in zip(ticks["servo tick"], ticks["IDC eval"])),
            "real_time_factor_ours": spread(1.0 / w for w in ours_walls[label]),
            "real_time_factor_idc": spread(1.0 / w for w in idc_walls[label]),
            "absolute_us": {name: spread(1e6 * s for s in values) for name, values in ticks.items()},
            "idc_joint_tracking_error": entries[label]["idc_joint_tracking_error"],
        }
    return results


def _cell(s, digits=2) -> str:
    return f"{s['median']:.{digits}f} [{s['min']:.{digits}f}, {s['max']:.{digits}f}]"


def print_report(results: dict, repeats: int) -> None:
    print(f"\nWhole runs, {repeats} interleaved repeats; median [min, max]")
    columns = (
        "ours / IDC real-time factor",
        "ours / ours 1 PUMA (wall per simulated second)",
        "IDC / IDC 1 PUMA (wall per simulated second)",
    )
    print(f"{'model':<24} {'ours/IDC RTF':<22} {'ours cost / 1 PUMA':<22} {'IDC cost / 1 PUMA':<22} RTF ours, IDC")
    for label, r in results.items():
        cells = " ".join(f"{_cell(r[c], 3 if c == columns[0] else 2):<22}" for c in columns)
        print(
            f"{label:<24} {cells} {r['real_time_factor_ours']['median']:.2f}, {r['real_time_factor_idc']['median']:.2f}"
        )
    print("\nServo tick (lone servo in a Simulator, kernels on), hot loop; median [min, max]")
    print(f"{'model':<24} {'tick / plant step':<22} {'tick / IDC eval':<22} µs tick, plant step, IDC eval (info)")
    for label, r in results.items():
        a = r["absolute_us"]
        print(
            f"{label:<24} {_cell(r['servo tick / plant step']):<22} {_cell(r['servo tick / IDC eval']):<22} "
            f"{a['servo tick']['median']:.0f}, {a['plant step']['median']:.0f}, {a['IDC eval']['median']:.0f}"
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="interleaved repeats of every timing")
    parser.add_argument("--duration", type=float, help="simulated seconds of every run (default: each scenario's)")
    parser.add_argument("--out", help="write the medians and spreads to this JSON file")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats={args.repeats} must be at least 1")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        parser.error(f"--duration={args.duration} must be a positive number of seconds")
    start = time.perf_counter()
    results = run(args.repeats, args.duration)
    report = {
        "benchmark": "bench_scaling",
        "drake_version": getattr(pydrake, "__version__", "unknown"),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "repeats": args.repeats,
        "models": results,
        "wall_time_of_benchmark": time.perf_counter() - start,
    }
    print_report(results, args.repeats)
    print(f"\n(benchmark took {report['wall_time_of_benchmark']:.0f} s)")
    write_report(report, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
