"""Macro/micro manipulators in simulation: dextrous dynamic coordination (eq. 11-13) and the
practical meaning of Theorem 1 (reduced effective inertia).

Both built-in macro/micro scenarios are run as shipped and with `dextrous=null` (plain
minimum-kinetic-energy redundancy, eq. 9-10). The step tests compare each macro/micro system with
its macro alone (the micro welded at mid-range: models/macro_micro/*_macro_only.urdf) under the
same actuator limits and servo gains.
"""

import numpy as np
import pytest
from scipy.optimize import linprog

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import KeyPose, TrajectoryConfig, load_scenario
from opspace.systems.operational_frames import OperationalFrames

SCENARIOS = ["macro_micro_planar", "macro_micro_spatial"]
MICRO_JOINTS = ["micro_joint1", "micro_joint2", "micro_joint3"]
MACRO_ONLY = {
    "macro_micro_planar": "package://opspace_models/macro_micro/planar_macro_only.urdf",
    "macro_micro_spatial": "package://opspace_models/macro_micro/puma_macro_only.urdf",
}


def micro_indices(plant) -> np.ndarray:
    return np.array([plant.GetJointByName(name).position_start() for name in MICRO_JOINTS])


def micro_limit_margins(log, plant) -> np.ndarray:
    """Per micro joint, the smallest distance to either position limit over the run, rad."""
    joints = micro_indices(plant)
    lower, upper = plant.GetPositionLowerLimits()[joints], plant.GetPositionUpperLimits()[joints]
    q = log["q"][:, joints]
    return np.minimum(q - lower, upper - q).min(axis=0)


# ------------------------------------------------------------------------------------------------
# Dextrous dynamic coordination along a large-range trajectory.


@pytest.fixture(scope="module", params=SCENARIOS)
def coordination(request):
    """(name, run with the scenario's dextrous section, run without it)."""
    name = request.param
    return name, run_scenario(load_scenario(name)), run_scenario(load_scenario(name, ["dextrous=null"]))


@pytest.mark.slow
def test_dextrous_coordination_keeps_the_micro_joints_off_their_limits_near_mid_range(coordination):
    name, on, _ = coordination
    # More than 2 rho_0 = 0.3 rad from every limit: the mid-range attraction alone keeps the micro
    # dextrous, and the joint-limit potential (active within rho_0) is never needed. Measured:
    # 0.59 rad (planar), 0.46 rad (spatial).
    assert on.metrics["dextrous_joint_margin_min"] > 0.3
    # Within the middle half of each range (|q - mid| < 50 % of the half range) the whole time.
    # Measured: 40 % (planar), 34 % (spatial).
    assert on.metrics["dextrous_center_deviation_max"] < 0.5
    # The run's metric is what the log says (the same limits, computed here from q).
    assert micro_limit_margins(on.log, on.built.controller_plant).min() == pytest.approx(
        on.metrics["dextrous_joint_margin_min"], abs=1e-12
    )


@pytest.mark.slow
def test_without_dextrous_coordination_the_micro_joints_run_onto_their_limits(coordination):
    """The paper's warning: treated as one redundant arm with nothing else, the light micro takes
    the motion and "such a controller would rapidly lead to joint saturation of the micro"."""
    name, _, off = coordination
    assert off.built.dextrous is None
    # Within 0.01 rad of a limit is at it: SAP's limit constraint holds a joint at its limit to
    # ~1e-6 rad, while the nearest approach with dextrous coordination is 0.46 rad. Measured: every
    # micro joint of both systems reaches a limit (margins within 4e-7 rad of zero).
    margins = micro_limit_margins(off.log, off.built.controller_plant)
    assert margins.min() < 0.01
    assert np.sum(margins < 0.01) >= 2  # not one marginal joint: the micro saturates


@pytest.mark.slow
def test_dextrous_coordination_costs_no_tracking_and_stays_within_the_effort_limits(coordination):
    name, on, off = coordination
    # Not worse than without it (where the saturated micro loses the path: 115 mm and 1.6 rad
    # planar, 141 mm spatial) ...
    assert on.metrics["position_error_max"] <= off.metrics["position_error_max"]
    if name == "macro_micro_planar":  # the spatial task does not control the orientation
        assert on.metrics["rotation_error_max"] <= off.metrics["rotation_error_max"]
        assert on.metrics["rotation_error_max"] < 0.005  # measured 1.3 mrad
    # ... and in absolute terms the null-space torques (eq. 13) leave the task alone: within 1 mm,
    # 4.5 times what kp = 400 tracking with a 10 ms old model gives here (measured 0.07 mm planar,
    # 0.22 mm spatial).
    assert on.metrics["position_error_max"] < 1e-3
    # No effort limit reached: the servo never clamped, and the applied torque (after the
    # servo + null-space sum is limited) stays below every limit; a clamped one would read 1.0.
    assert on.metrics["torque_saturated_fraction"] == 0.0
    assert on.metrics["torque_ratio_max"] < 1.0  # measured 0.31 (planar), 0.21 (spatial)


# ------------------------------------------------------------------------------------------------
# A small step: the macro/micro system moves like its micro, much faster than its macro alone.

# Step size (m) and directions (world x, y, z). Both sizes are within the micro's reach from
# mid-range (0.041 m planar, 0.024 m spatial in the worst direction). The spatial micro is the
# lighter (effective mass 0.06-0.21 kg against 0.26-0.53 kg along these directions), so its step
# is 2 cm: at 1 cm the servo's gains rather than its torque limits would set its pace.
# Directions: every 60 degrees in the plane; the six axis directions in space (up and down
# differ: gravity).
STEP_SIZES = {"macro_micro_planar": 0.01, "macro_micro_spatial": 0.02}
STEP_CASES = [
    ("macro_micro_planar", [round(np.cos(angle), 12), round(np.sin(angle), 12), 0.0])
    for angle in np.radians([0, 60, 120, 180, 240, 300])
] + [("macro_micro_spatial", list(axis)) for axis in np.vstack([np.eye(3), -np.eye(3)])]
# High gains, critically damped at 400 rad/s: on its own (no saturation) the step would settle to
# 5 % in 4.74/400 = 12 ms, so the torque limits, not the gains, set the pace.
STEP_KP, STEP_KV = 160000.0, 800.0
STEP_DURATION = 0.4  # s; the slowest (the planar macro alone) completes in 0.26 s
COMPLETION_TOLERANCE = 0.05  # the step is complete when the error stays within 5 % of it


def step_scenario(name: str, size: float, direction, *, macro_only: bool):
    overrides = [
        "dextrous=null",
        f"servo.tasks[0].kp=[{STEP_KP}]",
        f"servo.tasks[0].kv=[{STEP_KV}]",
        f"duration={STEP_DURATION}",
        "logging.period=0.001",
        # The model current at every tick: what is measured is inertia against torque limits.
        "estimator.rate=1000.0",
    ]
    scenario = load_scenario(name, overrides)
    if macro_only:
        n_macro = len(scenario.robots[0].initial_positions) - len(MICRO_JOINTS)
        scenario.robots[0].file = MACRO_ONLY[name]
        scenario.robots[0].initial_positions = scenario.robots[0].initial_positions[:n_macro]
    plant = make_controller_plant(scenario.robots)
    frames = OperationalFrames(plant, scenario.operational_frames)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, scenario.robots[0].initial_positions)
    ((_, p_WO),) = frames.poses(context)
    u = np.asarray(direction) / np.linalg.norm(direction)
    scenario.trajectories = [  # a step: the target from t = 0 on, orientation held (rpy None)
        TrajectoryConfig(start_at_initial_pose=False, key_poses=[KeyPose(time=0.0, xyz=list(p_WO + size * u))])
    ]
    return scenario, plant, frames, context


def completion_time(time, error, step) -> float:
    """The first sample time from which the error stays within the tolerance (inf: never)."""
    outside = np.flatnonzero(error > COMPLETION_TOLERANCE * step)
    if outside.size and outside[-1] == len(error) - 1:
        return np.inf
    return float(time[outside[-1] + 1]) if outside.size else float(time[0])


def straight_line_acceleration_limit(plant, context, frames, u, joints) -> float:
    """Largest a for which the tip, at rest, can accelerate at ẍ = a u (exactly along u, the other
    operational directions held) moving only `joints` (the others locked), with every joint torque
    within its effort limit and gravity held: max a s.t. J A⁻¹ (τ − g) = a u, |τ_i| ≤ τ_max,i.

    A linear program over τ, so that it also holds for a redundant arm (the PUMA alone). For a
    square J it is the effective-inertia bound min_i (τ_max,i ∓ g_i) / |(Jᵀ Λ u)_i|, F = Λ u a
    (checked below)."""
    J = frames.jacobian(context)[:, joints]
    A = plant.CalcMassMatrix(context)[np.ix_(joints, joints)]
    g = -plant.CalcGravityGeneralizedForces(context)[joints]
    tau_max = (np.abs(plant.MakeActuationMatrix()) @ plant.GetEffortUpperLimits())[joints]
    J_Ainv = J @ np.linalg.inv(A)
    k = len(joints)
    result = linprog(
        c=np.r_[np.zeros(k), -1.0],
        A_eq=np.hstack([J_Ainv, -u[:, None]]),
        b_eq=J_Ainv @ g,
        bounds=[(-t, t) for t in tau_max] + [(0.0, None)],
        method="highs",
    )
    assert result.status == 0, result.message
    return float(result.x[-1])


def point_mass_completion_time(step, *, toward, away, h=0.001) -> float:
    """The effective-inertia prediction: a point moving along u whose acceleration is bounded by
    `toward` (along +u) and `away` (along −u), under the servo's law at the servo's sampling:
    a_k = clip(k_p e_k − k_v v_k), then v and x advance by one semi-implicit Euler step of h, as the
    discrete plant does. Same completion definition as the simulation's."""
    n = int(round(STEP_DURATION / h))
    x = v = 0.0
    error = np.empty(n + 1)
    error[0] = step
    for k in range(n):
        a = min(max(STEP_KP * (step - x) - STEP_KV * v, -away), toward)
        v += h * a
        x += h * v
        error[k + 1] = abs(step - x)
    return completion_time(h * np.arange(n + 1), error, step)


def bang_bang_time(step, *, toward, away) -> float:
    """Time-optimal rest-to-rest move of a point under the same bounds: full acceleration, then
    full deceleration. With toward = away = F_u/λ_u it is 2 √(Δ λ_u / F_u)."""
    peak_speed = np.sqrt(2.0 * step * toward * away / (toward + away))
    return peak_speed / toward + peak_speed / away


def measured_step(name, size, direction, *, macro_only):
    scenario, plant, frames, context = step_scenario(name, size, direction, macro_only=macro_only)
    result = run_scenario(scenario)
    error = np.linalg.norm(result.log["p_desired"] - result.log["p_measured"], axis=1)
    u6 = np.zeros(6)
    u6[3:] = np.asarray(direction) / np.linalg.norm(direction)
    u = u6[frames.rows(0)]  # the step in the operational coordinates (planar: wz, vx, vy)
    # Macro/micro: the micro's own prediction (macro locked, Theorem 1's Λ_μ); macro alone: its own.
    joints = micro_indices(plant) if not macro_only else np.arange(plant.num_velocities())
    toward = straight_line_acceleration_limit(plant, context, frames, u, joints)
    away = straight_line_acceleration_limit(plant, context, frames, -u, joints)
    return {
        "time": completion_time(result.log["time"], error, size),
        "predicted": point_mass_completion_time(size, toward=toward, away=away),
        "bang_bang": bang_bang_time(size, toward=toward, away=away),
        "result": result,
        "plant": plant,
    }


def step_id(case) -> str:
    name, d = case
    if name == "macro_micro_planar":
        return f"planar-{round(np.degrees(np.arctan2(d[1], d[0]))) % 360}deg"
    axis = int(np.argmax(np.abs(d)))
    return f"spatial-{'+' if d[axis] > 0 else '-'}{'xyz'[axis]}"


@pytest.fixture(scope="module", params=STEP_CASES, ids=[step_id(case) for case in STEP_CASES])
def step(request):
    """(name, macro/micro step, macro-alone step) for one direction."""
    name, direction = request.param
    size = STEP_SIZES[name]
    return (
        name,
        measured_step(name, size, direction, macro_only=False),
        measured_step(name, size, direction, macro_only=True),
    )


@pytest.mark.slow
def test_macro_micro_step_is_as_fast_as_the_micro_effective_inertia_predicts(step):
    """Theorem 1 in practice: the combined system's effective inertia is at most the micro's, so
    under the same torque limits it completes the step as a point with the micro's (macro locked)
    effective inertia and torque limits would.

    Bounds 0.7 and 1.25 of the prediction: the prediction moves straight along u, while the servo
    clamps the saturated torques joint by joint. That bends the path (rotation errors up to 0.3
    rad during a step) and, where the straight-line allocation leaves torque unused, accelerates
    faster along u than the straight line allows: in space along +y, the three micro joints at their
    limits with the servo's signs give 383 m/s² along u against the straight line's 181, and the
    step completes in 23 ms against 30 ms predicted (0.77).
    Measured/predicted: 0.88-1.00 (planar, 15-16 ms), 0.77-1.07 (spatial, 16-24 ms)."""
    name, mm, _ = step
    assert np.isfinite(mm["time"])
    assert 0.7 < mm["time"] / mm["predicted"] < 1.25
    # Within the micro's reach: no micro joint touched a limit (measured >= 0.33 rad away), so the
    # SAP limit constraint played no part.
    assert micro_limit_margins(mm["result"].log, mm["plant"]).min() > 0.05


@pytest.mark.slow
def test_macro_alone_step_is_as_slow_as_its_effective_inertia_predicts(step):
    """The same step with the micro welded at mid-range (a rigid payload of the same mass): the
    macro's inertia, 30-160 times the micro's along these directions, is moved by the macro's
    torque limits. Bounds 0.8 and 1.25 of the prediction, for the same reason as above; measured
    0.97-1.10 (planar, 170-264 ms), 0.94-1.07 (spatial, 49-122 ms). The long planar times are the
    high gains overshooting under saturation, which the prediction, running the same law,
    reproduces."""
    name, _, macro = step
    assert np.isfinite(macro["time"])
    assert 0.8 < macro["time"] / macro["predicted"] < 1.25


@pytest.mark.slow
def test_macro_micro_completes_the_step_several_times_faster_than_the_macro_alone(step):
    name, mm, macro = step
    # Same gains, same limits. Measured 10.6-17.6 times faster (planar) and 2.9-6.7 times
    # (spatial: the PUMA alone is quicker at the tip, 2.7-9.4 kg of effective mass in these
    # directions against 16-36 kg for the planar macro, and its micro's 2 cm step is partly
    # gain-limited, 16-24 ms against the gains' own 12 ms).
    speedup = {"macro_micro_planar": 5.0, "macro_micro_spatial": 2.5}[name]
    assert mm["time"] < macro["time"] / speedup
    # Independent of the gains: faster than the macro alone's time-optimal straight-line move
    # (full acceleration, then full deceleration, at its bounds), which no servo can beat.
    # Measured 1.96-4.9 times faster (the macro's bang-bang times: 33-74 ms).
    assert mm["time"] < macro["bang_bang"]


def test_straight_line_limit_of_a_square_arm_is_the_effective_inertia_bound():
    """The linear program against the closed form through Λ_μ for the planar micro (3 joints,
    m = 3): F = Λ_μ u a, τ = J_μᵀ F, a = min_i τ_max,i / |(J_μᵀ Λ_μ u)_i| (no gravity in the plane)."""
    scenario, plant, frames, context = step_scenario("macro_micro_planar", 0.01, [1.0, 0.0, 0.0], macro_only=False)
    joints = micro_indices(plant)
    J = frames.jacobian(context)[:, joints]
    A = plant.CalcMassMatrix(context)[np.ix_(joints, joints)]
    Lambda = np.linalg.inv(J @ np.linalg.solve(A, J.T))
    tau_max = plant.GetEffortUpperLimits()[joints]
    for u in ([0.0, 1.0, 0.0], [0.0, 0.6, -0.8], [1.0, 0.0, 0.0]):  # (wz, vx, vy)
        u = np.asarray(u)
        closed_form = np.min(tau_max / np.abs(J.T @ Lambda @ u))
        # The LP's optimum to HiGHS's default feasibility tolerance (1e-7, relative here).
        assert straight_line_acceleration_limit(plant, context, frames, u, joints) == pytest.approx(
            closed_form, rel=1e-6
        )
