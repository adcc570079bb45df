"""Single-arm benchmarks: opspace's servo, estimator and real-time factor against Drake's C++ controller.

The machine these run on is shared and noisy, so every timing is reported as a ratio against a
baseline measured in the same process, interleaved with it (A B A B ...), over several rounds: the
median ratio and its spread (min, max). Absolute timings are printed for information only.

Baselines:
    idc_eval:    one evaluation of Drake's C++ `InverseDynamicsController` control output for the
                 same arm (`make_controller_plant`) at a new state (the estimated-state input is
                 re-fixed to a logged state before every evaluation, so nothing is cached).
    plant_step:  one discrete step of the simulated MultibodyPlant of the scenario (the state is
                 re-set to a logged state before every step, so no cached kinematics or contact
                 results are reused).
    IDC run:     the whole scenario (same plant config, robot, duration, state and torque loggers
                 at the scenario's logging period) under Drake's `InverseDynamicsController`, with
                 joint-space gains kp, kd = the servo's kp, kv (ki = 0), tracking the joint
                 trajectory our own run of the scenario logged (a shape-preserving cubic through
                 the logged q, fed as desired state and desired acceleration by a C++
                 TrajectorySource).

Usage:
    python benchmarks/bench_single_arm.py [--repeats N] [--out FILE.json] [--scenario NAME] [--set KEY=VALUE]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time

import numpy as np
import pydrake
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput, MatrixGain, TrajectorySource, ZeroOrderHold
from pydrake.trajectories import PiecewisePolynomial

from opspace.diagrams.builder import build_diagram
from opspace.diagrams.robot import add_robot, apply_initial_positions, make_controller_plant, make_parser
from opspace.diagrams.run import collect_log, compute_metrics
from opspace.diagrams.scenario import load_scenario
from opspace.systems.estimator import DynamicParameterEstimator
from opspace.systems.servo import OperationalSpaceServo

# Estimator rates of the real-time-factor sweep, Hz; the scenario's own rate is added (first).
ESTIMATOR_RATES = (1000.0, 200.0, 100.0, 50.0, 10.0)
# The target for ours/IDC real-time factor at the scenario's default settings.
TARGET_RATIO = 0.7
# Overrides that switch the compiled kernels off (servo and estimator): Drake's evaluation.
KERNELS_OFF = ("servo.compiled=never", "estimator.compiled=never")
# Simulated time at which the per-call benchmarks take their state (mid-way through the first move).
MICRO_STATE_TIME = 0.8
# Wall time of one block of calls in the per-call benchmarks, s.
MICRO_BLOCK_SECONDS = 0.02
# Per-call benchmark rounds per --repeats (they are cheap; more rounds give a steadier median).
MICRO_ROUNDS_PER_REPEAT = 6


def spread(values) -> dict:
    values = list(values)
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def write_report(report: dict, path) -> None:
    """Writes the report's medians and spreads as JSON, when a path is given."""
    if path:
        with open(path, "w") as file:
            json.dump(report, file, indent=2)
            file.write("\n")
        print(f"wrote {path}")


def joint_gains(values, name: str) -> float:
    """The servo's task gain as one joint-space gain (the mean when the task gives one per direction)."""
    values = [float(v) for v in values]
    if len(set(values)) > 1:
        print(f"note: servo {name}={values} differ per direction; the IDC uses their mean", file=sys.stderr)
    return float(np.mean(values))


# ---------------------------------------------------------------------------------------------
# Diagrams.


def reference_run(scenario):
    """Our own run of the scenario: warms everything up and logs the joint trajectory to track."""
    built = build_diagram(scenario=scenario)
    wall, simulator = timed_advance(built.diagram, scenario.duration)
    log = built.loggers["state"].FindLog(simulator.get_context())
    return built, wall, log.sample_times().copy(), log.data().copy()


def joint_trajectory(times, x, nq):
    """A shape-preserving cubic (C¹) through the logged positions, at rest at both ends.

    (A cubic Hermite through the logged q and v tracks ~20 times worse under the IDC: its
    second derivative, the IDC's feed-forward acceleration sampled at the 1 ms knots, is biased
    by the small inconsistency between the logged v and the discrete-time q.)
    """
    return PiecewisePolynomial.CubicShapePreserving(times, x[:nq], zero_end_point_derivatives=True)


def build_idc_diagram(scenario, trajectory):
    """The scenario's plant and robot under Drake's C++ InverseDynamicsController.

    Returns (diagram, plant, robot, state_logger).
    """
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(scenario.plant, builder)
    robot = add_robot(plant, scenario.robots[0], with_geometry=True)
    if scenario.directives:
        parser = make_parser(plant, package_paths=scenario.robots[0].package_paths)
        ProcessModelDirectives(ModelDirectives(directives=scenario.directives), plant, parser)
    plant.Finalize()
    apply_initial_positions(plant, robot, scenario.robots[0])
    controller_plant = make_controller_plant(scenario.robots)
    n = controller_plant.num_velocities()
    task = scenario.servo.tasks[0]
    kp = joint_gains(task.kp, "kp")
    kd = joint_gains(task.kv, "kv")
    controller = builder.AddSystem(
        InverseDynamicsController(controller_plant, [kp] * n, [0.0] * n, [kd] * n, has_reference_acceleration=True)
    )
    controller.set_name("inverse_dynamics_controller")
    source = builder.AddSystem(
        TrajectorySource(trajectory, output_derivative_order=2, zero_derivatives_beyond_limits=True)
    )
    split = builder.AddSystem(Demultiplexer([2 * n, n]))
    builder.Connect(source.get_output_port(), split.get_input_port())
    builder.Connect(split.get_output_port(0), controller.get_input_port_desired_state())
    builder.Connect(split.get_output_port(1), controller.get_input_port_desired_acceleration())
    state = plant.get_state_output_port(robot)
    builder.Connect(state, controller.get_input_port_estimated_state())
    # The same generalized force -> actuation map as diagrams/builder.py.
    to_actuation = builder.AddSystem(MatrixGain(np.linalg.pinv(controller_plant.MakeActuationMatrix())))
    builder.Connect(controller.get_output_port_control(), to_actuation.get_input_port())
    builder.Connect(to_actuation.get_output_port(), plant.get_actuation_input_port(robot))
    period = scenario.logging.period
    state_logger = LogVectorOutput(state, builder, period)
    LogVectorOutput(controller.get_output_port_control(), builder, period)
    return builder.Build(), plant, robot, state_logger


def timed_advance(diagram, duration):
    """Wall time of AdvanceTo(duration) after Initialize(), as diagrams.run.simulate measures it."""
    simulator = Simulator(diagram)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return time.perf_counter() - start, simulator


# ---------------------------------------------------------------------------------------------
# Per-call benchmarks.


class Cycle:
    """Hands out the logged states in turn, so consecutive calls never see the same state."""

    def __init__(self, states):
        self._states = [np.array(s) for s in states]
        self._k = 0

    def next(self):
        self._k = (self._k + 1) % len(self._states)
        return self._states[self._k]


def _servo_at_mid_motion(scenario):
    built = build_diagram(scenario=scenario)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(MICRO_STATE_TIME)
    return built, simulator, built.servo.GetMyContextFromRoot(simulator.get_context())


def make_micro_benchmarks(scenario, reference_states, scenario_name, overrides):
    """name -> callable doing one call; the system under test at a mid-motion state."""
    built, simulator, servo_context = _servo_at_mid_motion(scenario)
    root = simulator.get_context()
    servo = built.servo
    x = servo.get_estimated_state_input_port().Eval(servo_context).copy()
    model = servo.get_operational_model_input_port().Eval(servo_context)
    desired_motion = servo.get_desired_motion_input_port().Eval(servo_context).copy()
    k = servo.operational_frames.num_frames
    zero_wrench = np.zeros(6 * k)
    states = Cycle(reference_states)
    benchmarks = {}

    # Servo: its periodic discrete update, dispatched by Drake (C++ -> pybind -> Python), inputs
    # from the diagram's caches. Mutable access to any of its discrete state groups invalidates
    # the cached update (and nothing upstream).
    def servo_update():
        servo_context.get_mutable_discrete_state(0)
        servo.EvalUniquePeriodicDiscreteUpdate(servo_context)

    benchmarks["servo_update"] = servo_update

    # The same update with the kernels off (Drake's evaluation and numpy, the tested reference).
    drake_scenario = load_scenario(scenario_name, [*overrides, *KERNELS_OFF])
    drake_built, drake_simulator, drake_servo_context = _servo_at_mid_motion(drake_scenario)
    drake_servo = drake_built.servo

    def servo_update_kernels_off():
        drake_servo_context.get_mutable_discrete_state(0)
        drake_servo.EvalUniquePeriodicDiscreteUpdate(drake_servo_context)

    benchmarks["servo_update_kernels_off"] = servo_update_kernels_off

    def servo_calc_control():
        servo.CalcControl(
            x=states.next(),
            model=model,
            desired_motion=desired_motion,
            desired_wrench=zero_wrench,
            measured_wrench=zero_wrench,
        )

    benchmarks["servo_calc_control"] = servo_calc_control

    # Servo tick as the Simulator runs it: a lone servo with fixed inputs, advanced one period.
    lone_servo = OperationalSpaceServo(
        plant=built.controller_plant, frames=scenario.operational_frames, config=scenario.servo
    )
    servo_simulator = Simulator(lone_servo)
    lone_context = servo_simulator.get_mutable_context()
    lone_servo.get_estimated_state_input_port().FixValue(lone_context, x)
    lone_servo.get_operational_model_input_port().FixValue(lone_context, model)
    lone_servo.get_desired_motion_input_port().FixValue(lone_context, desired_motion)
    lone_servo.get_desired_wrench_input_port().FixValue(lone_context, zero_wrench)
    lone_servo.get_measured_wrench_input_port().FixValue(lone_context, zero_wrench)
    servo_simulator.Initialize()
    servo_period = 1.0 / scenario.servo.rate

    def servo_tick_simulator():
        servo_simulator.AdvanceTo(lone_context.get_time() + servo_period)

    benchmarks["servo_tick_simulator"] = servo_tick_simulator

    # Estimator: one periodic unrestricted update as the Simulator runs it (calc into the update
    # buffer, apply to the context), a lone estimator whose state input is re-fixed every call.
    lone_estimator = DynamicParameterEstimator(
        plant=built.controller_plant, frames=scenario.operational_frames, config=scenario.estimator
    )
    estimator_simulator = Simulator(lone_estimator)
    estimator_context = estimator_simulator.get_mutable_context()
    estimator_state = lone_estimator.get_estimated_state_input_port().FixValue(estimator_context, x)
    estimator_simulator.Initialize()
    estimator_period = 1.0 / scenario.estimator.rate

    def estimator_update():
        estimator_state.GetMutableData().set_value(states.next())
        estimator_simulator.AdvanceTo(estimator_context.get_time() + estimator_period)

    benchmarks["estimator_update"] = estimator_update

    # A C++ periodic discrete event (ZeroOrderHold) in the same kind of lone Simulator: the
    # Simulator's own cost of one step, to separate out the per-Python-event overhead.
    n = built.controller_plant.num_velocities()
    hold = ZeroOrderHold(servo_period, 2 * n)
    hold_simulator = Simulator(hold)
    hold_context = hold_simulator.get_mutable_context()
    hold.get_input_port().FixValue(hold_context, x)
    hold_simulator.Initialize()

    def cpp_event_tick_simulator():
        hold_simulator.AdvanceTo(hold_context.get_time() + servo_period)

    benchmarks["cpp_event_tick_simulator"] = cpp_event_tick_simulator

    # The desired-motion source's output, computed through Drake's dispatch.
    source = built.diagram.GetSubsystemByName("desired_motion_0")
    source_context = source.GetMyContextFromRoot(root)
    source_output = source.AllocateOutput()
    benchmarks["trajectory_source_output"] = lambda: source.CalcOutput(source_context, source_output)

    # Baseline 1: Drake's C++ InverseDynamicsController at a new state each call.
    controller_plant = make_controller_plant(scenario.robots)
    task = scenario.servo.tasks[0]
    kp, kd = joint_gains(task.kp, "kp"), joint_gains(task.kv, "kv")
    controller = InverseDynamicsController(controller_plant, [kp] * n, [0.0] * n, [kd] * n, True)
    controller_context = controller.CreateDefaultContext()
    controller.get_input_port_desired_state().FixValue(controller_context, x)
    controller.get_input_port_desired_acceleration().FixValue(controller_context, np.zeros(n))
    estimated = controller.get_input_port_estimated_state().FixValue(controller_context, x)
    control = controller.get_output_port_control()

    def idc_eval():
        estimated.GetMutableData().set_value(states.next())
        control.Eval(controller_context)

    benchmarks["idc_eval"] = idc_eval

    # Baseline 2: one discrete step of the simulated plant at a new state each call. A plant
    # with sampled output ports (Drake's default) steps in an unrestricted update, else in a
    # discrete update: use whichever actually steps it.
    plant, robot = built.plant, built.robots[0]
    plant_context = plant.GetMyMutableContextFromRoot(root)
    plant_state = plant.AllocateContext().get_mutable_state()
    plant_discrete = plant.AllocateDiscreteVariables()

    def unrestricted_step():
        plant.SetPositionsAndVelocities(plant_context, robot, states.next())
        plant.CalcForcedUnrestrictedUpdate(plant_context, plant_state)
        return plant_state.get_discrete_state().get_vector(0).get_value()

    def discrete_step():
        plant.SetPositionsAndVelocities(plant_context, robot, states.next())
        plant.CalcForcedDiscreteVariableUpdate(plant_context, plant_discrete)
        return plant_discrete.get_vector(0).get_value()

    def steps(step) -> bool:
        after = step().copy()
        return not np.array_equal(after, plant.GetPositionsAndVelocities(plant_context))

    plant_step = next((step for step in (unrestricted_step, discrete_step) if steps(step)), None)
    if plant_step is None:
        raise RuntimeError("neither forced update of the plant steps it")
    benchmarks["plant_step"] = plant_step

    # The invalidation tricks themselves, for information (they are inside the timings above).
    benchmarks["invalidate_servo_state"] = lambda: servo_context.get_mutable_discrete_state(0)
    benchmarks["refix_idc_state"] = lambda: estimated.GetMutableData().set_value(states.next())

    _check_micro_benchmarks(servo, servo_context, controller, controller_context)
    # The simulators own the contexts the closures use: keep them alive while the benchmarks run.
    keepalive = (simulator, servo_simulator, estimator_simulator, hold_simulator, drake_simulator)
    return benchmarks, keepalive


def _check_micro_benchmarks(servo, servo_context, controller, controller_context):
    """Guards against a benchmark that silently times a no-op."""
    servo_context.get_mutable_discrete_state(0)
    update = servo.EvalUniquePeriodicDiscreteUpdate(servo_context).get_vector(0).get_value()
    if not np.any(update):
        raise RuntimeError("the servo's periodic update computed no torque")
    if not np.any(controller.get_output_port_control().Eval(controller_context)):
        raise RuntimeError("the InverseDynamicsController computed no torque")


def time_block(call, count: int) -> float:
    """Seconds per call over `count` calls."""
    clock = time.perf_counter
    start = clock()
    for _ in range(count):
        call()
    return (clock() - start) / count


MICRO_RATIOS = (
    # (name, numerator, denominator)
    ("servo update / IDC eval", "servo_update", "idc_eval"),
    ("servo update, kernels off / IDC eval", "servo_update_kernels_off", "idc_eval"),
    ("servo update / servo update, kernels off", "servo_update", "servo_update_kernels_off"),
    ("servo update / plant step", "servo_update", "plant_step"),
    ("servo CalcControl / IDC eval", "servo_calc_control", "idc_eval"),
    ("servo CalcControl / plant step", "servo_calc_control", "plant_step"),
    ("servo tick (Simulator) / IDC eval", "servo_tick_simulator", "idc_eval"),
    ("servo tick (Simulator) / plant step", "servo_tick_simulator", "plant_step"),
    ("estimator update / IDC eval", "estimator_update", "idc_eval"),
    ("estimator update / plant step", "estimator_update", "plant_step"),
    ("trajectory source output / IDC eval", "trajectory_source_output", "idc_eval"),
    ("C++ event tick (Simulator) / IDC eval", "cpp_event_tick_simulator", "idc_eval"),
    ("IDC eval / plant step", "idc_eval", "plant_step"),
)


def run_micro(scenario, reference_states, rounds: int, scenario_name, overrides) -> dict:
    benchmarks, keepalive = make_micro_benchmarks(scenario, reference_states, scenario_name, overrides)
    names = list(benchmarks)
    # Calibrate the block size of each benchmark to about MICRO_BLOCK_SECONDS (after a warm-up).
    counts = {}
    for name in names:
        time_block(benchmarks[name], 20)
        per_call = time_block(benchmarks[name], 50)
        counts[name] = max(20, int(MICRO_BLOCK_SECONDS / max(per_call, 1e-7)))
    samples = {name: [] for name in names}
    for r in range(rounds):
        order = names[r % len(names) :] + names[: r % len(names)]  # rotate: no fixed position
        for name in order:
            samples[name].append(time_block(benchmarks[name], counts[name]))
    del keepalive
    ratios = {
        label: spread(a / b for a, b in zip(samples[num], samples[den], strict=True))
        for label, num, den in MICRO_RATIOS
    }
    absolute = {name: spread(1e6 * s for s in values) for name, values in samples.items()}
    return {"rounds": rounds, "calls_per_block": counts, "ratios": ratios, "absolute_us": absolute}


# ---------------------------------------------------------------------------------------------
# Real-time factor.


def run_rtf(scenario_name, overrides, scenario, trajectory, repeats: int) -> dict:
    duration = scenario.duration
    idc_diagram, idc_plant, idc_robot, idc_logger = build_idc_diagram(scenario, trajectory)
    rates = [scenario.estimator.rate] + [r for r in ESTIMATOR_RATES if r != scenario.estimator.rate]
    variants = {}
    for rate, extra in [(rate, ()) for rate in rates] + [(scenario.estimator.rate, KERNELS_OFF)]:
        label = f"estimator {rate:g} Hz" + (" (default)" if rate == scenario.estimator.rate else "")
        if rate == scenario.servo.rate:
            label += " = servo rate (all recomputed every tick)"
        if extra:
            label += ", kernels off (Drake's evaluation)"
        variant_scenario = load_scenario(scenario_name, [*overrides, f"estimator.rate={rate!r}", *extra])
        built = build_diagram(scenario=variant_scenario)
        variants[label] = {"rate": rate, "diagram": built.diagram, "built": built, "scenario": variant_scenario}
    labels = list(variants)
    tracking_of = {}
    # Warm up the IDC diagram once and check that it tracks the trajectory.
    wall, simulator = timed_advance(idc_diagram, duration)
    log = idc_logger.FindLog(simulator.get_context())
    nq = idc_plant.num_positions(idc_robot)
    q_desired = np.column_stack([trajectory.value(t).ravel() for t in log.sample_times()])
    tracking = float(np.max(np.abs(log.data()[:nq] - q_desired)))
    del simulator, log

    idc_walls = []
    walls = {label: [] for label in labels}
    ratios = {label: [] for label in labels}
    for r in range(repeats):
        order = labels[r % len(labels) :] + labels[: r % len(labels)]
        before, _ = timed_advance(idc_diagram, duration)
        idc_walls.append(before)
        for label in order:
            ours, our_simulator = timed_advance(variants[label]["diagram"], duration)
            if label not in tracking_of:
                tracking_of[label] = _tracking(variants[label], our_simulator, ours)
            del our_simulator
            after, _ = timed_advance(idc_diagram, duration)
            idc_walls.append(after)
            walls[label].append(ours)
            # RTF ratio ours/IDC = IDC wall / our wall, with the IDC wall the geometric mean of the
            # runs just before and just after ours.
            ratios[label].append(math.sqrt(before * after) / ours)
            before = after
    result = {
        "duration": duration,
        "repeats": repeats,
        "target_ratio": TARGET_RATIO,
        "idc_max_joint_tracking_error": tracking,
        "idc_real_time_factor": spread(duration / w for w in idc_walls),
        "variants": {},
    }
    default, off = labels[0], labels[-1]
    for label in labels:
        result["variants"][label] = {
            "estimator_rate": variants[label]["rate"],
            "ratio": spread(ratios[label]),
            "real_time_factor": spread(duration / w for w in walls[label]),
            "position_error_max": tracking_of[label]["metrics"]["position_error_max"],
            "tool_tip_path_difference_from_kernels_off": float(
                np.max(np.abs(tracking_of[label]["p"] - tracking_of[off]["p"]))
            ),
        }
    result["tracking_unchanged_tolerance"] = TRACKING_UNCHANGED
    result["tracking_unchanged"] = bool(
        result["variants"][default]["tool_tip_path_difference_from_kernels_off"] <= TRACKING_UNCHANGED
    )
    return result


# Kernels on and off must give the same tool-tip path to this (the bound), m.
TRACKING_UNCHANGED = 1e-6


def _tracking(variant, simulator, wall) -> dict:
    """The run's metrics and logged tool-tip positions (from its own first timed run)."""
    built = variant["built"]
    built.simulator = simulator
    log = collect_log(built, variant["scenario"])
    metrics = compute_metrics(log, built, variant["scenario"], wall)
    built.simulator = None
    return {"metrics": metrics, "p": log["p_measured"]}


# ---------------------------------------------------------------------------------------------
# Output.


def format_spread(s, digits=3) -> str:
    return f"{s['median']:.{digits}f}  [{s['min']:.{digits}f}, {s['max']:.{digits}f}]"


def print_report(report: dict) -> None:
    micro = report["micro"]
    print(f"\nPer-call cost ratios ({micro['rounds']} interleaved rounds; median [min, max])")
    width = max(len(label) for label in micro["ratios"])
    for label, s in micro["ratios"].items():
        print(f"  {label:<{width}}  {format_spread(s)}")
    print("\n  absolute, µs per call (information only; the machine is noisy):")
    for name, s in micro["absolute_us"].items():
        print(f"    {name:<28} {format_spread(s, 1)}")

    rtf = report["real_time_factor"]
    print(
        f"\nReal-time factor, ours / Drake InverseDynamicsController ({rtf['repeats']} interleaved repeats "
        f"of {rtf['duration']:g} s simulated; target >= {rtf['target_ratio']}):"
    )
    width = max(len(label) for label in rtf["variants"])
    head = "RTF ours (info)  max position error  Δ path vs off"
    print(f"  {'variant':<{width}}  {'ratio median [min, max]':<26}  {head}")
    for label, v in rtf["variants"].items():
        print(
            f"  {label:<{width}}  {format_spread(v['ratio']):<26}  {v['real_time_factor']['median']:<15.2f}  "
            f"{1e3 * v['position_error_max']:.4f} mm          {v['tool_tip_path_difference_from_kernels_off']:.1e} m"
        )
    print(
        f"  tool-tip path with kernels on equals kernels off to {rtf['tracking_unchanged_tolerance']:g} m: "
        f"{rtf['tracking_unchanged']}"
    )
    print(f"  IDC real-time factor (info): {format_spread(rtf['idc_real_time_factor'], 2)}")
    print(f"  IDC max joint tracking error of the logged trajectory: {rtf['idc_max_joint_tracking_error']:.2e} rad")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="interleaved repeats of every whole-run timing")
    parser.add_argument("--out", help="write the medians and spreads to this JSON file")
    parser.add_argument("--scenario", default="puma_free_motion", help="a single-arm scenario")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="scenario override for both controllers, as `opspace run --set` (repeatable)",
    )
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats={args.repeats} must be at least 1")
    start = time.perf_counter()
    try:
        scenario = load_scenario(args.scenario, args.set)
    except ValueError as error:
        parser.error(str(error))
    built, reference_wall, times, x = reference_run(scenario)
    trajectory = joint_trajectory(times, x, built.controller_plant.num_positions())
    reference_states = [x[:, i] for i in range(0, x.shape[1], max(1, x.shape[1] // 500))]
    print(f"{args.scenario}: reference run, {scenario.duration:g} s in {reference_wall:.2f} s", file=sys.stderr)

    micro = run_micro(scenario, reference_states, MICRO_ROUNDS_PER_REPEAT * args.repeats, args.scenario, args.set)
    rtf = run_rtf(args.scenario, args.set, scenario, trajectory, args.repeats)
    report = {
        "benchmark": "bench_single_arm",
        "scenario": args.scenario,
        "overrides": args.set,
        "drake_version": getattr(pydrake, "__version__", "unknown"),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "micro": micro,
        "real_time_factor": rtf,
        "wall_time_of_benchmark": time.perf_counter() - start,
    }
    print_report(report)
    print(f"\n(benchmark took {report['wall_time_of_benchmark']:.0f} s)")
    write_report(report, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
