"""Several effectors on one tree, in simulation: tree_five_link, torso_bimanual, torso_bimanual_object."""

import numpy as np
import pytest

from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import load_scenario
from opspace.systems.allocator import STATUS_EXACT
from opspace.systems.topology import TreeTopology

pytestmark = pytest.mark.slow  # each test simulates seconds of a scenario


@pytest.fixture(scope="module", params=["tree_five_link", "torso_bimanual"])
def two_effectors(request):
    return run_scenario(load_scenario(request.param))


def test_both_effectors_are_controlled_through_a_shared_trunk(two_effectors):
    """The two operational frames' chains share joints (the trunk), so their stacked Λ is coupled:
    its off-diagonal block is not zero. A stacked model of two independent arms would have it 0."""
    built = two_effectors.built
    topology = TreeTopology.FromPlant(built.controller_plant)
    names = [config.frame for config in built.servo.operational_frames.configs]
    assert topology.shared_joints(*names)
    model = built.estimator.get_operational_model_output_port().Eval(
        built.estimator.GetMyContextFromRoot(built.simulator.get_context())
    )
    first = built.servo.operational_frames.slices[0]
    second = built.servo.operational_frames.slices[1]
    coupling = np.abs(model.Lambda[first, second]).max()
    assert coupling > 1e-3 * np.abs(model.Lambda).max()


def test_both_effectors_track_their_trajectories(two_effectors):
    """Each effector follows its own trajectory at the same time: measured 0.07 mm (five-link) and
    0.22 mm, 0.8 mrad (torso); tolerance 0.5 mm, 3 mrad, for the 100 Hz model of the coupled
    stack while both arms move."""
    metrics = two_effectors.metrics
    errors = two_effectors.log["p_desired"] - two_effectors.log["p_measured"]
    per_frame = np.linalg.norm(errors.reshape(len(errors), 2, 3), axis=2)
    frames = two_effectors.built.servo.operational_frames
    for k in range(2):
        translational = frames.rows(k)[frames.rows(k) >= 3] - 3
        e = errors.reshape(len(errors), 2, 3)[:, k, translational]
        assert np.linalg.norm(e, axis=1).max() < 5e-4, f"frame {k}"
    assert per_frame.shape[1] == 2
    if "rotation_error_max" in metrics:
        assert metrics["rotation_error_max"] < 3e-3
    assert metrics["torque_ratio_max"] < 1.0


def test_the_torso_holds_one_box_with_both_hands():
    """The two grasps are on one tree (their chains share the waist and torso): the augmented
    object's F⊕ is split by the allocator with the shared joints' limits on their total torque.
    Measured 0.08 mm, 0.7 mrad; tolerance 0.5 mm, 3 mrad."""
    result = run_scenario(load_scenario("torso_bimanual_object"))
    assert result.metrics["position_error_max"] < 5e-4
    assert result.metrics["rotation_error_max"] < 3e-3
    assert result.metrics["torque_ratio_max"] < 1.0
    assert np.all(result.log["allocation_status"] == STATUS_EXACT)
    lower, upper = result.built.allocator.internal_bounds
    internal = result.log["internal_wrench"]
    assert np.all(internal >= lower - 1e-4) and np.all(internal <= upper + 1e-4)


@pytest.mark.parametrize("dextrous", [True, False])
def test_the_allocated_torque_holds_the_null_space_terms_once(dextrous):
    """With an allocator, Γ = Σ J_iᵀ F_i + N_T (g − k_vn A v) (eq. 9, 10) [+ N_T Γ₀ of the
    dextrous section, eq. 13]: each null-space term once, whichever systems are present. After the
    first ticks (estimator, servo and dextrous at 0, allocator at 0.5 ms; the plant's state the
    same from 0 to 1 ms), Γ − Jᵀ F is compared with N_T (g − k_vn A v) computed here from Drake's
    mass matrix, gravity and Jacobian (eq. 8, 9) at the configuration of the estimator's model
    (the initial one) and the velocity the servo saw, plus the dextrous output: 1e-9 of |g| (two
    computations of the same products, κ(A) ≈ 1e3)."""
    from pydrake.systems.analysis import Simulator

    from opspace.diagrams.builder import build_diagram

    scenario = load_scenario("torso_bimanual_object", [] if dextrous else ["dextrous=null"])
    built = build_diagram(scenario=scenario)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(0.0007)
    root = simulator.get_context()
    allocator = built.allocator
    allocator_context = allocator.GetMyContextFromRoot(root)
    x = allocator.get_estimated_state_input_port().Eval(allocator_context)
    J, *_ = allocator.CalcKinematics(x)
    F = allocator.get_effector_wrenches_output_port().Eval(allocator_context)
    logger = built.loggers["generalized_force"]  # the torque the plant receives
    Gamma = logger.get_input_port().Eval(logger.GetMyContextFromRoot(root))
    plant = built.controller_plant
    context = plant.CreateDefaultContext()  # the initial configuration, the estimator's model's
    n, nq = plant.num_velocities(), plant.num_positions()
    v = x[nq:]
    assert np.abs(v).max() > 1e-3  # the damping term is exercised
    J_model, *_ = allocator.CalcKinematics(np.concatenate([plant.GetPositions(context), np.zeros(n)]))
    A = plant.CalcMassMatrix(context)
    g = -plant.CalcGravityGeneralizedForces(context)
    A_inv = np.linalg.inv(A)
    Jbar = A_inv @ J_model.T @ np.linalg.inv(J_model @ A_inv @ J_model.T)
    N_T = np.eye(n) - J_model.T @ Jbar.T
    expected = N_T @ (g - scenario.servo.null_space_damping * (A @ v))
    assert np.abs(N_T @ g).max() > 1.0  # gravity leaves the null space a real share (N·m)
    if dextrous:
        dextrous_torque = built.dextrous.get_generalized_force_output_port().Eval(
            built.dextrous.GetMyContextFromRoot(root)
        )
        assert np.abs(dextrous_torque).max() > 0.0
        expected = expected + dextrous_torque
    np.testing.assert_allclose(Gamma - J.T @ F, expected, rtol=0, atol=1e-9 * np.abs(g).max())


@pytest.mark.slow
def test_without_the_dextrous_section_the_held_box_is_tracked_and_the_joints_come_to_rest():
    """`--set dextrous=null`: the allocator's Γ still holds N_T g and the damping −k_vn N_T A v.
    Measured: the box tracked to 0.12 mm, 1.9 mrad (34 mm, 46 mrad when they were lost), and the
    joints at rest after the motion (|v| ≤ 1.2e-4 rad/s from 5.5 s; 0.46 rad/s when lost).
    Tolerances 0.5 mm, 3 mrad (as with the dextrous section) and 1e-3 rad/s (10 times the
    residual motion that the 100 Hz model leaves)."""
    result = run_scenario(load_scenario("torso_bimanual_object", ["dextrous=null"]))
    assert result.metrics["position_error_max"] < 5e-4
    assert result.metrics["rotation_error_max"] < 3e-3
    assert np.all(result.log["allocation_status"] == STATUS_EXACT)
    late = result.log["time"] >= 5.5
    assert np.abs(result.log["v"][late]).max() < 1e-3
