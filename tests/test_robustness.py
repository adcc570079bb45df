"""Robustness as scenario features: the controller's model errors (`controller_model`), sensor
noise and quantisation (`sensors`), and integral action (`servo.tasks[*].ki`)."""

import numpy as np
import pytest

from opspace.diagrams.builder import build_diagram
from opspace.diagrams.robot import InertialErrors, make_controller_plant
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import ControllerModelConfig, PayloadConfig, RobotConfig, load_scenario
from opspace.systems.measurement_noise import MeasurementNoise

IIWA = RobotConfig(name="iiwa", file="package://opspace_models/iiwa14/iiwa14.urdf")
Q = np.array([0.3, 0.7, -0.4, -1.3, 0.5, 0.9, -0.2])


def mass_matrix_and_gravity(plant, q):
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    return plant.CalcMassMatrix(context), plant.CalcGravityGeneralizedForces(context)


def test_scaling_every_link_scales_the_rigid_body_dynamics():
    # A(q) = Σ_links (m J_vᵀ J_v + J_ωᵀ I J_ω) and g(q) = Σ m J_vᵀ g are linear in the masses and
    # the rotational inertias about the centres of mass: scaling both by s scales A and g by s
    # (the iiwa has no rotor inertias). Rounding: 1e-12 relative.
    exact = make_controller_plant(IIWA)
    scaled = make_controller_plant(IIWA, model_error=ControllerModelConfig(mass_scale=1.2, inertia_scale=1.2))
    A, g = mass_matrix_and_gravity(exact, Q)
    A_s, g_s = mass_matrix_and_gravity(scaled, Q)
    np.testing.assert_allclose(A_s, 1.2 * A, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(g_s, 1.2 * g, rtol=1e-12, atol=1e-12)


def test_a_link_scale_changes_that_link_alone():
    exact = make_controller_plant(IIWA)
    error = ControllerModelConfig(link_scales={"iiwa_link_4": [1.5, 0.5]})
    scaled = make_controller_plant(IIWA, model_error=error)
    for body in (exact.GetBodyByName(f"iiwa_link_{i}") for i in range(8)):
        other = scaled.GetBodyByName(body.name())
        M, M_s = body.default_spatial_inertia(), other.default_spatial_inertia()
        mass_ratio = 1.5 if body.name() == "iiwa_link_4" else 1.0
        inertia_ratio = 0.5 if body.name() == "iiwa_link_4" else 1.0
        assert M_s.get_mass() == pytest.approx(mass_ratio * M.get_mass(), rel=1e-14)
        np.testing.assert_allclose(M_s.get_com(), M.get_com(), atol=1e-15)
        I_cm = M.CalcRotationalInertia().ShiftToCenterOfMass(M.get_mass(), M.get_com()).CopyToFullMatrix3()
        I_cm_s = M_s.CalcRotationalInertia().ShiftToCenterOfMass(M_s.get_mass(), M_s.get_com()).CopyToFullMatrix3()
        np.testing.assert_allclose(I_cm_s, inertia_ratio * I_cm, rtol=1e-12, atol=1e-14)


def test_random_errors_are_seeded_and_within_their_band():
    error = ControllerModelConfig(random_error=0.2, seed=7)
    exact = make_controller_plant(IIWA)
    first = make_controller_plant(IIWA, model_error=error)
    again = make_controller_plant(IIWA, model_error=error)
    other = make_controller_plant(IIWA, model_error=ControllerModelConfig(random_error=0.2, seed=8))
    ratios = np.array(
        [
            first.GetBodyByName(f"iiwa_link_{i}").default_mass() / exact.GetBodyByName(f"iiwa_link_{i}").default_mass()
            for i in range(8)
        ]
    )
    assert np.all(ratios >= 0.8) and np.all(ratios <= 1.2) and np.ptp(ratios) > 0.05
    np.testing.assert_array_equal(mass_matrix_and_gravity(first, Q)[0], mass_matrix_and_gravity(again, Q)[0])
    assert not np.allclose(mass_matrix_and_gravity(first, Q)[0], mass_matrix_and_gravity(other, Q)[0])
    # The draws are recorded, link by link, in the file's order.
    errors = InertialErrors(error)
    scales = errors.of_robot("iiwa")
    drawn = [scales(f"iiwa_link_{i}")[0] for i in range(8)]
    np.testing.assert_allclose(drawn, ratios, rtol=1e-14)


def test_an_unknown_payload_is_in_the_simulated_plant_only():
    scenario = load_scenario("puma_free_motion")
    payload = PayloadConfig(robot="puma", frame="tool_tip", mass=3.0, p_FCm=[0.0, 0.0, 0.05], radius=0.04)
    scenario.controller_model.unknown_payloads = [payload]
    built = build_diagram(scenario=scenario)
    plant, controller = built.plant, built.controller_plant
    context, controller_context = plant.CreateDefaultContext(), controller.CreateDefaultContext()
    # The payload's weight seen at the joints, in closed form: τ_g = J_v(C)ᵀ m g.
    tip = plant.GetFrameByName("tool_tip")
    J_v = plant.CalcJacobianTranslationalVelocity(
        context, _wrt_v(), tip, np.array([0.0, 0.0, 0.05]), plant.world_frame(), plant.world_frame()
    )
    expected = J_v.T @ (3.0 * plant.gravity_field().gravity_vector())
    difference = plant.CalcGravityGeneralizedForces(context) - controller.CalcGravityGeneralizedForces(
        controller_context
    )
    np.testing.assert_allclose(difference, expected, atol=1e-10)


def _wrt_v():
    from pydrake.multibody.tree import JacobianWrtVariable

    return JacobianWrtVariable.kV


def test_measurement_noise_statistics_and_determinism():
    sigma = np.array([1e-3, 0.0, 2.0])
    noise = MeasurementNoise(size=3, standard_deviation=sigma, period=0.001, seed=3)
    ticks = np.arange(20000) * 0.001
    samples = np.array([noise.Measure(np.zeros(3), t) for t in ticks])
    # Gaussian: mean within 4 σ/√N, standard deviation within 4 σ/√(2N) of σ.
    N = len(ticks)
    assert np.all(np.abs(samples.mean(axis=0)) <= 4 * sigma / np.sqrt(N) + 1e-300)
    np.testing.assert_allclose(samples.std(axis=0), sigma, rtol=4 / np.sqrt(2 * N))
    assert np.all(samples[:, 1] == 0.0)
    # Independent from tick to tick: the lag-1 correlation is within 4/√N of 0.
    assert abs(np.corrcoef(samples[:-1, 0], samples[1:, 0])[0, 1]) < 4 / np.sqrt(N)
    # The same tick gives the same draw, however often and in whatever order it is read; a time
    # within the tick's sample gives that sample's.
    np.testing.assert_array_equal(noise.Measure(np.zeros(3), 0.005), samples[5])
    np.testing.assert_array_equal(noise.Measure(np.zeros(3), 0.005 + 1e-7), samples[5])
    other = MeasurementNoise(size=3, standard_deviation=sigma, period=0.001, seed=3, stream=1)
    assert not np.array_equal(other.Measure(np.zeros(3), 0.005), samples[5])


def test_encoder_quantisation_rounds_to_counts():
    step = 2 * np.pi / 2**14
    encoder = MeasurementNoise(size=2, standard_deviation=0.0, resolution=[step, 0.0], period=0.001)
    values = np.array([[0.1234567, 0.1234567], [-1.0000001, 2.5]])
    for value in values:
        y = encoder.Measure(value, 0.0)
        counts = y[0] / step
        assert abs(counts - round(counts)) < 1e-9 and abs(y[0] - value[0]) <= step / 2 + 1e-15
        assert y[1] == value[1]


def test_the_controller_measures_the_noisy_state_and_the_log_keeps_the_true_one():
    scenario = load_scenario("puma_free_motion", ["duration=0.05", "sensors.position_noise=1e-3", "sensors.seed=5"])
    result = run_scenario(scenario)
    diagram = result.built.diagram
    sensors = diagram.GetSubsystemByName("joint_sensors")
    context = sensors.GetMyContextFromRoot(result.built.simulator.get_context())
    true = sensors.get_true_value_input_port().Eval(context)
    measured = sensors.get_measured_value_output_port().Eval(context)
    nq = result.built.controller_plant.num_positions()
    np.testing.assert_allclose(measured - true, sensors.noise(context.get_time()), rtol=0, atol=1e-15)
    assert 0 < np.abs(measured - true)[:nq].max() < 6e-3  # σ = 1 mrad, 6 joints: within 6 σ
    np.testing.assert_allclose(result.log["q"][-1], true[:nq], atol=1e-12)  # the log is the true state


def test_integral_action_is_bounded_and_stops_under_saturation():
    scenario = load_scenario("puma_free_motion", ["servo.tasks[0].ki=[8000.0]", "servo.tasks[0].integral_limit=[3.0]"])
    servo = build_diagram(scenario=scenario).servo
    assert servo.has_integral_action
    z = np.zeros(6)
    big_error = np.full(6, 0.5)
    for _ in range(100):
        z = servo.IntegrateError(z, big_error, saturated=False)
    Omega, _ = servo.specification()
    acceleration = Omega @ servo.gains()["ki"] @ z
    assert np.all(np.abs(acceleration) <= 3.0 + 1e-12) and np.max(np.abs(acceleration)) > 2.9
    np.testing.assert_array_equal(servo.IntegrateError(z, big_error, saturated=True), z)


@pytest.mark.slow
def test_integral_action_carries_an_unknown_payload():
    """puma_free_motion with a 5 kg payload at the tool tip that the controller does not know.

    Gains with a triple pole at −20 rad/s, (s + 20)³ = s³ + 60 s² + 1200 s + 8000: the payload's
    weight is rejected within the moves. Measured: 2.4 mm rms with integral action (17 mm in the
    first 0.5 s, as the integral builds up), 0.07 mm at rest at the end; the same gains without
    it 10 mm rms. Bounds: the issue's 5 mm rms and 0.1 mm at rest.
    """
    overrides = [
        "controller_model.unknown_payloads=[{robot: puma, frame: tool_tip, mass: 5.0}]",
        "servo.tasks[0].kp=[1200.0]",
        "servo.tasks[0].kv=[60.0]",
    ]
    with_integral = run_scenario(
        load_scenario(
            "puma_free_motion", overrides + ["servo.tasks[0].ki=[8000.0]", "servo.tasks[0].integral_limit=[50.0]"]
        )
    )
    log = with_integral.log
    at_rest = log["time"] >= log["time"][-1] - 0.2
    error = np.linalg.norm(log["p_desired"] - log["p_measured"], axis=1)
    assert with_integral.metrics["position_error_rms"] < 5e-3
    assert error[at_rest].max() < 1e-4


@pytest.mark.slow
def test_the_report_robustness_section_is_made_of_ordinary_runs(tmp_path):
    """Its three pages come from ordinary runs of the product's own keys: each run folder's
    scenario.yaml reproduces the setting it shows, and its figures are that run's metrics."""
    import re

    from opspace.reports import robustness_study
    from opspace.reports.report import ReportContext, build_report

    path = build_report(
        out_dir=tmp_path,
        scenarios=["puma_free_motion", "puma_surface_force"],
        overrides=["duration=0.3"],
        rate_study=False,
        redundancy_study=False,
        held_object_study=False,
        tree_study=False,
        singularity_study=False,
        robustness_draws=2,
    )
    pages = len(re.findall(rb"/Type\s*/Page(?![A-Za-z])", path.read_bytes()))
    assert pages == 1 + 2 * 4 + 3  # title, two scenarios, the section's three pages
    folder = tmp_path / "robustness"
    for seed in (1, 2):
        drawn = load_scenario(str(folder / f"puma_free_motion_draw_{seed:02d}" / "scenario.yaml"))
        assert drawn.controller_model.random_error == 0.2 and drawn.controller_model.seed == seed
    payload = load_scenario(str(folder / "payload_5kg_stiffer_gains_integral" / "scenario.yaml"))
    assert payload.controller_model.unknown_payloads[0].mass == 5.0
    assert payload.servo.tasks[0].ki == [8000.0]
    noisy = load_scenario(str(folder / "noise_1" / "scenario.yaml"))
    assert noisy.sensors.position_noise == 1e-4 and noisy.logging.period == 0.001
    # The payload table's rms is the rms of the run's own log (the cache returns the same runs).
    context = ReportContext(out_dir=tmp_path / "again", scenario_names=["puma_free_motion"], overrides=["duration=0.3"])
    rows = robustness_study.payload_rows(context)
    log = np.load(tmp_path / "again" / "robustness" / "payload_0kg_scenario_gains" / "log.npz")
    error = np.linalg.norm(log["p_desired"][:, :3] - log["p_measured"][:, :3], axis=1)
    assert rows[0].rms == pytest.approx(float(np.sqrt(np.mean(error**2))), rel=1e-12)
