"""Unified motion and active force control on a surface (Fig. 1, eq. 6): `puma_surface_force`.

The PUMA 560's tool tip presses on a table with a force-controlled normal force (world z) while it
slides along the surface under motion control (x, y, orientation). Three simulations of the
scenario, each once per module: the run as `opspace run` makes it, the same run stepped by hand to
read the plant's contact results (the ground truth the wrist sensor is compared with), and the run
without its force steps (the reference that isolates what a force step does to the motion).
"""

import dataclasses

import numpy as np
import pytest
from pydrake.multibody.plant import CalcContactFrictionFromSurfaceProperties
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator

from opspace.diagrams.builder import build_diagram
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import load_scenario

pytestmark = pytest.mark.slow  # each test simulates seconds of a scenario

NAME = "puma_surface_force"
NORMAL = 5  # world z row of a [τ; f] wrench: the surface normal and the force-controlled direction
IN_PLANE = slice(0, 2)  # world x, y: the motion-controlled translations
FORCE_TOLERANCE = 0.05  # the specification: the normal force within 5 % of its set-point
PATH_TOLERANCE = 0.010  # the specification: in-plane path error under 10 mm


def constant_force_phases(scenario):
    """(start, end, wrench) of every interval over which the desired wrench is constant."""
    setpoints = scenario.forces[0].setpoints
    phases = []
    for before, after in zip(setpoints[:-1], setpoints[1:]):
        if np.allclose(before.wrench, after.wrench):
            phases.append((before.time, after.time, np.array(before.wrench)))
    phases.append((setpoints[-1].time, scenario.duration, np.array(setpoints[-1].wrench)))
    return [phase for phase in phases if abs(phase[2][NORMAL]) > 0]


def settled(time, phase, scenario):
    """Samples of a constant-force phase from the scenario's force settling time on."""
    start, end, _ = phase
    return (time >= start + scenario.metrics.force_settle_time) & (time <= end)


def in_plane_error(log):
    return (log["p_desired"] - log["p_measured"])[:, IN_PLANE]


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(NAME)


@pytest.fixture(scope="module")
def run(scenario):
    return run_scenario(scenario)


@pytest.fixture(scope="module")
def run_without_force_steps(scenario):
    """The same scenario with every set-point after the first hold kept at the first hold's force."""
    first_hold = constant_force_phases(scenario)[0]
    reference = dataclasses.replace(scenario)
    reference.forces = [dataclasses.replace(scenario.forces[0])]
    reference.forces[0].setpoints = [
        dataclasses.replace(s, wrench=list(first_hold[2]) if s.time > first_hold[0] else list(s.wrench))
        for s in scenario.forces[0].setpoints
    ]
    return run_scenario(reference)


@pytest.fixture(scope="module")
def contact(scenario):
    """The scenario stepped at the logging period, reading the plant's contact results.

    Returns a dict of arrays, one row per sample: time; the wrench the servo receives as measured
    (the wrist sensor); the force the robot exerts on the table summed over contact points (from
    ContactResults, in world); the contact point relative to the tool tip; the contact pairs met.
    Also the friction coefficient of the tip/table pair, from the geometries' proximity properties.
    """
    built = build_diagram(scenario=scenario)
    plant, servo = built.plant, built.servo
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    root = simulator.get_mutable_context()
    plant_context = plant.GetMyContextFromRoot(root)
    servo_context = servo.GetMyContextFromRoot(root)
    tip_frame = plant.GetFrameByName(scenario.operational_frames[0].frame, built.robots[0])
    tip_body = tip_frame.body().index()
    period = scenario.logging.period
    rows = {"time": [], "measured_wrench": [], "force_on_table": [], "contact_offset": []}
    pairs = set()
    for k in range(1, int(round(scenario.duration / period)) + 1):
        simulator.AdvanceTo(k * period)
        results = plant.get_contact_results_output_port().Eval(plant_context)
        force = np.zeros(3)
        offset = np.full(3, np.nan)
        p_WTip = tip_frame.CalcPoseInWorld(plant_context).translation()
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            pairs.add((plant.get_body(a).name(), plant.get_body(b).name()))
            # contact_force() is the force on body B; the robot's force on the table is that on
            # the table when B is the table, its opposite when B is the tip.
            if b == tip_body:
                force -= info.contact_force()
            elif a == tip_body:
                force += info.contact_force()
            if tip_body in (a, b):
                offset = info.contact_point() - p_WTip
        rows["time"].append(root.get_time())
        rows["measured_wrench"].append(servo.get_measured_wrench_input_port().Eval(servo_context).copy())
        rows["force_on_table"].append(force)
        rows["contact_offset"].append(offset)
    result = {name: np.array(values) for name, values in rows.items()}
    result["pairs"] = pairs
    inspector = plant.get_geometry_query_input_port().Eval(plant_context).inspector()
    table_body = plant.GetBodyByName("table_top")

    def friction(body):
        (geometry,) = plant.GetCollisionGeometriesForBody(body)
        return inspector.GetProximityProperties(geometry).GetProperty("material", "coulomb_friction")

    result["mu"] = CalcContactFrictionFromSurfaceProperties(
        friction(plant.get_body(tip_body)), friction(table_body)
    ).dynamic_friction()
    result["servo_gains"] = servo.gains()
    result["specification"] = servo.specification()
    result["controller_plant"] = built.controller_plant
    result["effort_limits"] = (plant.GetEffortUpperLimits(), plant.MakeActuationMatrix())
    return result


@pytest.mark.parametrize("source", ["wrist_sensor", "contact_results"])
def test_normal_force_settles_within_5_percent_in_every_constant_force_phase(scenario, run, contact, source):
    """Claim 1: the normal force holds its set-point. Checked on what the controller regulates
    (the wrist sensor, as logged) and on the force the tip really exerts (the plant's contact
    results). From `force_settle_time` = 50 ms after a set-point change on (measured: within 5 %
    after ≤ 20 ms) every sample is within the specification's 5 %. The residual error (≈ 2 %) is
    friction leaking into the normal direction through Λ's coupling, divided by 1 + k_f."""
    if source == "wrist_sensor":
        time, normal = run.log["time"], -run.log["force_measured"][:, NORMAL]
    else:
        time, normal = contact["time"], -contact["force_on_table"][:, NORMAL - 3]
    phases = constant_force_phases(scenario)
    assert len(phases) == 3  # 10 N, the 15 N step, back to 10 N
    for phase in phases:
        mask = settled(time, phase, scenario)
        assert mask.sum() > 10
        np.testing.assert_allclose(
            normal[mask], -phase[2][NORMAL], rtol=FORCE_TOLERANCE, err_msg=f"force phase {phase[:2]} ({source})"
        )


def test_in_plane_path_error_stays_under_10_mm(run):
    """Claim 2: motion control in x, y holds the path, over the whole run. The approach is included:
    while the tip falls onto the table the force command has no reaction to balance it and,
    through Λ⁻¹'s coupling, pulls the tip sideways (≈ 3 mm, the largest error of the run); once
    in contact the error is friction lag, ≈ 1 mm. 10 mm is the specification."""
    error = np.linalg.norm(in_plane_error(run.log), axis=1)
    assert error.max() < PATH_TOLERANCE
    # The metric the run reports is the same quantity (motion-controlled translations only).
    np.testing.assert_allclose(run.metrics["position_error_max"], error.max(), rtol=1e-12)


def test_force_steps_change_the_in_plane_motion_only_through_friction(scenario, run, run_without_force_steps, contact):
    """Claim 3a: decoupling, force -> motion. The 10 -> 15 -> 10 N steps happen while the tip slides
    in +x. Compared with the same run without the steps, the in-plane error changes by less than
    0.5 mm (5 % of the path budget) at every sample, and once settled the change is exactly what
    the larger friction force explains: Δe = −K_p⁻¹ [Λ⁻¹ ΔW]_motion with ΔW the change of the
    friction wrench at the tool tip (μ ΔN against the sliding direction, applied at the contact
    point), ΔN the measured change of normal force, the normal row of the acceleration held at zero
    by the contact, and Λ⁻¹ = J M⁻¹ Jᵀ from Drake's mass matrix. That quasi-static prediction is
    good to 0.03 mm (≈ 10 % of the 0.33 mm effect; measured ≤ 0.007 mm): it neglects the
    closed loop's lag (30 rad/s) behind the slowly varying configuration."""
    phases = constant_force_phases(scenario)
    step_start, step_end = phases[1][0], phases[2][0]
    time = run.log["time"]
    np.testing.assert_array_equal(time, run_without_force_steps.log["time"])
    change = in_plane_error(run.log) - in_plane_error(run_without_force_steps.log)
    before = time < step_start
    np.testing.assert_array_equal(change[before], 0.0)  # the same simulation until the step
    window = (time >= step_start) & (time <= step_end + 0.5)
    assert np.linalg.norm(change[window], axis=1).max() < 0.0005

    plant = contact["controller_plant"]
    context = plant.CreateDefaultContext()
    tip = plant.GetFrameByName(scenario.operational_frames[0].frame)
    Kp = contact["servo_gains"]["kp"]
    Omega, Omega_bar = contact["specification"]
    motion = np.flatnonzero(np.diag(Omega) > 0.5)
    force_rows = np.flatnonzero(np.diag(Omega_bar) > 0.5)
    reference = run_without_force_steps.log
    delta_normal = -(run.log["force_measured"][:, NORMAL] - reference["force_measured"][:, NORMAL])
    settled_15 = np.flatnonzero(settled(time, phases[1], scenario) & (time >= step_start + 0.2))
    assert settled_15.size > 100
    for i in settled_15[::10]:
        plant.SetPositions(context, reference["q"][i])
        J = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, tip, np.zeros(3), plant.world_frame(), plant.world_frame()
        )
        Lambda_inv = J @ np.linalg.solve(plant.CalcMassMatrix(context), J.T)
        v_tip = (J @ reference["v"][i])[3:]
        sliding = np.r_[v_tip[:2], 0.0] / np.linalg.norm(v_tip[:2])
        delta_friction = -contact["mu"] * delta_normal[i] * sliding
        j = np.argmin(np.abs(contact["time"] - time[i]))
        offset = contact["contact_offset"][j]
        delta_W = np.r_[np.cross(offset, delta_friction), delta_friction]
        # The contact keeps the normal acceleration at zero: it adds whatever normal force that takes.
        constrained = np.ix_(force_rows, force_rows)
        delta_W[force_rows] -= np.linalg.solve(Lambda_inv[constrained], (Lambda_inv @ delta_W)[force_rows])
        predicted = np.zeros(6)
        predicted[motion] = -np.linalg.solve(Kp[np.ix_(motion, motion)], (Lambda_inv @ delta_W)[motion])
        np.testing.assert_allclose(change[i], predicted[3:5], atol=3e-5, err_msg=f"t = {time[i]:.3f} s")


def test_sliding_does_not_disturb_the_normal_force(scenario, run):
    """Claim 3b: decoupling, motion -> force. Wherever the tip is commanded to slide at a constant
    set-point (the 0.25 m leg in +y at 10 N, the +x leg at 10 and 15 N), from the settling time on,
    the measured normal force stays within the specification's 5 % of its set-point, with the
    friction (2-3 N) dragging the tip the whole time."""
    time, log = run.log["time"], run.log
    speed = np.linalg.norm(np.gradient(log["p_desired"][:, IN_PLANE], time, axis=0), axis=1)
    sliding = speed > 0.01  # m/s
    checked = 0
    for phase in constant_force_phases(scenario):
        mask = settled(time, phase, scenario) & sliding
        checked += mask.sum()
        normal = -log["force_measured"][mask, NORMAL]
        np.testing.assert_allclose(normal, -phase[2][NORMAL], rtol=FORCE_TOLERANCE, err_msg=f"phase {phase[:2]}")
    assert checked * scenario.logging.period > 2.5  # s of sliding checked: most of both legs


def test_wrist_sensor_measures_the_contact_force(scenario, contact):
    """Claim 4: the wrist sensor (the ft_sensor weld's reaction, tared for the tool's weight) reads
    the force the tip exerts on the table, as the plant's contact results give it. In every
    constant-force phase from the settling time on they agree within 0.05 N (0.5 % of 10 N): the
    sensor neglects only the tool's inertial wrench, 0.2 kg × the tip's normal acceleration, and
    0.05 N would take 0.25 m/s². The tip is the robot's only contact, so the sensor sees it all."""
    assert {frozenset(pair) for pair in contact["pairs"]} == {frozenset(("tool_tip", "table_top"))}
    time = contact["time"]
    measured = contact["measured_wrench"][:, NORMAL]
    truth = contact["force_on_table"][:, NORMAL - 3]
    for phase in constant_force_phases(scenario):
        mask = settled(time, phase, scenario)
        np.testing.assert_allclose(measured[mask], truth[mask], atol=0.05, err_msg=f"phase {phase[:2]}")


def test_no_joint_exceeds_its_effort_limit(run, contact):
    """Claim 5: the commanded joint torques stay inside the URDF's effort limits (the servo would
    clamp them and report it). The largest ratio (≈ 0.7, joint 2) is the impact of the approach."""
    upper, B = contact["effort_limits"]
    limit = np.abs(B) @ upper  # B = I for the PUMA: joint i's limit
    assert np.max(np.abs(run.log["tau"]) / limit) < 1.0
    assert run.metrics["torque_saturated_fraction"] == 0.0
