"""Theorem 1 (reduced effective inertia) on the built-in macro/micro models, masses randomized."""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.reports.inertia_study import MACRO_MICRO_MODELS, moving_bodies, theorem1_study, within_bounds
from opspace.systems.operational_space import SPATIAL_DIRECTIONS, reduced_effective_inertia

SAMPLES = 1000  # configurations, each with its own random mass distribution
SUBSAMPLE = 100  # for the checks that recompute with Drake or numpy


@pytest.fixture(scope="module", params=list(MACRO_MICRO_MODELS))
def study(request):
    spec = MACRO_MICRO_MODELS[request.param]
    return spec, theorem1_study(**spec, samples=SAMPLES, seed=1)


@pytest.mark.slow
def test_every_eigenvalue_ratio_lies_within_theorem_1_bounds(study):
    """1/(1 + η λ_k(Λ_μ)) ≤ λ_k(Λ)/λ_k(Λ_μ) ≤ 1 for every sample and every k.

    Tolerance: relative 1e-9, for rounding only: an a-priori bound on the error of eigenvalues
    obtained through A⁻¹ is a few κ(A) ε, and κ(A) reaches 8e5 on the planar model (heavy geared
    macro, micro links of 0.1 kg), so a few 1e-10. Measured, the ratios computed as here and
    from the eigenvalues of Λ⁻¹ instead of Λ agree to 1e-13. The smallest true margin to the
    lower bound is about 3e-10 relative (planar model, k = 3: the top eigenvectors of Λ_μ⁻¹ and
    of the macro's term W S⁻¹ Wᵀ nearly coincide and Weyl's inequality is nearly an equality), so
    at those samples 1e-9 would let a small violation pass; the bounds are therefore also checked
    at 1e-11, a hundred times the measured rounding.
    """
    _, result = study
    ratios, lower_bounds = result["ratios"], result["lower_bounds"]
    assert ratios.shape == (SAMPLES, 3)
    assert np.all(ratios <= 1.0 + 1e-9)
    assert np.all(ratios >= lower_bounds * (1.0 - 1e-9))
    assert np.all(ratios <= 1.0 + 1e-11)
    assert np.all(ratios >= lower_bounds * (1.0 - 1e-11))
    assert within_bounds(result).all()
    assert np.all(result["eta"] > 0)
    # The computable bound σ_max(W)²/λ_min(S) is an upper bound on η (rounding tolerance).
    assert np.all(result["eta"] <= result["eta_bound"] * (1 + 1e-9))
    # Fig. 3's comparison: the macro alone (micro locked) is heavier in every direction k.
    assert np.all(result["eigenvalues_macro"] > result["eigenvalues_micro"])


@pytest.mark.slow
def test_eta_equals_the_largest_eigenvalue_of_the_inverse_inertia_difference(study):
    """η (Schur complement: λ_max(W S⁻¹ Wᵀ)) = λ_max(Λ⁻¹ − Λ_μ⁻¹), Λ⁻¹ = J A⁻¹ Jᵀ, Λ_μ⁻¹ = J_μ A_μμ⁻¹ J_μᵀ.

    Also the eigenvalues: Λ's and Λ_μ's recomputed from the inverses. Tolerance: the direct
    difference subtracts two matrices of norm ‖Λ⁻¹‖, up to 10⁶ η on the planar model (its
    rotational direction), so its rounding is a few ε‖Λ⁻¹‖ (measured: 2.6 ε); 1e-12 ‖Λ⁻¹‖.
    """
    _, result = study
    micro = result["micro_velocity_indices"]
    for i in range(0, SAMPLES, SAMPLES // SUBSAMPLE):
        A, J = result["A"][i], result["J"][i]
        Lambda_inv = J @ np.linalg.solve(A, J.T)
        J_micro = J[:, micro]
        Lambda_micro_inv = J_micro @ np.linalg.solve(A[np.ix_(micro, micro)], J_micro.T)
        eta = np.linalg.eigvalsh(Lambda_inv - Lambda_micro_inv).max()
        np.testing.assert_allclose(result["eta"][i], eta, rtol=0, atol=1e-12 * np.linalg.norm(Lambda_inv, 2))
        # Rounding: the eigenvalues of Λ computed from Λ⁻¹ agree to 1e-13 relative (measured).
        np.testing.assert_allclose(result["eigenvalues"][i], 1 / np.linalg.eigvalsh(Lambda_inv), rtol=1e-10)
        np.testing.assert_allclose(result["eigenvalues_micro"][i], 1 / np.linalg.eigvalsh(Lambda_micro_inv), rtol=1e-10)


@pytest.mark.slow
def test_the_samples_are_random_configurations_and_random_mass_distributions(study):
    """The configurations fill the joint box; A and J are Drake's at q with the sample's masses.

    A is checked against the kinetic energy ½ vᵀ A v summed body by body from the nominal model's
    body velocities (which do not depend on masses) with each body's mass and central inertia
    scaled by the recorded factors, plus the motors' reflected inertias G² J_m v_i². J is checked
    against the nominal plant's Jacobian. Tolerances: rounding (1e-10 relative).
    """
    spec, result = study
    plant = make_controller_plant(RobotConfig(file=spec["model_file"]))
    context = plant.CreateDefaultContext()
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    q = result["q"]
    assert np.all(q >= lower) and np.all(q <= upper)
    # Uniform in the box: every joint's samples reach within 2 % of both of its limits.
    span = upper - lower
    assert np.all(q.min(axis=0) < lower + 0.02 * span) and np.all(q.max(axis=0) > upper - 0.02 * span)
    factors = np.concatenate([result["mass_factors"], result["inertia_factors"]], axis=1)
    assert factors.min() >= 0.5 and factors.max() <= 2.0
    assert factors.min() < 0.52 and factors.max() > 1.9
    # Mass and inertia factors are independent draws (not one factor per body).
    assert np.all(np.abs(result["mass_factors"] - result["inertia_factors"]) > 0)

    bodies = {body.name(): body for body in moving_bodies(plant)}
    assert list(result["bodies"]) == list(bodies)
    world = plant.world_frame()
    rotor = np.zeros(plant.num_velocities())
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        reflected = actuator.default_rotor_inertia() * actuator.default_gear_ratio() ** 2
        rotor[actuator.joint().velocity_start()] += reflected
    rng = np.random.default_rng(2)
    rows = [SPATIAL_DIRECTIONS.index(d) for d in spec["directions"]]
    frame = plant.GetFrameByName(spec["frame"])
    for i in range(0, SAMPLES, SAMPLES // SUBSAMPLE):
        plant.SetPositions(context, q[i])
        A_nominal = plant.CalcMassMatrix(context)
        A = result["A"][i]
        # The masses really were changed: A differs from the nominal model's by more than 1 %.
        assert np.linalg.norm(A - A_nominal) > 0.01 * np.linalg.norm(A_nominal)
        J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
        np.testing.assert_allclose(result["J"][i], J[rows], rtol=0, atol=1e-12)
        v = rng.normal(size=plant.num_velocities())
        plant.SetVelocities(context, v)
        energy = 0.5 * np.sum(rotor * v**2)
        for k, body in enumerate(bodies.values()):
            M_BBo_B = body.default_spatial_inertia()
            p_BoBcm_B = M_BBo_B.get_com()
            I_BBcm_B = M_BBo_B.Shift(p_BoBcm_B).CalcRotationalInertia().CopyToFullMatrix3()
            X_WB = body.EvalPoseInWorld(context)
            V_WB = body.EvalSpatialVelocityInWorld(context)
            R_WB = X_WB.rotation().matrix()
            w_WB = V_WB.rotational()
            v_WBcm = V_WB.translational() + np.cross(w_WB, R_WB @ p_BoBcm_B)
            mass = M_BBo_B.get_mass() * result["mass_factors"][i, k]
            I_W = R_WB @ (I_BBcm_B * result["inertia_factors"][i, k]) @ R_WB.T
            energy += 0.5 * mass * v_WBcm @ v_WBcm + 0.5 * w_WB @ I_W @ w_WB
        np.testing.assert_allclose(0.5 * v @ A @ v, energy, rtol=1e-10)
        plant.SetVelocities(context, np.zeros_like(v))


def test_study_rejects_near_singular_micro_configurations():
    """Every accepted sample has σ_min(J_μ) ≥ the threshold; a high threshold rejects some."""
    spec = MACRO_MICRO_MODELS["PUMA 560 + 3R"]
    result = theorem1_study(**spec, samples=50, seed=3, min_singular_value=0.05)
    assert int(result["rejected"]) > 0
    assert np.all(result["micro_singular_value"] >= 0.05)
    micro = result["micro_velocity_indices"]
    for J in result["J"]:
        assert np.linalg.svd(J[:, micro], compute_uv=False)[-1] >= 0.05


def test_study_rejects_bad_input():
    spec = dict(MACRO_MICRO_MODELS["planar 3R + 3R"])
    with pytest.raises(ValueError, match="'no_joint' is not a joint"):
        theorem1_study(**(spec | {"micro_joints": ["no_joint"]}), samples=1, seed=0)
    with pytest.raises(ValueError, match="mass_scale_range"):
        theorem1_study(**spec, samples=1, seed=0, mass_scale_range=(0.0, 2.0))
    with pytest.raises(ValueError, match="at least m = 3 joints"):
        theorem1_study(**(spec | {"micro_joints": ["micro_joint1"]}), samples=1, seed=0)


GANTRY_MASSES = (4e8, 2e8, 1e8)  # kg: bridge (x), carriage (y), ram (z); the "macro"


def gantry_carrying_puma():
    """A heavy three-axis gantry (prismatic x, y, z) with a PUMA 560 hung from its ram, and the
    PUMA's tool tip as the operational frame: a macro so heavy that η λ_k(Λ_μ) is tiny and every
    ratio λ_k(Λ)/λ_k(Λ_μ) is within a hair below 1, while κ(Λ_μ⁻¹) reaches 1e7 (the PUMA's light
    wrist against its heavy arm, and near-singular micro configurations)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import MultibodyPlant

    from opspace.diagrams.robot import make_parser
    from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames

    def link(name, mass):
        return (
            f'<link name="{name}"><inertial><mass value="{mass}"/>'
            f'<inertia ixx="{mass}" iyy="{mass}" izz="{mass}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        )

    def prismatic(name, parent, child, axis, travel):
        return (
            f'<joint name="{name}" type="prismatic"><parent link="{parent}"/><child link="{child}"/>'
            f'<axis xyz="{axis}"/><limit lower="{-travel}" upper="{travel}" effort="1e9" velocity="1"/></joint>'
        )

    bridge, carriage, ram = GANTRY_MASSES
    urdf = (
        f'<robot name="gantry">{link("gantry_base", 1.0)}{link("bridge", bridge)}{link("carriage", carriage)}'
        f"{link('ram', ram)}{prismatic('gantry_x', 'gantry_base', 'bridge', '1 0 0', 2.0)}"
        f"{prismatic('gantry_y', 'bridge', 'carriage', '0 1 0', 2.0)}"
        f"{prismatic('gantry_z', 'carriage', 'ram', '0 0 1', 0.5)}</robot>"
    )
    plant = MultibodyPlant(0.0)
    parser = make_parser(plant)
    (gantry,) = parser.AddModelsFromString(urdf, "urdf")
    (puma,) = parser.AddModels(url="package://opspace_models/puma560/puma560.urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("gantry_base", gantry))
    plant.WeldFrames(
        plant.GetFrameByName("ram", gantry), plant.GetFrameByName("base_link", puma), RigidTransform([0, 0, -1.0])
    )
    plant.Finalize()
    return plant, OperationalFrames(plant, [OperationalFrameConfig(frame="tool_tip")])


def test_theorem_1_holds_to_rounding_on_a_heavy_gantry_carrying_an_arm():
    """On the gantry + PUMA every ratio is 1 − O(η λ_k(Λ_μ)), just below Theorem 1's upper bound 1.

    Computed through an explicit inverse Λ = (Λ⁻¹)⁻¹, the eigenvalues carry errors of about
    κ(Λ⁻¹)·ε, and with κ(Λ_μ⁻¹) up to 1.2e7 here ratios came out as 1 + 1.5e-9 (measured over
    3000 samples), beyond the study's former 1e-9 tolerance. Taken from Λ⁻¹ and Λ_μ⁻¹ directly,
    which differ only by W S⁻¹ Wᵀ (≤ η), the two eigenvalue computations see the same dominant
    matrix: measured, no ratio exceeds 1 (the largest is 1 − 1.5e-13). Tolerance: 1e-12, ten times
    that, about 5000 ε, far below the κ(Λ⁻¹)·ε ≈ 1e-9 the explicit inverse costs.
    """
    plant, frames = gantry_carrying_puma()
    context = plant.CreateDefaultContext()
    micro = np.arange(3, 9)  # the PUMA's joints follow the gantry's three
    lower = np.maximum(plant.GetPositionLowerLimits(), -3.0)
    upper = np.minimum(plant.GetPositionUpperLimits(), 3.0)
    rng = np.random.default_rng(1)
    ratios, lower_bounds, conditions = [], [], []
    while len(ratios) < 1000:
        plant.SetPositions(context, rng.uniform(lower, upper))
        A, J = plant.CalcMassMatrix(context), frames.jacobian(context)
        if np.linalg.svd(J[:, micro], compute_uv=False)[-1] < 1e-3:  # the study's MIN_SINGULAR_VALUE
            continue
        theorem = reduced_effective_inertia(A, J, micro)
        ratios.append(theorem.ratios)
        lower_bounds.append(theorem.lower_bounds)
        conditions.append(theorem.eigenvalues_micro[0] / theorem.eigenvalues_micro[-1])
    ratios, lower_bounds = np.array(ratios), np.array(lower_bounds)
    assert max(conditions) > 1e6  # the conditioning that defeats the explicit inverse is there
    assert np.all(ratios <= 1.0 + 1e-12)
    assert np.all(ratios >= lower_bounds * (1.0 - 1e-12))
    assert within_bounds({"ratios": ratios, "lower_bounds": lower_bounds}, rtol=1e-12).all()
