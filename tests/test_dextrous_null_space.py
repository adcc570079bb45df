"""DextrousNullSpace and its potentials, against finite differences and the null-space property."""

import pathlib

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.dextrous_null_space import DextrousNullSpace, DextrousNullSpaceConfig
from opspace.systems.estimator import DynamicParameterEstimator, DynamicParameterEstimatorConfig
from opspace.systems.operational_frames import OperationalFrameConfig
from opspace.systems.operational_space import joint_limit_potential_gradient, mid_range_potential_gradient

GEN3 = pathlib.Path(__file__).parent / "data/third_party/kortex_description/arms/gen3/7dof/urdf/GEN3_URDF_V12.urdf"


@pytest.fixture(scope="module")
def gen3():
    """A 7-DoF arm (redundant for a 6-D task): the vendor's Kinova Gen3 URDF, unedited."""
    return make_controller_plant(
        RobotConfig(file=str(GEN3), package_paths={"kortex_description": str(GEN3.parents[4])})
    )


def model_at(plant, x):
    estimator = DynamicParameterEstimator(
        plant=plant, frames=[OperationalFrameConfig(frame="Bracelet_Link")], config=DynamicParameterEstimatorConfig()
    )
    context = estimator.CreateDefaultContext()
    estimator.get_estimated_state_input_port().FixValue(context, x)
    Simulator(estimator, context).Initialize()
    return estimator.get_operational_model_output_port().Eval(context)


def test_potential_gradients_match_finite_differences():
    rng = np.random.default_rng(0)
    lower, upper = np.array([-1.0, -0.5, -2.0]), np.array([1.0, 1.5, 0.5])
    center = 0.5 * (lower + upper)
    gain, eta, rho0 = 3.0, 0.02, 0.3

    def V(q):
        mid = gain * np.sum((q - center) ** 2)
        rho = np.minimum(q - lower, upper - q)
        limit = np.where(rho < rho0, 0.5 * eta * (1 / rho - 1 / rho0) ** 2, 0.0)
        return mid + limit.sum()

    h = 1e-7
    for _ in range(50):
        q = rng.uniform(lower + 0.02, upper - 0.02)
        gradient = mid_range_potential_gradient(q, center=center, gain=gain) + joint_limit_potential_gradient(
            q, lower=lower, upper=upper, gain=eta, distance=rho0
        )
        numeric = np.array([(V(q + h * e) - V(q - h * e)) / (2 * h) for e in np.eye(3)])
        # Central differences of a smooth (C¹ at ρ₀) potential: relative error ~1e-6.
        np.testing.assert_allclose(gradient, numeric, rtol=1e-5, atol=1e-6)


def test_joint_limit_potential_pushes_away_and_is_zero_beyond_rho0():
    lower, upper = np.array([-1.0]), np.array([1.0])

    def push(q):
        return -joint_limit_potential_gradient(np.array([q]), lower=lower, upper=upper, gain=0.01, distance=0.2)[0]

    assert push(0.0) == 0.0 and push(0.79) == 0.0 and push(-0.79) == 0.0
    assert push(0.95) < 0 < push(-0.95)  # away from the upper and the lower limit
    assert push(0.99) < push(0.95)  # stronger closer in
    assert np.isfinite(push(1.2)) and push(1.2) < 0  # past the limit: finite, still pushing back


def test_null_space_torque_is_the_projected_negative_gradient_and_dynamically_consistent(gen3):
    rng = np.random.default_rng(1)
    config = DextrousNullSpaceConfig(
        joints=["Actuator2", "Actuator4", "Actuator6"],
        k_d=5.0,
        joint_limit_gain=0.01,
        joint_limit_distance=0.3,
    )
    dut = DextrousNullSpace(plant=gen3, config=config)
    lower, upper = gen3.GetPositionLowerLimits(), gen3.GetPositionUpperLimits()
    indices = dut.joint_indices
    for _ in range(5):
        q = rng.uniform(-1.5, 1.5, 7)
        q[indices] = rng.uniform(lower[indices] + 0.05, upper[indices] - 0.05)
        x = np.concatenate([q, rng.uniform(-0.5, 0.5, 7)])
        model = model_at(gen3, x)
        context = dut.CreateDefaultContext()
        dut.get_estimated_state_input_port().FixValue(context, x)
        dut.get_operational_model_input_port().FixValue(context, model)
        context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
        torque = dut.get_generalized_force_output_port().Eval(context)
        # Independent assembly of Γ₀ = −∇V (eq. 11, 12), projected by N_T (eq. 13); the damping
        # −k_vn A v of eq. (10) is the servo's.
        Gamma0 = np.zeros(7)
        Gamma0[indices] -= 2 * config.k_d * (q[indices] - 0.5 * (lower[indices] + upper[indices]))
        Gamma0[indices] -= joint_limit_potential_gradient(
            q[indices], lower=lower[indices], upper=upper[indices], gain=0.01, distance=0.3
        )
        np.testing.assert_allclose(torque, model.N_T @ Gamma0, rtol=1e-12, atol=1e-12)
        # It produces no effector acceleration: J A⁻¹ Γ_nd = 0, to rounding relative to the size
        # of the map and the torque (cond(A) ~ 1e4 for this light arm).
        scale = np.linalg.norm(model.J @ model.A_inv, 2) * np.linalg.norm(torque)
        np.testing.assert_allclose(model.J @ model.A_inv @ torque, 0.0, atol=1e-11 * scale)
        assert np.abs(torque).max() > 1e-3  # and it is not trivially zero


def test_pseudo_inverse_projector_is_not_dynamically_consistent(gen3):
    """I − J⁺J removes J's kinematic null space, not the dynamic one: J A⁻¹ (I − J⁺J) Γ₀ ≠ 0."""
    config = DextrousNullSpaceConfig(
        joints=["Actuator2", "Actuator4", "Actuator6"], k_d=5.0, projector="pseudo_inverse"
    )
    dut = DextrousNullSpace(plant=gen3, config=config)
    rng = np.random.default_rng(2)
    q = rng.uniform(-1.0, 1.0, 7)
    x = np.concatenate([q, np.zeros(7)])
    model = model_at(gen3, x)
    torque = dut.CalcNullSpaceTorque(x, model)
    leak = model.J @ model.A_inv @ torque
    assert np.linalg.norm(leak) > 1e-2 * np.linalg.norm(model.J @ model.A_inv) * np.linalg.norm(torque)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"joints": ["elbow"]}, r"dextrous.joints: 'elbow' is not a joint"),
        ({"k_d": -1.0}, r"dextrous.k_d=-1.0"),
        ({"projector": "kinematic"}, r"dextrous.projector='kinematic'"),
        ({"joint_limit_gain": float("nan")}, r"dextrous.joint_limit_gain=nan"),
        ({"joints": ["Actuator2"], "center": [0.0, 1.0]}, r"dextrous.center=\[0.0, 1.0\]"),
    ],
)
def test_bad_settings_are_named(gen3, change, message):
    with pytest.raises(ValueError, match=message):
        DextrousNullSpace(plant=gen3, config=DextrousNullSpaceConfig(**change))
