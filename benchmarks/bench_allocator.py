"""Allocator benchmarks: the warm OSQP allocation against the closed-form minimum-effort split.

The machine these run on is shared and noisy, so every timing is a ratio against a baseline
measured in the same process, interleaved with it call by call (A B B A ...): the median over
rounds of (median QP time / median closed-form time) in each round, and its spread (min, max).
Absolute timings are printed for information only.

Baseline: `systems.force_allocation.minimum_effort_wrenches(J, W, F⊕)` on the same data, the
weighted pseudo-inverse F_i = H_i⁻¹ (Σ_j H_j⁻¹)⁻¹ F⊕ with H_i = J_i W J_iᵀ (numpy, batched).

Data: two PUMA 560s on pedestals 1.4 m apart facing each other, holding an object at O between
their tool tips (m = 6, n = 12, as tests/test_allocator.py builds them), along a sequence of
configurations q(t) = q0 + 0.05 sin(ωt + φ_j) rad and augmented forces F⊕(t) of about 80 N and
8 N·m; the sequence is run forward then backward so that consecutive ticks are always close, as
in a control loop. Jacobians and internal-wrench matrices are computed before timing.

Rows:
    qp / closed            MinimumEffortQP.solve, warm (the default settings: polish on, eps 1e-6),
                           no bound active (every tick equals the closed form).
    qp no polish / closed  the same with polish=False.
    qp active / closed     torque limits at 10 % of the PUMA's, so that bounds are active on part
                           of the sequence (and some ticks are softened: their cost is included).
    qp internal / closed   with a bounded (active) squeeze and twist, k = 2 internal rows.
    allocator update / closed  AugmentedObjectAllocator's periodic update through Drake's dispatch
                           (kinematics from its own plant context, the QP, the state writes).
    cold / warm qp         constructing a MinimumEffortQP and solving once (both OSQP setups),
                           against a warm solve; and cold / closed.

Usage:
    python benchmarks/bench_allocator.py [--rounds N] [--ticks T] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import gc
import pathlib
import platform
import statistics
import sys
import time

import numpy as np
import pydrake
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant

from opspace.diagrams.robot import add_robot
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.allocator import AugmentedObjectAllocator, AugmentedObjectAllocatorConfig
from opspace.systems.force_allocation import (
    AllocationStatus,
    MinimumEffortQP,
    effort_weights,
    internal_wrench_matrix,
    minimum_effort_wrenches,
)
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from bench_single_arm import spread, write_report  # noqa: E402

PUMA_URDF = "package://opspace_models/puma560/puma560.urdf"
PUMA_Q = np.array([0.362, -0.6223, 0.564, 2.7791, 1.5162, 0.3767])
# The target for the warm QP / closed form ratio.
TARGET_RATIO = 4.0
# Torque limits of the "active" row, as a fraction of the PUMA's.
ACTIVE_LIMIT_SCALE = 0.1


def two_pumas():
    """(plant, frame configs, q0): two PUMAs facing each other, O midway between the tool tips."""
    plant = MultibodyPlant(0.0)
    left = add_robot(
        plant,
        RobotConfig(name="left", file=PUMA_URDF, X_WB=Transform(RigidTransform([-0.7, 0, 0]))),
        with_geometry=False,
    )
    X_WB = Transform(RigidTransform(RollPitchYaw(0, 0, np.pi), [0.7, 0, 0]))
    right = add_robot(plant, RobotConfig(name="right", file=PUMA_URDF, X_WB=X_WB), with_geometry=False)
    plant.Finalize()
    q0 = np.concatenate([PUMA_Q, PUMA_Q])
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    tips = [plant.GetFrameByName("tool_tip", i).CalcPoseInWorld(context) for i in (left, right)]
    O = 0.5 * (tips[0].translation() + tips[1].translation())
    frames = [
        OperationalFrameConfig(
            frame="tool_tip", model_instance=plant.GetModelInstanceName(i), offset=(X.inverse() @ O).tolist()
        )
        for i, X in zip((left, right), tips)
    ]
    return plant, frames, q0


class Sequence:
    """The precomputed ticks: states, J, E and F⊕ along q(t), F⊕(t)."""

    def __init__(self, plant, frames, q0, ticks):
        context = plant.CreateDefaultContext()
        kinematics = OperationalFrames(plant, frames)
        rows = kinematics.rows(0)
        n = plant.num_velocities()
        phase = np.arange(q0.size)
        self.x, self.J, self.E, self.F_plus = [], [], [], []
        for k in range(ticks):
            t = 2 * np.pi * k / ticks
            q = q0 + 0.05 * np.sin(t + phase)
            plant.SetPositions(context, q)
            poses = kinematics.poses(context)
            O = np.mean([p for _, p in poses], axis=0)
            grasp = np.array([p - R @ np.asarray(f.offset) for (R, p), f in zip(poses, frames)])
            self.x.append(np.concatenate([q, np.zeros(n)]))
            self.J.append(kinematics.jacobian(context))
            self.E.append(internal_wrench_matrix(grasp, O, rows)[0])
            self.F_plus.append(
                np.array(
                    [
                        3 * np.sin(t),
                        2 * np.cos(2 * t),
                        1.0,
                        40 * np.sin(t),
                        -30 + 10 * np.cos(t),
                        80 + 20 * np.sin(3 * t),
                    ]
                )
            )
        self.ticks = ticks

    def order(self, round_index):
        """Forward on even rounds, backward on odd ones: consecutive ticks stay neighbours."""
        forward = list(range(self.ticks))
        return forward if round_index % 2 == 0 else forward[::-1]


def time_call(function, *args) -> tuple[float, object]:
    """(wall seconds, result) of one call."""
    start = time.perf_counter_ns()
    result = function(*args)
    return (time.perf_counter_ns() - start) * 1e-9, result


def run_ratio_row(name, sequence, make_solver, closed, rounds):
    """Interleaved, tick by tick: closed form and one solver call on the same tick's data.

    `make_solver()` returns solve(k) -> AllocationStatus, or (prepare(k), solve(k)) where
    prepare, untimed, sets up the tick's inputs.
    """
    solver = make_solver()
    prepare, solve = solver if isinstance(solver, tuple) else (lambda k: None, solver)
    prepare(0)
    solve(0)  # first call: OSQP setup, not timed
    ratios, qp_times, closed_times, statuses = [], [], [], []
    for r in range(rounds):
        qp_round, closed_round = [], []
        for position, k in enumerate(sequence.order(r)):
            prepare(k)
            if (position + r) % 2 == 0:
                closed_time, _ = time_call(closed, k)
                qp_time, status = time_call(solve, k)
            else:
                qp_time, status = time_call(solve, k)
                closed_time, _ = time_call(closed, k)
            qp_round.append(qp_time)
            closed_round.append(closed_time)
            statuses.append(status)
        ratios.append(statistics.median(qp_round) / statistics.median(closed_round))
        qp_times.extend(qp_round)
        closed_times.extend(closed_round)
    counts = {s.name: statuses.count(s) for s in AllocationStatus if statuses.count(s)}
    result = {
        "ratio": spread(ratios),
        "qp_seconds": spread(qp_times),
        "closed_seconds": spread(closed_times),
        "qp_p90_seconds": float(np.percentile(qp_times, 90)),
        "qp_max_seconds": max(qp_times),
        "statuses": counts,
    }
    print(f"  {name}: done ({result['ratio']['median']:.2f})", file=sys.stderr)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20, help="passes over the sequence per row")
    parser.add_argument("--ticks", type=int, default=200, help="ticks in the sequence")
    parser.add_argument("--out", help="write the medians and spreads to this JSON file")
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.ticks < 2:
        parser.error("--rounds must be at least 1 and --ticks at least 2")
    start = time.perf_counter()
    plant, frames, q0 = two_pumas()
    sequence = Sequence(plant, frames, q0, args.ticks)
    lower, upper = plant.GetEffortLowerLimits(), plant.GetEffortUpperLimits()
    weights = effort_weights(lower, upper)
    chains = [np.arange(6), np.arange(6, 12)]

    def closed(k):
        return minimum_effort_wrenches(sequence.J[k], weights, sequence.F_plus[k])

    def qp_solver(*, scale=1.0, internal=False, **settings):
        def make():
            qp = MinimumEffortQP(
                effector_joints=chains,
                weights=weights,
                torque_lower=scale * lower,
                torque_upper=scale * upper,
                num_directions=6,
                num_internal=2 if internal else 0,
                **settings,
            )
            setpoint, delta = np.array([30.0, 3.0]), np.array([1.0, 0.5])

            def solve(k):
                if internal:
                    return qp.solve(
                        J=sequence.J[k],
                        F_plus=sequence.F_plus[k],
                        E=sequence.E[k],
                        internal_lower=setpoint - delta,
                        internal_upper=setpoint + delta,
                    )[1]
                return qp.solve(J=sequence.J[k], F_plus=sequence.F_plus[k])[1]

            return solve

        return make

    def allocator_update():
        dut = AugmentedObjectAllocator(plant=plant, frames=frames, config=AugmentedObjectAllocatorConfig())
        context = dut.CreateDefaultContext()
        state_port, force_port = dut.get_estimated_state_input_port(), dut.get_augmented_force_input_port()
        status = dut.get_status_output_port()

        def prepare(k):
            state_port.FixValue(context, sequence.x[k])
            force_port.FixValue(context, sequence.F_plus[k])

        def update(k):
            # Drake's dispatch of the periodic update, written back as a Simulator would.
            context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
            return AllocationStatus(int(status.Eval(context)[0]))

        return prepare, update

    gc_was_enabled = gc.isenabled()
    gc.disable()
    rows = {}
    try:
        rows["qp / closed"] = run_ratio_row("qp", sequence, qp_solver(), closed, args.rounds)
        rows["qp no polish / closed"] = run_ratio_row(
            "qp no polish", sequence, qp_solver(polish=False), closed, args.rounds
        )
        rows["qp active / closed"] = run_ratio_row(
            "qp active", sequence, qp_solver(scale=ACTIVE_LIMIT_SCALE), closed, args.rounds
        )
        # How often a bound is active: the closed form leaves the limits.
        limit = ACTIVE_LIMIT_SCALE * upper
        outside = [bool(np.any(np.abs(sequence.J[k].T @ closed(k)) > limit)) for k in range(sequence.ticks)]
        rows["qp active / closed"]["ticks_with_active_bounds"] = float(np.mean(outside))
        rows["qp internal / closed"] = run_ratio_row(
            "qp internal", sequence, qp_solver(internal=True), closed, args.rounds
        )
        rows["allocator update / closed"] = run_ratio_row(
            "allocator update", sequence, allocator_update, closed, args.rounds
        )
        # Cold: construct + set up + first solve, interleaved with a warm solve and a closed form.
        warm = qp_solver()()
        warm(0)
        cold_over_warm, cold_over_closed, cold_times = [], [], []
        for r in range(max(args.rounds, 20)):
            k = (7 * r) % sequence.ticks
            cold, _ = time_call(lambda tick: qp_solver()()(tick), k)
            warm_time, _ = time_call(warm, k)
            closed_time, _ = time_call(closed, k)
            cold_over_warm.append(cold / warm_time)
            cold_over_closed.append(cold / closed_time)
            cold_times.append(cold)
        rows["cold / warm qp"] = {"ratio": spread(cold_over_warm), "cold_seconds": spread(cold_times)}
        rows["cold / closed"] = {"ratio": spread(cold_over_closed)}
    finally:
        if gc_was_enabled:
            gc.enable()
    report = {
        "benchmark": "bench_allocator",
        "rounds": args.rounds,
        "ticks": args.ticks,
        "drake_version": getattr(pydrake, "__version__", "unknown"),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "rows": rows,
        "wall_time_of_benchmark": time.perf_counter() - start,
    }
    print_report(report)
    write_report(report, args.out)
    return 0


def print_report(report) -> None:
    print(f"\nAllocator, two PUMA 560 (m = 6, n = 12), {report['ticks']} ticks × {report['rounds']} rounds")
    print(f"{'ratio':<28} {'median':>8} {'[min, max]':>18}   absolute medians (information only)")
    for name, row in report["rows"].items():
        ratio = row["ratio"]
        line = f"{name:<28} {ratio['median']:8.2f} [{ratio['min']:6.2f}, {ratio['max']:6.2f}]"
        if "qp_seconds" in row:
            active = row.get("ticks_with_active_bounds")
            line += (
                f"   {row['qp_seconds']['median'] * 1e6:6.1f} µs vs {row['closed_seconds']['median'] * 1e6:5.1f} µs,"
                f" p90 {row['qp_p90_seconds'] * 1e6:.0f} µs, max {row['qp_max_seconds'] * 1e3:.2f} ms,"
                f" {row['statuses']}"
                + (f", bounds active on {100 * active:.0f} % of ticks" if active is not None else "")
            )
        elif "cold_seconds" in row:
            line += f"   cold {row['cold_seconds']['median'] * 1e6:.0f} µs"
        print(line)
    target = report["rows"]["qp / closed"]["ratio"]["median"]
    print(f"target: qp / closed ≤ {TARGET_RATIO:g}: {'met' if target <= TARGET_RATIO else 'NOT met'} ({target:.2f})")
    print(f"(benchmark took {report['wall_time_of_benchmark']:.0f} s)")


if __name__ == "__main__":
    sys.exit(main())
