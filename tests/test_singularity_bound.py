"""The singularity bound is physical: one unit (kg) in every direction, exact away from a stated
neighbourhood of each singularity, independent of the length unit the model is written in.

On the PUMA 560 and on Universal Robots' UR5 (the vendor's URDF, tests/data/third_party).
"""

import pathlib
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import RobotConfig, load_scenario
from opspace.systems.estimator import DynamicParameterEstimator, DynamicParameterEstimatorConfig
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.servo import OperationalSpaceServo, OperationalSpaceServoConfig, TaskGainsConfig

PUMA_URDF = pathlib.Path(__file__).parents[1] / "models" / "puma560" / "puma560.urdf"
UR5_PACKAGE = pathlib.Path(__file__).parent / "data" / "third_party" / "ur_description"
ARMS = {
    # name: (URDF file, package paths, operational frame, its offset in m)
    "puma": (PUMA_URDF, {}, "tool_tip", [0.0, 0.0, 0.0]),
    "ur5": (UR5_PACKAGE / "urdf" / "ur5_robot.urdf", {"ur_description": str(UR5_PACKAGE)}, "ee_link", [0.0, 0.0, 0.05]),
}
SAMPLES = 1000


def arm(name):
    file, packages, frame, offset = ARMS[name]
    plant = make_controller_plant(RobotConfig(file=str(file), package_paths=packages))
    return plant, [OperationalFrameConfig(frame=frame, offset=offset)]


def held_model(estimator, context, x):
    """The model the estimator holds after an update at state x (its initialization event)."""
    estimator.get_estimated_state_input_port().FixValue(context, x)
    estimator.ExecuteInitializationEvents(context)
    return estimator.get_operational_model_output_port().Eval(context)


def random_configurations(plant, count, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()) for _ in range(count)]


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ARMS))
def test_the_bound_acts_in_at_most_5_percent_of_random_configurations_and_is_exact_elsewhere(name):
    """With the default bound (M_max = moving mass / 0.02²), measured: PUMA 2.3 %, UR5 3.7 % of
    1000 configurations uniform within the joint limits (the former 500 kg-or-kg·m² bound on the
    unscaled Λ: 23 % and 20 %). It acts exactly where an effective mass of the scaled operational
    space exceeds M_max, and elsewhere Λ is the exact (J A⁻¹ Jᵀ)⁻¹: checked as Λ Λ⁻¹ = I in the
    scaled, single-unit coordinates, to 1e-9 (rounding: κ(Λ_s) ε stays below 1e-10 since no
    effective mass exceeds M_max and the lightest is above 0.1 kg)."""
    plant, frames = arm(name)
    estimator = DynamicParameterEstimator(plant=plant, frames=frames, config=DynamicParameterEstimatorConfig())
    context = estimator.CreateDefaultContext()
    zero = np.zeros(plant.num_velocities())
    models = [
        held_model(estimator, context, np.concatenate([q, zero])) for q in random_configurations(plant, SAMPLES, 0)
    ]
    assert np.mean([model.bounded for model in models]) <= 0.05
    D = np.where(OperationalFrames(plant, frames).rotational_rows(), estimator.characteristic_length, 1.0)
    for model in models:
        Lambda_inverse = D[:, None] * (model.J @ np.linalg.solve(model.A, model.J.T)) * D[None, :]
        largest_effective_mass = 1 / np.linalg.eigvalsh(Lambda_inverse)[0]
        assert model.bounded == (largest_effective_mass > estimator.max_effective_inertia)
        if not model.bounded:
            product = (model.Lambda / D[:, None] / D[None, :]) @ Lambda_inverse
            np.testing.assert_allclose(product, np.eye(len(D)), rtol=0, atol=1e-9)


def scaled_urdf(source: pathlib.Path, scale: float, target: pathlib.Path) -> pathlib.Path:
    """The same robot with every length × scale, masses kept, inertias and efforts × scale²
    (N·m = kg·m²/s²); geometry dropped (the controller model registers none)."""
    ElementTree.register_namespace("drake", "http://drake.mit.edu")
    tree = ElementTree.parse(source)
    for parent in list(tree.getroot().iter()):
        for child in list(parent):
            if child.tag in ("visual", "collision"):
                parent.remove(child)
    for element in tree.getroot().iter():
        if "xyz" in element.attrib and element.tag == "origin":
            element.set("xyz", " ".join(str(scale * float(v)) for v in element.get("xyz").split()))
        if element.tag == "inertia":
            for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
                element.set(key, str(scale**2 * float(element.get(key, "0"))))
        if element.tag.endswith("rotor_inertia"):
            element.set("value", str(scale**2 * float(element.get("value"))))
        if element.tag == "limit" and "effort" in element.attrib:
            element.set("effort", str(scale**2 * float(element.get("effort"))))
    tree.write(target)
    return target


def controller(plant, frames):
    estimator = DynamicParameterEstimator(plant=plant, frames=frames, config=DynamicParameterEstimatorConfig())
    servo = OperationalSpaceServo(
        plant=plant,
        frames=frames,
        config=OperationalSpaceServoConfig(tasks=[TaskGainsConfig(kp=[400.0], kv=[40.0])], saturate_torques=False),
    )
    return estimator, estimator.CreateDefaultContext(), servo


@pytest.mark.parametrize("scale", [1000.0, 0.01])
@pytest.mark.parametrize("name", sorted(ARMS))
def test_the_same_physics_in_other_length_units_gives_the_same_torques(tmp_path, name, scale):
    """The arm drawn in mm (scale 1000) or in units of 100 m (0.01): lengths × s, inertias × s²,
    gravity × s, the references' positions and translational velocities × s; gains in 1/s² and 1/s
    are unit-free. Then Γ (N·m) must be s² times the Γ in metres at every configuration, bounded
    or not, and the bound must act at the same ones. Configurations: 30 uniformly random ones and
    three within 1e-4 rad of the wrist singularity (q5 = 0 on both arms), where the bound acts.

    Tolerance 1e-9 of ‖Γ‖: both computations are the same arithmetic with every quantity scaled by
    a power of s; what differs is rounding, amplified by at most the conditioning of Λ_s (below
    M_max / lightest effective mass ≈ 1e6), so ~1e-10 (measured: 2.3e-10 at worst)."""
    file, packages, frame, offset = ARMS[name]
    plant, frames = arm(name)
    scaled_plant = make_controller_plant(RobotConfig(file=str(scaled_urdf(file, scale, tmp_path / "scaled.urdf"))))
    scaled_plant.mutable_gravity_field().set_gravity_vector(scale * plant.gravity_field().gravity_vector())
    scaled_frames = [OperationalFrameConfig(frame=frame, offset=list(scale * np.asarray(offset)))]
    estimator, estimator_context, servo = controller(plant, frames)
    scaled_estimator, scaled_context, scaled_servo = controller(scaled_plant, scaled_frames)

    rng = np.random.default_rng(7)
    configurations = random_configurations(plant, 30, seed=3)
    for q5 in (1e-4, -3e-5, 0.0):
        q = np.array(configurations[0])
        q[4] = q5
        configurations.append(q)
    kinematics = OperationalFrames(plant, frames)
    context = plant.CreateDefaultContext()
    bounded = []
    for q in configurations:
        x = np.concatenate([q, 0.5 * rng.normal(size=plant.num_velocities())])
        plant.SetPositions(context, q)
        R_WE, p_WE = kinematics.pose(context, 0)
        R_WD = R_WE @ np.array([[np.cos(0.05), -np.sin(0.05), 0], [np.sin(0.05), np.cos(0.05), 0], [0, 0, 1]])
        p_WD = p_WE + rng.uniform(-0.02, 0.02, 3)
        V_WD, A_WD = rng.normal(size=6), rng.normal(size=6)
        motion = np.concatenate([R_WD.ravel(), p_WD, V_WD, A_WD])
        length = np.array([1.0] * 9 + [scale] * 3 + [1.0] * 3 + [scale] * 3 + [1.0] * 3 + [scale] * 3)
        zero = np.zeros(6)
        model = held_model(estimator, estimator_context, x)
        scaled_model = held_model(scaled_estimator, scaled_context, x)
        assert model.bounded == scaled_model.bounded
        bounded.append(model.bounded)
        Gamma = servo.CalcControl(x=x, model=model, desired_motion=motion, desired_wrench=zero, measured_wrench=zero)[0]
        scaled_Gamma = scaled_servo.CalcControl(
            x=x, model=scaled_model, desired_motion=length * motion, desired_wrench=zero, measured_wrench=zero
        )[0]
        np.testing.assert_allclose(scaled_Gamma / scale**2, Gamma, rtol=0, atol=1e-9 * np.linalg.norm(Gamma))
    assert any(bounded) and not all(bounded)
    # The bound's settings as derived from the model: L scales with the lengths, M_max not at all.
    np.testing.assert_allclose(scaled_estimator.characteristic_length, scale * estimator.characteristic_length)
    np.testing.assert_allclose(scaled_estimator.max_effective_inertia, estimator.max_effective_inertia)


def test_where_the_bound_acts_all_of_the_coriolis_and_gravity_torques_are_compensated(puma):
    """Near the wrist singularity (q5 = 1e-4, the bound acting, N_T ≠ 0 for this 6-DoF arm) with
    zero gains and references, the servo's Γ must be −Jᵀ Λ J̇v + b + g − k_vn N_T A v: Jᵀ(J̄ᵀ b + p)
    compensates only the part of b and g in the bounded operational space, N_T (b + g) the rest.
    b and g from Drake (CalcBiasTerm, CalcGravityGeneralizedForces); tolerance 1e-9 of ‖b‖ + ‖g‖
    (rounding of the products with N_T, whose entries are O(1))."""
    plant, context, frames = puma
    configs = [OperationalFrameConfig(frame="tool_tip")]
    estimator = DynamicParameterEstimator(plant=plant, frames=configs, config=DynamicParameterEstimatorConfig())
    servo = OperationalSpaceServo(
        plant=plant,
        frames=configs,
        config=OperationalSpaceServoConfig(tasks=[TaskGainsConfig(kp=[0.0], kv=[0.0])], saturate_torques=False),
    )
    q = np.array([0.3, 0.7, -2.5, 0.4, 1e-4, 0.2])
    v = np.array([0.8, -0.6, 1.1, 1.5, -0.9, 1.2])
    x = np.concatenate([q, v])
    model = held_model(estimator, estimator.CreateDefaultContext(), x)
    assert model.bounded and np.abs(model.N_T).max() > 0.1
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    b = plant.CalcBiasTerm(context)
    g = -plant.CalcGravityGeneralizedForces(context)
    J, Jdot_v = frames.jacobian(context), frames.bias_acceleration(context)
    R_WE, p_WE = frames.pose(context, 0)
    motion = np.concatenate([R_WE.ravel(), p_WE, np.zeros(12)])
    zero = np.zeros(6)
    Gamma = servo.CalcControl(x=x, model=model, desired_motion=motion, desired_wrench=zero, measured_wrench=zero)[0]
    servo_damping = OperationalSpaceServoConfig().null_space_damping
    expected = -J.T @ model.Lambda @ Jdot_v + b + g - servo_damping * model.N_T @ model.A @ v
    assert servo_damping > 0
    np.testing.assert_allclose(Gamma, expected, rtol=0, atol=1e-9 * (np.linalg.norm(b) + np.linalg.norm(g)))
    plant.SetVelocities(context, np.zeros(6))


@pytest.mark.slow
def test_the_fraction_of_ticks_with_the_bound_acting_is_a_metric():
    """`singularity_bounded_fraction` counts the servo's status bit 2. Started exactly at the wrist
    singularity (q5 = 0) and held there, the PUMA's bound acts on every tick; on the first second
    of the built-in large-range trajectory, far from any singularity, it never does."""
    held = load_scenario(
        "puma_free_motion",
        ["duration=0.05", "robots[0].initial_positions=[0.0, 0.7854, -2.5, 0.0, 0.0, 0.0]", "trajectories=[]"],
    )
    metrics = run_scenario(held).metrics
    assert metrics["singularity_bounded_fraction"] == 1.0
    moving = run_scenario(load_scenario("puma_free_motion", ["duration=1.0"])).metrics
    assert moving["singularity_bounded_fraction"] == 0.0
