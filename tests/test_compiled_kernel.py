"""Compiled kernels against Drake's own evaluation, which stays the reference.

* the scalar-generic recursions (`systems/recursive_dynamics.py`) on floats against Drake's
  CalcBiasTerm, CalcMassMatrix, CalcGravityGeneralizedForces, CalcJacobianSpatialVelocity,
  CalcBiasSpatialAcceleration and frame poses, for every built-in model and a model built here
  (prismatic and revolute joints on oblique axes, rpy joint origins, a branch, welds, offset frames);
* the compiled terms (C generated from the closed forms) against the same, and the compiled servo
  tick against `OperationalSpaceServo.CalcControl` (motion, force control, null space, saturation,
  non-finite inputs);
* the cache (a second load compiles nothing) and the fallbacks (no compiler, a floating base);
* every built-in scenario's metrics with kernels on and off.
"""

import dataclasses
import logging
import math

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from opspace.diagrams.builder import operational_frames
from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import RobotConfig, builtin_scenarios, load_scenario
from opspace.systems import compiled_kernel
from opspace.systems.compiled_kernel import load_kernel
from opspace.systems.estimator import DynamicParameterEstimatorConfig, singularity_bound
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames, resolve_frame
from opspace.systems.operational_space import operational_space_model
from opspace.systems.recursive_dynamics import (
    TreeModel,
    UnsupportedModel,
    bias_term,
    frame_kinematics,
    gravity_vector,
    mass_matrix,
    outward,
)
from opspace.systems.servo import (
    STATUS_CONTACT_LOST,
    STATUS_NON_FINITE_HELD,
    STATUS_SINGULARITY_BOUNDED,
    STATUS_TORQUE_SATURATED,
    OperationalSpaceServo,
    OperationalSpaceServoConfig,
    TaskGainsConfig,
)

# Both sides compute the same quantities in a different order of floating-point operations: they
# agree to round-off, ~1e-15 relative (measured ≤ 1.2e-13 absolute on the torso's A, entries ~10).
# The bound is 1e-12; relative to each quantity's largest entry (at least 1).
AGREEMENT = 1e-12

needs_compiler = pytest.mark.skipif(compiled_kernel.compiler_command() is None, reason="no C compiler (cc)")

# A model no file of ours has: a prismatic joint on an oblique axis, revolute joints on oblique
# axes with rpy origins, a branch, a welded link with an rpy origin, masses off the joint axes.
_LINK = (
    '<link name="{name}"><inertial><origin xyz="{com}" rpy="0.1 0.2 0.3"/><mass value="{mass}"/>'
    '<inertia ixx="0.03" iyy="0.025" izz="0.02" ixy="0.001" ixz="-0.002" iyz="0.003"/></inertial></link>'
)
TEST_ROBOT_URDF = "\n".join(
    [
        '<robot name="kernel_test_robot">',
        '<link name="base"/>',
        _LINK.format(name="slider", com="0.05 0 0.02", mass=2.0),
        _LINK.format(name="upper", com="0.1 0.02 0", mass=1.5),
        _LINK.format(name="lower", com="0.15 0 -0.01", mass=1.0),
        _LINK.format(name="wrist", com="0 0.03 0.02", mass=0.5),
        _LINK.format(name="branch", com="0.1 0 0", mass=0.7),
        _LINK.format(name="tip", com="0.01 0 0.02", mass=0.2),
        '<joint name="slide" type="prismatic"><parent link="base"/><child link="slider"/>'
        '<origin xyz="0 0 0.3" rpy="0 0.2 0"/><axis xyz="1 0 1"/>'
        '<limit lower="-0.5" upper="0.5" effort="200" velocity="1"/></joint>',
        '<joint name="shoulder" type="revolute"><parent link="slider"/><child link="upper"/>'
        '<origin xyz="0.1 0 0.05" rpy="0.3 -0.1 0.5"/><axis xyz="0 1 1"/>'
        '<limit lower="-3" upper="3" effort="80" velocity="2"/></joint>',
        '<joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>'
        '<origin xyz="0.3 0 0" rpy="0 0 0.7"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="60" velocity="2"/></joint>',
        '<joint name="wrist_weld" type="fixed"><parent link="lower"/><child link="wrist"/>'
        '<origin xyz="0.25 0.01 0" rpy="1.5707963267948966 0 0.4"/></joint>',
        '<joint name="wrist_roll" type="revolute"><parent link="wrist"/><child link="tip"/>'
        '<origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="20" velocity="3"/></joint>',
        '<joint name="branch_joint" type="revolute"><parent link="slider"/><child link="branch"/>'
        '<origin xyz="0 0.1 0" rpy="-0.4 0 0"/><axis xyz="1 0 0"/>'
        '<limit lower="-3" upper="3" effort="40" velocity="2"/></joint>',
        "</robot>",
    ]
)
TEST_ROBOT_FRAMES = [
    OperationalFrameConfig(frame="tip", offset=[0.02, -0.01, 0.08], rpy=[0.2, -0.3, 0.1]),
    OperationalFrameConfig(frame="branch", offset=[0.2, 0.0, 0.0], directions=["wx", "vy", "vz"]),
]


@pytest.fixture(scope="module")
def test_robot(tmp_path_factory):
    path = tmp_path_factory.mktemp("kernel_robot") / "kernel_test_robot.urdf"
    path.write_text(TEST_ROBOT_URDF)
    return make_controller_plant(RobotConfig(file=str(path))), TEST_ROBOT_FRAMES


def _builtin_models():
    models = {}
    for name in sorted(builtin_scenarios()):
        scenario = load_scenario(name)
        models[name] = (make_controller_plant(scenario.robots), operational_frames(scenario))
    return models


@pytest.fixture(scope="module")
def models(test_robot):
    """name -> (controller plant, operational frames): every built-in scenario's and the test robot."""
    return {**_builtin_models(), "test_robot": test_robot}


MODEL_NAMES = sorted(builtin_scenarios()) + ["test_robot"]


def _random_states(plant, count, seed):
    rng = np.random.default_rng(seed)
    lower = np.maximum(plant.GetPositionLowerLimits(), -2.5)
    upper = np.minimum(plant.GetPositionUpperLimits(), 2.5)
    for _ in range(count):
        yield np.concatenate([rng.uniform(lower, upper), rng.uniform(-2.0, 2.0, plant.num_velocities())])


def _drake_reference(plant, frames, x):
    """Drake's evaluation of every term the kernels compute, at the state x."""
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, x)
    stacked = OperationalFrames(plant, frames)
    world = plant.world_frame()
    per_frame = []
    for k, config in enumerate(frames):
        frame = resolve_frame(plant, config.frame, config.model_instance)
        R_WO, p_WO = stacked.pose(context, k)
        offset = np.asarray(config.offset, dtype=float)
        A_WO = plant.CalcBiasSpatialAcceleration(context, JacobianWrtVariable.kV, frame, offset, world, world)
        per_frame.append({"R": R_WO, "p": p_WO, "J": stacked.full_jacobian(context, k), "Jdot_v": A_WO.get_coeffs()})
    return {
        "frames": per_frame,
        "b": plant.CalcBiasTerm(context),
        "A": plant.CalcMassMatrix(context),
        "g": -plant.CalcGravityGeneralizedForces(context),
        "J": stacked.jacobian(context),
    }


def _assert_agrees(actual, expected, what, scale=None):
    scale = max(1.0, float(np.max(np.abs(expected))), scale or 0.0)
    np.testing.assert_allclose(actual, expected, rtol=0, atol=AGREEMENT * scale, err_msg=what)


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_recursions_match_drake(models, name):
    plant, frames = models[name]
    model = TreeModel.from_plant(plant, frames)
    for x in _random_states(plant, 5, seed=1):
        reference = _drake_reference(plant, frames, x)
        states = outward(model, list(x))
        _assert_agrees(np.array(bias_term(model, states)), reference["b"], f"{name} b")
        _assert_agrees(np.array(mass_matrix(model, states), dtype=float), reference["A"], f"{name} A")
        _assert_agrees(np.array(gravity_vector(model, states), dtype=float), reference["g"], f"{name} g")
        for k, expected in enumerate(reference["frames"]):
            R, p, J, Jdot_v = frame_kinematics(model, states, k)
            _assert_agrees(np.array(R).reshape(3, 3), expected["R"], f"{name} R_WO[{k}]")
            _assert_agrees(np.array(p), expected["p"], f"{name} p_WO[{k}]")
            _assert_agrees(np.array(J, dtype=float), expected["J"], f"{name} J[{k}]")
            _assert_agrees(np.array(Jdot_v), expected["Jdot_v"], f"{name} Jdot_v[{k}]")


@needs_compiler
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_compiled_terms_match_drake(models, name):
    plant, frames = models[name]
    kernel = load_kernel(plant, frames)
    assert kernel is not None
    for x in _random_states(plant, 20, seed=2):
        reference = _drake_reference(plant, frames, x)
        per_frame, b = kernel.servo_terms(x)
        _assert_agrees(b, reference["b"], f"{name} b")
        for k, expected in enumerate(reference["frames"]):
            for key in ("R", "p", "J", "Jdot_v"):
                _assert_agrees(per_frame[k][key], expected[key], f"{name} {key}[{k}]")
        A, g, J = kernel.estimator_terms(x[: plant.num_positions()])
        _assert_agrees(A, reference["A"], f"{name} A")
        _assert_agrees(g, reference["g"], f"{name} g")
        _assert_agrees(J, reference["J"], f"{name} stacked J")


def _servo_pair(plant, frames, config):
    compiled = OperationalSpaceServo(plant=plant, frames=frames, config=config)
    reference = OperationalSpaceServo(plant=plant, frames=frames, config=dataclasses.replace(config, compiled="never"))
    assert compiled.compiled and not reference.compiled
    return compiled, reference


def _desired(rng, k):
    """Random desired motions (a rotation up to ~2 rad away, positions, velocities) and wrenches."""
    from pydrake.math import RotationMatrix

    blocks = []
    for _ in range(k):
        R = RotationMatrix.MakeFromOneVector(rng.normal(size=3), 2).matrix()
        blocks.append(np.concatenate([R.ravel(), rng.uniform(-1, 1, 3), rng.normal(size=6), rng.normal(size=6)]))
    return np.concatenate(blocks), rng.normal(size=6 * k) * 10, rng.normal(size=6 * k) * 10


CASES = {
    # name: (model, servo config)
    "puma motion": ("puma_free_motion", OperationalSpaceServoConfig()),
    "puma force": (  # without the force-direction speed guard, which keeps Drake's evaluation
        "puma_surface_force",
        OperationalSpaceServoConfig(
            tasks=[TaskGainsConfig(force_directions=["vz"], task_frame_rpy=[0.1, 0.2, 0.3])],
            force_speed_limit=math.inf,
        ),
    ),
    "puma force guarded": (  # the force-direction speed guard (force_speed_limit) acting on some ticks
        "puma_surface_force",
        OperationalSpaceServoConfig(
            tasks=[TaskGainsConfig(force_directions=["vz", "wx"], task_frame_rpy=[0.1, 0.2, 0.3])],
            force_speed_limit=0.1,
        ),
    ),
    "puma integral": (  # integral action, its limit reached on some ticks
        "puma_free_motion",
        OperationalSpaceServoConfig(tasks=[TaskGainsConfig(ki=[5.0, 5.0, 5.0, 20.0, 20.0, 0.0], integral_limit=[0.5])]),
    ),
    "iiwa null space": ("iiwa_redundant", OperationalSpaceServoConfig(null_space_damping=7.0)),
    "iiwa integral force": (  # integral action in the motion directions beside a force direction
        "iiwa_redundant",
        OperationalSpaceServoConfig(
            tasks=[TaskGainsConfig(ki=[8.0], integral_limit=[1.0], force_directions=["vx"])], force_speed_limit=0.2
        ),
    ),
    "tree two frames": ("tree_five_link", OperationalSpaceServoConfig()),
    "test robot": (
        "test_robot",
        OperationalSpaceServoConfig(tasks=[TaskGainsConfig(kp=[100, 200, 300, 400, 500, 600])]),
    ),
}


@needs_compiler
@pytest.mark.parametrize("case", sorted(CASES))
def test_compiled_tick_matches_calc_control(models, case):
    name, config = CASES[case]
    plant, frames = models[name]
    compiled, reference = _servo_pair(plant, frames, config)
    law = compiled._compiled
    rng = np.random.default_rng(3)
    k = compiled.task_frame_count
    estimator_frames = OperationalFrames(plant, frames)
    context = plant.CreateDefaultContext()
    saturated_seen = unsaturated_seen = null_space_seen = guard_seen = clipped_seen = 0
    m = compiled.operational_frames.num_directions
    for i, x in enumerate(_random_states(plant, 30, seed=4)):
        # The estimator's model at a nearby configuration (it is held between updates).
        plant.SetPositions(context, x[: plant.num_positions()] + rng.normal(scale=0.01, size=plant.num_positions()))
        model = operational_space_model(
            time=0.0,
            q=x[: plant.num_positions()],
            A=plant.CalcMassMatrix(context),
            J=estimator_frames.jacobian(context),
            g=-plant.CalcGravityGeneralizedForces(context),
            epsilon=1 / 500.0,
        )
        desired_motion, desired_wrench, measured_wrench = _desired(rng, k)
        if i % 2:
            # Every other tick the reference is where the frames are, at rest: torques within limits.
            plant.SetPositions(context, x[: plant.num_positions()])
            for j in range(k):
                R_WO, p_WO = estimator_frames.pose(context, j)
                desired_motion[24 * j : 24 * j + 24] = np.concatenate([R_WO.ravel(), p_WO, np.zeros(12)])
        if i % 3 == 0:
            measured_wrench = desired_wrench * rng.uniform(0.6, 1.4)  # in contact: the guard stands aside
        # ∫e: from 0 to beyond the integral limit, so that the anti-windup clips on some ticks.
        integral = rng.normal(scale=0.02 * (i % 4), size=m) if compiled.has_integral_action else None
        Gamma, F, saturated, _, error = reference._control(
            x=x,
            model=model,
            desired_motion=desired_motion,
            desired_wrench=desired_wrench,
            measured_wrench=measured_wrench,
            integral=integral,
        )
        if integral is not None:
            law.integral[:] = integral
        status = law.tick(x, model, desired_motion, desired_wrench, measured_wrench)
        # The bits as the servo's _update composes them: the tick's, and the model's bound.
        assert status == int(saturated) | (STATUS_SINGULARITY_BOUNDED if model.bounded else 0)
        guard_seen += bool(saturated & STATUS_CONTACT_LOST)
        # The null-space force state as Drake's path writes it (the allocator's): N_T (g − k_vn A v).
        null_space = reference.CalcNullSpaceForce(model, x[plant.num_positions() :])
        _assert_agrees(law.null_space_force, null_space, f"{case} null-space force")
        null_space_seen += bool(np.any(null_space))
        if integral is not None:
            # ∫e advanced as the servo's _update advances it (IntegrateError, anti-windup).
            expected = reference.IntegrateError(integral, error, bool(saturated & STATUS_TORQUE_SATURATED))
            _assert_agrees(law.integral, expected, f"{case} integral")
            unclipped = integral + error / config.rate
            clipped_seen += not (saturated & STATUS_TORQUE_SATURATED) and not np.allclose(expected, unclipped)
        if law._module_tick is not None:
            # The CPython-module tick and the ctypes one run the same compiled function: same bits.
            Gamma_module, F_module = law.Gamma.copy(), law.F.copy()
            assert law._ctypes_tick(x, desired_motion, desired_wrench, measured_wrench, integral) == status
            np.testing.assert_array_equal(law.Gamma, Gamma_module)
            np.testing.assert_array_equal(law.F, F_module)
        saturated_seen += bool(saturated & STATUS_TORQUE_SATURATED)
        unsaturated_seen += not saturated & STATUS_TORQUE_SATURATED
        _assert_agrees(law.F, F, f"{case} F")
        _assert_agrees(law.Gamma, Gamma, f"{case} Gamma")
    # The random references drive the torques past the limits on some ticks and not on others.
    assert saturated_seen > 0 and unsaturated_seen > 0
    # The redundant arm's null-space force is exercised, not only zeros (Γ above holds N_T b too).
    assert null_space_seen > 0 or plant.num_velocities() <= law.kernel.model.num_directions
    # Where there is a speed guard it acts on some ticks (and in contact, not); where there is
    # integral action its limit clips on some ticks.
    assert guard_seen > 0 or not len(compiled._guard_axes)
    assert guard_seen < 30
    assert clipped_seen > 0 or not compiled.has_integral_action


AUGMENTED_SCENARIOS = sorted(name for name in builtin_scenarios() if load_scenario(name).object is not None)


@pytest.fixture(scope="module")
def augmented_models(test_robot):
    """name -> (controller plant, frames, load inertia M_O): every built-in scenario with an object
    (its load as the builder computes it) and the test robot's two hands holding one."""
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia

    from opspace.diagrams.builder import load_inertia

    models = {}
    for name in AUGMENTED_SCENARIOS:
        scenario = load_scenario(name)
        models[name] = (
            make_controller_plant(scenario.robots),
            operational_frames(scenario),
            load_inertia(scenario),
        )
    # A tree of our own: the tip and the branch (which share the oblique slide) hold one object at
    # a point O of each, with a load whose centre of mass is off O and whose inertia is not diagonal.
    plant, _ = test_robot
    frames = [
        OperationalFrameConfig(frame="tip", offset=[0.02, -0.01, 0.08], rpy=[0.2, -0.3, 0.1]),
        OperationalFrameConfig(frame="branch", offset=[0.2, 0.0, 0.0], rpy=[-0.5, 0.4, 1.1]),
    ]
    M_O = SpatialInertia.MakeFromCentralInertia(
        1.3, [0.03, -0.02, 0.05], RotationalInertia(0.02, 0.03, 0.025, 0.002, -0.001, 0.003)
    ).CopyToFullMatrix6()
    models["test_robot"] = (plant, frames, M_O)
    return models


AUGMENTED_CASES = {
    # name: (model, servo config, with the load)
    **{f"{name}": (name, None, True) for name in AUGMENTED_SCENARIOS},
    "dual_puma_object integral": (
        "dual_puma_object",
        OperationalSpaceServoConfig(tasks=[TaskGainsConfig(ki=[10.0], integral_limit=[0.5])]),
        True,
    ),
    "dual_puma_object without load": ("dual_puma_object", OperationalSpaceServoConfig(), False),
    "triple_planar_object integral": (
        "triple_planar_object",
        OperationalSpaceServoConfig(
            tasks=[TaskGainsConfig(kp=[100, 200, 300, 400, 500, 600], ki=[4.0], integral_limit=[0.2])]
        ),
        True,
    ),
    "test robot": (
        "test_robot",
        OperationalSpaceServoConfig(null_space_damping=3.0, tasks=[TaskGainsConfig(kp=[100, 200, 300, 400, 500, 600])]),
        True,
    ),
}


@needs_compiler
@pytest.mark.parametrize("case", sorted(AUGMENTED_CASES))
def test_compiled_augmented_tick_matches_calc_control(augmented_models, case):
    # The augmented object's law (eq. 14: each effector's a_i, the load's F_L, F⊕ = Σ a_i + F_L) in
    # the kernel against the servo's own evaluation, at random states, references and ∫e.
    name, config, with_load = AUGMENTED_CASES[case]
    plant, frames, M_O = augmented_models[name]
    if config is None:
        config = load_scenario(name).servo
    load = M_O if with_load else None
    compiled = OperationalSpaceServo(
        plant=plant, frames=frames, config=config, augmented_object=True, load_inertia=load
    )
    reference = OperationalSpaceServo(
        plant=plant,
        frames=frames,
        config=dataclasses.replace(config, compiled="never"),
        augmented_object=True,
        load_inertia=load,
    )
    assert compiled.compiled and not reference.compiled
    law = compiled._compiled
    rng = np.random.default_rng(9)
    stacked = OperationalFrames(plant, frames)
    context = plant.CreateDefaultContext()
    m = stacked.rows(0).size
    saturated_seen = unsaturated_seen = clipped_seen = 0
    for i, x in enumerate(_random_states(plant, 30, seed=10)):
        nq = plant.num_positions()
        plant.SetPositions(context, x[:nq] + rng.normal(scale=0.01, size=nq))
        model = operational_space_model(
            time=0.0,
            q=x[:nq],
            A=plant.CalcMassMatrix(context),
            J=stacked.jacobian(context),
            g=-plant.CalcGravityGeneralizedForces(context),
            epsilon=1 / 500.0,
        )
        desired_motion, wrench, _ = _desired(rng, 1)
        if i % 2:
            # Every other tick nearly at rest where the object is: torques within the limits.
            x = np.concatenate([x[:nq], 0.01 * x[nq:]])
            plant.SetPositions(context, x[:nq])
            R_WO, p_WO = stacked.pose(context, 0)
            desired_motion = np.concatenate([R_WO.ravel(), p_WO, 0.01 * rng.normal(size=12)])
        integral = rng.normal(scale=0.03 * (i % 4), size=m) if compiled.has_integral_action else None
        Gamma, F_plus, saturated, a, error = reference._control(
            x=x,
            model=model,
            desired_motion=desired_motion,
            desired_wrench=wrench,
            measured_wrench=wrench,
            integral=integral,
        )
        if integral is not None:
            law.integral[:] = integral
        status = law.tick(x, model, desired_motion, wrench, wrench)
        assert status == int(saturated) | (STATUS_SINGULARITY_BOUNDED if model.bounded else 0)
        _assert_agrees(law.Gamma, Gamma, f"{case} Gamma")
        _assert_agrees(law.F, F_plus, f"{case} F⊕")
        _assert_agrees(law.effector_dynamics, a, f"{case} effector dynamics a")
        _assert_agrees(law.null_space_force, reference.CalcNullSpaceForce(model, x[nq:]), f"{case} null-space force")
        if integral is not None:
            expected = reference.IntegrateError(integral, error, bool(saturated & STATUS_TORQUE_SATURATED))
            _assert_agrees(law.integral, expected, f"{case} integral")
            clipped_seen += not (saturated & STATUS_TORQUE_SATURATED) and not np.allclose(
                expected, integral + error / config.rate
            )
        if law._module_tick is not None:
            # The CPython-module tick and the ctypes one run the same compiled function: same bits.
            held = law.Gamma.copy(), law.F.copy(), law.effector_dynamics.copy()
            assert law._ctypes_tick(x, desired_motion, wrench, wrench, integral) == status
            for after, before in zip((law.Gamma, law.F, law.effector_dynamics), held):
                np.testing.assert_array_equal(after, before)
        saturated_seen += bool(saturated & STATUS_TORQUE_SATURATED)
        unsaturated_seen += not saturated & STATUS_TORQUE_SATURATED
    assert saturated_seen > 0 and unsaturated_seen > 0
    assert clipped_seen > 0 or not compiled.has_integral_action


@needs_compiler
def test_compiled_augmented_tick_holds_on_non_finite_input(augmented_models):
    plant, frames, M_O = augmented_models["dual_puma_object"]
    config = OperationalSpaceServoConfig()
    servo = OperationalSpaceServo(plant=plant, frames=frames, config=config, augmented_object=True, load_inertia=M_O)
    law = servo._compiled
    x = next(_random_states(plant, 1, seed=11))
    context = plant.CreateDefaultContext()
    nq = plant.num_positions()
    plant.SetPositions(context, x[:nq])
    stacked = OperationalFrames(plant, frames)
    model = operational_space_model(
        time=0.0,
        q=x[:nq],
        A=plant.CalcMassMatrix(context),
        J=stacked.jacobian(context),
        g=-plant.CalcGravityGeneralizedForces(context),
        epsilon=1 / 500.0,
    )
    R_WO, p_WO = stacked.pose(context, 0)
    desired_motion, wrench = np.concatenate([R_WO.ravel(), p_WO, np.zeros(12)]), np.zeros(6)
    bound = STATUS_SINGULARITY_BOUNDED if model.bounded else 0
    assert law.tick(x, model, desired_motion, wrench, wrench) in (bound, bound | STATUS_TORQUE_SATURATED)
    held = law.Gamma.copy(), law.F.copy(), law.null_space_force.copy(), law.effector_dynamics.copy()
    for bad_x, bad_motion, expected in (
        (np.where(np.arange(x.size) == 3, np.nan, x), desired_motion, STATUS_NON_FINITE_HELD),
        (x, np.where(np.arange(24) == 9, np.inf, desired_motion), STATUS_NON_FINITE_HELD | bound),
    ):
        assert law.tick(bad_x, model, bad_motion, wrench, wrench) == expected
        for after, before in zip((law.Gamma, law.F, law.null_space_force, law.effector_dynamics), held):
            np.testing.assert_array_equal(after, before)  # the last finite values, bit for bit


@needs_compiler
@pytest.mark.parametrize("name", AUGMENTED_SCENARIOS + ["test_robot"])
def test_allocator_kinematics_from_the_kernel_match_drake(augmented_models, name):
    # The allocator's per-tick kinematics (stacked J at O, the grasp points p_WF, O, and E from
    # them) from one compiled call against its pydrake evaluation (CalcJacobianSpatialVelocity,
    # CalcPoseInWorld), at random states.
    from opspace.systems.allocator import AugmentedObjectAllocator, AugmentedObjectAllocatorConfig

    plant, frames, _ = augmented_models[name]
    config = AugmentedObjectAllocatorConfig()
    compiled = AugmentedObjectAllocator(plant=plant, frames=frames, config=config)
    reference = AugmentedObjectAllocator(
        plant=plant, frames=frames, config=dataclasses.replace(config, compiled="never")
    )
    assert compiled.compiled and not reference.compiled
    for x in _random_states(plant, 20, seed=12):
        for label, actual, expected in zip(
            ("J", "grasp points", "O", "E"), compiled.CalcKinematics(x), reference.CalcKinematics(x)
        ):
            _assert_agrees(actual, expected, f"{name} {label}")


@needs_compiler
def test_force_speed_guard_and_integral_action_are_compiled(models):
    # The whole law is in the kernel: the speed guard of force directions (a finite
    # force_speed_limit) and integral action (ki) no longer keep Drake's evaluation.
    plant, frames = models["puma_surface_force"]
    for config in (
        OperationalSpaceServoConfig(tasks=[TaskGainsConfig(force_directions=["vz"])], force_speed_limit=0.1),
        OperationalSpaceServoConfig(tasks=[TaskGainsConfig(ki=[5.0])]),
    ):
        assert OperationalSpaceServo(plant=plant, frames=frames, config=config).compiled


@needs_compiler
def test_compiled_tick_holds_on_non_finite_input(models):
    plant, frames = models["puma_free_motion"]
    compiled, _ = _servo_pair(plant, frames, OperationalSpaceServoConfig())
    law = compiled._compiled
    rng = np.random.default_rng(5)
    x = next(_random_states(plant, 1, seed=6))
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, x[:6])
    model = operational_space_model(
        time=0.0,
        q=x[:6],
        A=plant.CalcMassMatrix(context),
        J=OperationalFrames(plant, frames).jacobian(context),
        g=-plant.CalcGravityGeneralizedForces(context),
        epsilon=1 / 500.0,
    )
    desired_motion, wrench, _ = _desired(rng, 1)
    bound = STATUS_SINGULARITY_BOUNDED if model.bounded else 0
    assert law.tick(x, model, desired_motion, wrench, wrench) in (bound, bound | STATUS_TORQUE_SATURATED)
    held = law.Gamma.copy(), law.F.copy(), law.null_space_force.copy()
    infinite_motion = np.where(np.arange(24) == 10, np.inf, desired_motion)
    # As the servo's _update: a non-finite state holds with bit 1 alone; a non-finite command (from
    # the desired motion) holds with bit 1 and the model's bound bit.
    for bad_x, bad_motion, expected in (
        (np.where(np.arange(12) == 7, np.nan, x), desired_motion, STATUS_NON_FINITE_HELD),
        (x, infinite_motion, STATUS_NON_FINITE_HELD | bound),
    ):
        assert law.tick(bad_x, model, bad_motion, wrench, wrench) == expected
        np.testing.assert_array_equal(law.Gamma, held[0])  # the last finite command, bit for bit
        np.testing.assert_array_equal(law.F, held[1])
        np.testing.assert_array_equal(law.null_space_force, held[2])


@needs_compiler
def test_cache_second_load_compiles_nothing(test_robot, tmp_path, monkeypatch):
    plant, frames = test_robot
    monkeypatch.setenv("OPSPACE_CACHE_DIR", str(tmp_path))
    first = load_kernel(plant, frames)
    assert first is not None and not first.build.cached and first.build.compilation_seconds > 0
    # Only the finished files are left (the build directory is removed; the rename is atomic).
    assert sorted(p.suffix for p in tmp_path.iterdir()) == [".c", ".so"]
    monkeypatch.setenv("CC", "/nonexistent/cc")  # a second load must not need the compiler
    second = load_kernel(plant, frames)
    assert second is not None and second.build.cached and second.build.total_seconds == 0
    x = next(_random_states(plant, 1, seed=7))
    np.testing.assert_array_equal(second.servo_terms(x)[1], first.servo_terms(x)[1])


def test_fallback_without_compiler_is_logged(test_robot, tmp_path, monkeypatch, caplog):
    plant, frames = test_robot
    monkeypatch.setenv("OPSPACE_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "/nonexistent/cc")
    with caplog.at_level(logging.WARNING, logger="opspace.kernels"):
        servo = OperationalSpaceServo(plant=plant, frames=frames, config=OperationalSpaceServoConfig())
    assert not servo.compiled
    assert any("no C compiler" in record.getMessage() for record in caplog.records)


def test_unsupported_joint_falls_back(floating_upper_body, caplog):
    frame = floating_upper_body.GetBodyByName("pelvis").body_frame().name()
    frames = [OperationalFrameConfig(frame=frame)]
    with pytest.raises(UnsupportedModel, match="quaternion_floating"):
        TreeModel.from_plant(floating_upper_body, frames)
    with caplog.at_level(logging.WARNING, logger="opspace.kernels"):
        assert load_kernel(floating_upper_body, frames) is None
    assert any("Drake's evaluation runs" in record.getMessage() for record in caplog.records)


def test_bad_compiled_setting_is_named(models):
    plant, frames = models["puma_free_motion"]
    for value in ("sometimes", False):  # False: what YAML makes of an unquoted `off`
        with pytest.raises(ValueError, match=r"servo\.compiled="):
            OperationalSpaceServo(plant=plant, frames=frames, config=OperationalSpaceServoConfig(compiled=value))


# Each scenario runs 0.3 s with kernels (servo and estimator) on and off. The two evaluations differ
# by round-off (1e-15 relative), which the closed loop carries over 300 ticks to at most 3e-14 rad
# in q and 3e-10 N·m in τ (measured); the metrics (errors, torque ratios, margins) must agree to
# 1e-9 relative, a thousand times that, and far below any physical significance.
SCENARIO_SECONDS = 0.3
METRIC_AGREEMENT = 1e-9


@pytest.mark.slow  # two runs of each scenario, with their diagrams built: a few seconds each
@needs_compiler
@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_scenario_metrics_unchanged_with_kernels(name):
    results = {}
    has_allocator = load_scenario(name).allocator is not None
    for setting in ("auto", "never"):
        overrides = [f"duration={SCENARIO_SECONDS}", f"servo.compiled={setting}", f"estimator.compiled={setting}"]
        if has_allocator:
            overrides.append(f"allocator.compiled={setting}")
        scenario = load_scenario(name, overrides)
        results[setting] = run_scenario(scenario)
    on, off = results["auto"], results["never"]
    assert on.built.estimator.compiled and not off.built.estimator.compiled
    if has_allocator:
        assert on.built.allocator.compiled and not off.built.allocator.compiled
    # Every scenario's servo runs compiled: augmented objects, force control with its speed guard.
    assert on.built.servo.compiled and not off.built.servo.compiled
    np.testing.assert_allclose(on.log["q"], off.log["q"], rtol=0, atol=1e-12)
    for key, value in off.metrics.items():
        if key in ("wall_time", "real_time_factor"):
            continue
        if not isinstance(value, float):
            assert on.metrics[key] == value, key
            continue
        if math.isnan(value):
            assert math.isnan(on.metrics[key]), key
            continue
        np.testing.assert_allclose(on.metrics[key], value, rtol=METRIC_AGREEMENT, atol=1e-12, err_msg=key)


MODEL_FIELDS = ("A", "A_inv", "J", "Lambda", "Jbar", "N_T", "g", "p", "N_T_g", "N_T_A", "min_singular_value")


@needs_compiler
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_compiled_estimator_model_matches_reference(models, name):
    plant, frames = models[name]
    kernel = load_kernel(plant, frames)
    stacked = OperationalFrames(plant, frames)
    context = plant.CreateDefaultContext()
    # The estimator's own bound: M_max derived from the moving mass, rotational rows scaled by L.
    max_effective_inertia, length = singularity_bound(plant, stacked, DynamicParameterEstimatorConfig())
    epsilon = 1 / max_effective_inertia
    row_scale = np.where(stacked.rotational_rows(), length, 1.0)
    positions = [x[: plant.num_positions()] for x in _random_states(plant, 10, seed=8)]
    if name == "puma_free_motion":
        # The wrist singularity (q5 = 0: joints 4 and 6 aligned): the bound of bounded_inverse acts.
        positions.append(np.array([0.3, 0.7, -2.8, 0.4, 0.0, 0.2]))
    bounded_seen = False
    for q in positions:
        plant.SetPositions(context, q)
        reference = operational_space_model(
            time=0.5,
            q=q,
            A=plant.CalcMassMatrix(context),
            J=stacked.jacobian(context),
            g=-plant.CalcGravityGeneralizedForces(context),
            epsilon=epsilon,
            row_scale=row_scale,
        )
        compiled = kernel.operational_model(0.5, q, epsilon, row_scale)
        assert compiled.has_null_space == reference.has_null_space
        assert compiled.bounded == reference.bounded
        bounded_seen = bounded_seen or reference.bounded
        # A, J, g are the kernel's terms: to AGREEMENT. The rest are computed by different but
        # backward-stable inversions (Cholesky and Jacobi against LAPACK's LU and eigh), which
        # agree to round-off times the condition number of what is inverted: κ(A) for A⁻¹, and
        # κ(Λ⁻¹) (with its eigenvalues floored at ε, as the bounded inverse treats them) for Λ and
        # everything formed from it (measured: ≤ 5e-12 relative on Λ, κ(Λ⁻¹) 2e2 to 5e5 here).
        # N_T = I − Jᵀ J̄ᵀ is a difference of near-equal terms where the bound acts, so N_T g and
        # N_T A are compared at |g| and |A|.
        J_scaled = row_scale[:, None] * stacked.jacobian(context)
        sigma = np.linalg.eigvalsh(J_scaled @ reference.A_inv @ J_scaled.T)
        kappa_A = np.linalg.cond(reference.A)
        kappa = sigma.max() / max(sigma.min(), epsilon)
        factors = {"A_inv": kappa_A, "Lambda": kappa, "Jbar": kappa, "N_T": kappa, "p": kappa}
        factors.update({"N_T_g": kappa, "N_T_A": kappa, "min_singular_value": kappa_A})
        scales = {"N_T_g": np.max(np.abs(reference.g)), "N_T_A": np.max(np.abs(reference.A))}
        for field in MODEL_FIELDS:
            expected = getattr(reference, field)
            scale = max(1.0, float(np.max(np.abs(expected))), scales.get(field, 0.0))
            np.testing.assert_allclose(
                getattr(compiled, field),
                expected,
                rtol=0,
                atol=AGREEMENT * scale * factors.get(field, 1.0),
                err_msg=f"{name} {field}",
            )
    assert bounded_seen or name != "puma_free_motion"


def test_disabled_gravity_falls_back(tmp_path):
    # Gravity switched off for a model instance is not in the recursions: Drake's evaluation runs.
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    path = tmp_path / "kernel_test_robot.urdf"
    path.write_text(TEST_ROBOT_URDF)
    plant = MultibodyPlant(time_step=0.0)
    instance = Parser(plant).AddModels(str(path))[0]
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base"))
    plant.gravity_field().set_enabled(instance, False)
    plant.Finalize()
    with pytest.raises(UnsupportedModel, match="gravity is disabled"):
        TreeModel.from_plant(plant, TEST_ROBOT_FRAMES)
