"""Compiled kernels: how the servo tick's cost grows with DoF and arms, and what a kernel costs to build.

Every timing is a ratio against a baseline measured in the same process, interleaved with it
(A B A B ..., the order rotated each round), over several rounds: median and spread (min, max).
Absolute timings are printed for information only.

Models (each the controller plant as the scenarios build it, the tool tips as operational frames):
    PUMA 560 (n = 6), KUKA iiwa 14 (n = 7), the torso with two iiwa arms (n = 16, two frames), and
    1, 2 and 3 PUMAs side by side in one controller (n = 6, 12, 18; one frame per arm).

Per model, one servo tick as the Simulator runs it (a lone servo with fixed inputs, advanced one
period; the estimator's model fixed at the same state), with the kernels on and off, against
Drake's C++ `InverseDynamicsController` evaluated at a new state of the same plant (idc_eval in
`bench_single_arm.py`).

Build cost (not a ratio: it is paid once per model and machine): deriving the closed forms,
emitting C, compiling it with `cc -O2`, into an empty cache directory; then loading it from the
cache, which is what every later run pays.

Usage:
    python benchmarks/bench_kernels.py [--rounds N] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import pathlib
import platform
import sys
import tempfile
import time

import numpy as np
import pydrake
from pydrake.common.schema import Transform
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import InverseDynamicsController

from opspace.diagrams.builder import operational_frames
from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig, load_scenario
from opspace.systems.compiled_kernel import load_kernel
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.operational_space import operational_space_model
from opspace.systems.servo import OperationalSpaceServo

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from bench_single_arm import spread, time_block, write_report  # noqa: E402

PUMA_URDF = "package://opspace_models/puma560/puma560.urdf"
PUMA_HOME = [0.0, 0.7854, -3.1416, 0.0, 0.7854, 0.0]
BLOCK_SECONDS = 0.02


def models():
    """name -> (controller plant, operational frames, servo config)."""
    result = {}
    for label, scenario_name in (("PUMA 560, n=6", "puma_free_motion"), ("iiwa 14, n=7", "iiwa_redundant")):
        scenario = load_scenario(scenario_name)
        result[label] = (make_controller_plant(scenario.robots), operational_frames(scenario), scenario.servo)
    scenario = load_scenario("torso_bimanual")
    result["torso + 2 iiwa, n=16"] = (
        make_controller_plant(scenario.robots),
        operational_frames(scenario),
        scenario.servo,
    )
    servo_config = load_scenario("puma_free_motion").servo
    for arms in (1, 2, 3):
        robots = [
            RobotConfig(
                name=f"arm{i}",
                file=PUMA_URDF,
                X_WB=Transform(translation=[1.5 * i, 0.0, 0.0]),
                initial_positions=PUMA_HOME,
            )
            for i in range(arms)
        ]
        frames = [OperationalFrameConfig(frame="tool_tip", model_instance=f"arm{i}") for i in range(arms)]
        label = f"{arms} PUMA{'s' if arms > 1 else ''}, n={6 * arms}"
        result[label] = (make_controller_plant(robots), frames, servo_config)
    return result


def lone_servo_tick(plant, frames, config, x, compiled: str):
    """A callable advancing a lone servo (fixed inputs) by one period, and what keeps it alive."""
    servo = OperationalSpaceServo(plant=plant, frames=frames, config=dataclasses.replace(config, compiled=compiled))
    if servo.compiled != (compiled == "auto"):
        raise RuntimeError(f"servo.compiled={compiled!r} did not take effect")
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, x)
    stacked = OperationalFrames(plant, frames)
    model = operational_space_model(
        time=0.0,
        q=x[: plant.num_positions()],
        A=plant.CalcMassMatrix(context),
        J=stacked.jacobian(context),
        g=-plant.CalcGravityGeneralizedForces(context),
        epsilon=1 / 500.0,
    )
    k = servo.task_frame_count
    desired = []
    for j in range(k):
        R_WO, p_WO = stacked.pose(context, j)
        desired.append(np.concatenate([R_WO.ravel(), p_WO + 0.01, np.zeros(12)]))
    simulator = Simulator(servo)
    servo_context = simulator.get_mutable_context()
    servo.get_estimated_state_input_port().FixValue(servo_context, x)
    servo.get_operational_model_input_port().FixValue(servo_context, model)
    servo.get_desired_motion_input_port().FixValue(servo_context, np.concatenate(desired))
    servo.get_desired_wrench_input_port().FixValue(servo_context, np.zeros(6 * k))
    servo.get_measured_wrench_input_port().FixValue(servo_context, np.zeros(6 * k))
    simulator.Initialize()
    period = 1.0 / config.rate

    def tick():
        simulator.AdvanceTo(servo_context.get_time() + period)

    tick()
    if not np.any(servo_context.get_discrete_state(0).get_value()):
        raise RuntimeError("the servo computed no torque")
    return tick, simulator


def idc_eval(plant, x, states):
    n = plant.num_velocities()
    controller = InverseDynamicsController(plant, [400.0] * n, [0.0] * n, [40.0] * n, True)
    context = controller.CreateDefaultContext()
    controller.get_input_port_desired_state().FixValue(context, x)
    controller.get_input_port_desired_acceleration().FixValue(context, np.zeros(n))
    estimated = controller.get_input_port_estimated_state().FixValue(context, x)
    control = controller.get_output_port_control()
    cycle = {"k": 0}

    def call():
        cycle["k"] = (cycle["k"] + 1) % len(states)
        estimated.GetMutableData().set_value(states[cycle["k"]])
        control.Eval(context)

    return call, (controller, context)


def build_cost(plant, frames) -> dict:
    """Derivation, emission, compilation into an empty cache; then one load from the cache."""
    previous = os.environ.get("OPSPACE_CACHE_DIR")
    with tempfile.TemporaryDirectory() as directory:
        os.environ["OPSPACE_CACHE_DIR"] = directory
        try:
            start = time.perf_counter()
            first = load_kernel(plant, frames)
            total = time.perf_counter() - start
            start = time.perf_counter()
            second = load_kernel(plant, frames)
            cached = time.perf_counter() - start
        finally:
            if previous is None:
                del os.environ["OPSPACE_CACHE_DIR"]
            else:
                os.environ["OPSPACE_CACHE_DIR"] = previous
    if first is None or second is None or not second.build.cached:
        raise RuntimeError("no kernel could be built (is cc on the PATH?)")
    build = first.build
    return {
        "derivation_s": build.derivation_seconds,
        "emission_s": build.emission_seconds,
        "compilation_s": build.compilation_seconds,
        "first_load_total_s": total,
        "cached_load_s": cached,
        "servo_operations": build.servo_operations,
        "estimator_operations": build.estimator_operations,
    }


def run(rounds: int) -> dict:
    rng = np.random.default_rng(0)
    results = {}
    for label, (plant, frames, config) in models().items():
        print(f"{label}: building", file=sys.stderr)
        cost = build_cost(plant, frames)
        q0 = plant.GetPositions(plant.CreateDefaultContext())
        states = [
            np.concatenate([q0 + rng.normal(scale=0.05, size=q0.size), rng.normal(scale=0.5, size=q0.size)])
            for _ in range(50)
        ]
        x = states[0]
        on, keep_on = lone_servo_tick(plant, frames, config, x, "auto")
        off, keep_off = lone_servo_tick(plant, frames, config, x, "never")
        idc, keep_idc = idc_eval(plant, x, states)
        calls = {"kernels on": on, "kernels off": off, "idc": idc}
        counts = {}
        for name, call in calls.items():
            time_block(call, 20)
            counts[name] = max(20, int(BLOCK_SECONDS / max(time_block(call, 50), 1e-7)))
        samples = {name: [] for name in calls}
        names = list(calls)
        for r in range(rounds):
            for name in names[r % 3 :] + names[: r % 3]:
                samples[name].append(time_block(calls[name], counts[name]))
        del keep_on, keep_off, keep_idc
        results[label] = {
            "num_velocities": plant.num_velocities(),
            "tick kernels on / IDC eval": spread(a / b for a, b in zip(samples["kernels on"], samples["idc"])),
            "tick kernels off / IDC eval": spread(a / b for a, b in zip(samples["kernels off"], samples["idc"])),
            "tick kernels on / off": spread(a / b for a, b in zip(samples["kernels on"], samples["kernels off"])),
            "absolute_us": {name: spread(1e6 * s for s in values) for name, values in samples.items()},
            "build": cost,
        }
    return results


def print_report(results: dict, rounds: int) -> None:
    print(f"\nServo tick (lone servo in a Simulator), {rounds} interleaved rounds; median [min, max]")
    head = f"{'model':<22} {'on / IDC':<22} {'off / IDC':<22} {'on / off':<22} µs on, off, IDC (info)"
    print(head)
    for label, r in results.items():
        cells = []
        for key in ("tick kernels on / IDC eval", "tick kernels off / IDC eval", "tick kernels on / off"):
            s = r[key]
            cells.append(f"{s['median']:.2f} [{s['min']:.2f}, {s['max']:.2f}]")
        a = r["absolute_us"]
        print(
            f"{label:<22} {cells[0]:<22} {cells[1]:<22} {cells[2]:<22} "
            f"{a['kernels on']['median']:.1f}, {a['kernels off']['median']:.1f}, {a['idc']['median']:.1f}"
        )
    print("\nBuild cost, once per model (s; operations after CSE: servo terms, estimator terms)")
    print(f"{'model':<22} {'derive':>7} {'emit':>6} {'compile':>8} {'total':>7} {'cached load':>12} {'ops':>12}")
    for label, r in results.items():
        b = r["build"]
        print(
            f"{label:<22} {b['derivation_s']:7.2f} {b['emission_s']:6.2f} {b['compilation_s']:8.2f} "
            f"{b['first_load_total_s']:7.2f} {b['cached_load_s']:12.4f} "
            f"{b['servo_operations']:>6}, {b['estimator_operations']}"
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15, help="interleaved rounds per model")
    parser.add_argument("--out", help="write the medians and spreads to this JSON file")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds={args.rounds} must be at least 1")
    start = time.perf_counter()
    results = run(args.rounds)
    report = {
        "benchmark": "bench_kernels",
        "drake_version": getattr(pydrake, "__version__", "unknown"),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "rounds": args.rounds,
        "models": results,
        "wall_time_of_benchmark": time.perf_counter() - start,
    }
    print_report(results, args.rounds)
    print(f"\n(benchmark took {report['wall_time_of_benchmark']:.0f} s)")
    write_report(report, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
