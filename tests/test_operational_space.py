"""The operational-space math (systems/operational_space.py) against independent references."""

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import MultibodyForces

from opspace.systems.operational_space import (
    bounded_inverse,
    direction_indices,
    dynamically_consistent_inverse,
    frame_rotation,
    inverse_mass_matrix,
    kinetic_energy_matrix,
    null_space_projector,
    operational_bias,
    operational_gravity,
    operational_space_model,
    rotation_error,
    specification_matrices,
)

EPSILON = 1.0 / 500.0  # the estimator's default singularity threshold


def drake_terms(plant, context, frames, q, v):
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    A = plant.CalcMassMatrix(context)
    J = frames.jacobian(context)
    g = -plant.CalcGravityGeneralizedForces(context)
    b = plant.CalcBiasTerm(context)
    Jdot_v = frames.bias_acceleration(context)
    return A, J, g, b, Jdot_v


def test_eq2_equals_eq7_for_the_non_redundant_puma(puma, puma_configurations):
    plant, context, frames = puma
    for q in puma_configurations:
        A, J, *_ = drake_terms(plant, context, frames, q, np.zeros(6))
        Lambda_eq2 = np.linalg.inv(J).T @ A @ np.linalg.inv(J)  # J⁻ᵀ A J⁻¹
        Lambda_eq7 = kinetic_energy_matrix(J, inverse_mass_matrix(A), epsilon=EPSILON)
        # Both are exact inverses away from singularity (σ_min(J) > 0.1): agreement to rounding,
        # relative to ‖Λ‖ (cond(J)² ≈ 1e3 amplifies the 1e-16 rounding).
        np.testing.assert_allclose(Lambda_eq7, Lambda_eq2, rtol=0, atol=1e-10 * np.abs(Lambda_eq2).max())


def test_mu_and_p_agree_with_drake_inverse_dynamics_in_operational_space(puma, puma_configurations):
    """F = Λ ẍ + μ + p must equal J⁻ᵀ τ_ID with τ_ID Drake's inverse dynamics for v̇ = J⁻¹(ẍ − J̇v)."""
    plant, context, frames = puma
    rng = np.random.default_rng(1)
    for q in puma_configurations:
        v = rng.uniform(-1.5, 1.5, 6)
        xddot = rng.uniform(-3, 3, 6)
        A, J, g, b, Jdot_v = drake_terms(plant, context, frames, q, v)
        A_inv = inverse_mass_matrix(A)
        Lambda = kinetic_energy_matrix(J, A_inv, epsilon=EPSILON)
        Jbar = dynamically_consistent_inverse(J, A_inv, Lambda)
        mu = operational_bias(Jbar, Lambda, b, Jdot_v)
        p = operational_gravity(Jbar, g)
        F = Lambda @ xddot + mu + p
        vdot = np.linalg.solve(J, xddot - Jdot_v)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(context, forces)  # gravity enters through the force elements
        tau_id = plant.CalcInverseDynamics(context, vdot, forces)
        F_reference = np.linalg.solve(J.T, tau_id)
        np.testing.assert_allclose(F, F_reference, rtol=0, atol=1e-9 * max(1.0, np.abs(F_reference).max()))
        # Gravity alone (v = 0, ẍ = 0): Jᵀ p = g.
        np.testing.assert_allclose(J.T @ p, g, atol=1e-10 * np.abs(g).max())


def test_bias_acceleration_matches_finite_differences_of_the_jacobian(puma, puma_configurations):
    plant, context, frames = puma
    rng = np.random.default_rng(2)
    h = 1e-6
    for q in puma_configurations[:5]:
        v = rng.uniform(-1, 1, 6)
        *_, Jdot_v = drake_terms(plant, context, frames, q, v)
        plant.SetPositions(context, q + h * v)
        J_plus = frames.jacobian(context)
        plant.SetPositions(context, q - h * v)
        J_minus = frames.jacobian(context)
        # Central difference: O(h²) truncation (~1e-12) plus rounding ~1e-16/h ≈ 1e-10.
        np.testing.assert_allclose(Jdot_v, (J_plus - J_minus) / (2 * h) @ v, atol=1e-8)


def test_dynamically_consistent_inverse_is_the_inverse_for_square_jacobians(puma, puma_configurations):
    plant, context, frames = puma
    for q in puma_configurations:
        A, J, *_ = drake_terms(plant, context, frames, q, np.zeros(6))
        A_inv = inverse_mass_matrix(A)
        Jbar = dynamically_consistent_inverse(J, A_inv, kinetic_energy_matrix(J, A_inv, epsilon=EPSILON))
        np.testing.assert_allclose(Jbar, np.linalg.inv(J), atol=1e-9 * np.abs(np.linalg.inv(J)).max())
        # N_T = I − Jᵀ J̄ᵀ vanishes without redundancy.
        assert np.abs(null_space_projector(J, Jbar)).max() < 1e-9


def random_spd(rng, n):
    X = rng.normal(size=(n, n))
    return X @ X.T + n * np.eye(n)


def test_null_space_is_dynamically_consistent_for_random_redundant_systems():
    """J A⁻¹ N_T Γ₀ = 0 and J J̄ = I for random A (SPD), J (m < n), Γ₀."""
    rng = np.random.default_rng(3)
    for n, m in [(7, 6), (6, 3), (10, 4)]:
        for _ in range(20):
            A = random_spd(rng, n)
            J = rng.normal(size=(m, n))
            A_inv = inverse_mass_matrix(A)
            Lambda = kinetic_energy_matrix(J, A_inv, epsilon=1e-12)
            Jbar = dynamically_consistent_inverse(J, A_inv, Lambda)
            N_T = null_space_projector(J, Jbar)
            Gamma0 = rng.normal(size=n)
            np.testing.assert_allclose(J @ A_inv @ N_T @ Gamma0, 0, atol=1e-10 * np.abs(Gamma0).max())
            np.testing.assert_allclose(J @ Jbar, np.eye(m), atol=1e-10)
            np.testing.assert_allclose(N_T @ N_T, N_T, atol=1e-10)  # a projector


def test_inverse_mass_matrix_is_the_inverse():
    rng = np.random.default_rng(4)
    A = random_spd(rng, 7)
    np.testing.assert_allclose(inverse_mass_matrix(A) @ A, np.eye(7), atol=1e-12)


def test_bounded_inverse_is_exact_above_the_threshold_and_bounded_below():
    rng = np.random.default_rng(5)
    U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    epsilon = 1e-2
    sigma = np.array([3.0, 1.0, 0.5, 0.1, 0.02, 0.011])  # all above ε
    M = U @ np.diag(sigma) @ U.T
    np.testing.assert_allclose(bounded_inverse(M, epsilon), np.linalg.inv(M), rtol=1e-10, atol=1e-10)
    # Below ε: f(σ) = σ/ε² (continuous at ε), never above 1/ε, 0 for an exactly singular direction.
    sigma = np.array([3.0, 1.0, 0.5, epsilon, 0.5 * epsilon, 0.0])
    inverse = bounded_inverse(U @ np.diag(sigma) @ U.T, epsilon)
    eigenvalues = np.sort(np.linalg.eigvalsh(inverse))[::-1]
    expected = np.sort([1 / 3.0, 1.0, 2.0, 1 / epsilon, 0.5 / epsilon, 0.0])[::-1]
    np.testing.assert_allclose(eigenvalues, expected, rtol=1e-9, atol=1e-9)
    assert eigenvalues.max() <= 1 / epsilon * (1 + 1e-12)
    # Continuity across the threshold: f(ε(1 ± δ)) differ by O(δ).
    for delta in (1e-4, 1e-6):
        above = bounded_inverse(np.diag([epsilon * (1 + delta)]), epsilon)[0, 0]
        below = bounded_inverse(np.diag([epsilon * (1 - delta)]), epsilon)[0, 0]
        assert abs(above - below) * epsilon < 3 * delta


def test_exactly_singular_puma_configuration_gives_finite_bounded_outputs(puma):
    """q5 = 0 aligns the joint-4 and joint-6 axes (wrist singularity); q3 = π/2 − atan: elbow."""
    plant, context, frames = puma
    for q in ([0.3, 0.7, -2.5, 0.4, 0.0, 0.2], [0.0, 0.7854, -3.1416, 0.0, 0.0, 0.0]):
        plant.SetPositions(context, q)
        A = plant.CalcMassMatrix(context)
        J = frames.jacobian(context)
        assert np.linalg.svd(J, compute_uv=False)[-1] < 1e-12  # exactly singular
        model = operational_space_model(
            time=0.0, q=np.asarray(q), A=A, J=J, g=-plant.CalcGravityGeneralizedForces(context), epsilon=EPSILON
        )
        for name in ("Lambda", "Jbar", "N_T", "p", "N_T_g", "N_T_A"):
            assert np.all(np.isfinite(getattr(model, name))), name
        assert model.bounded
        assert np.linalg.eigvalsh(model.Lambda).max() <= (1 / EPSILON) * (1 + 1e-9)


def test_rotation_error_is_the_rotation_vector_from_axis_and_angle():
    rng = np.random.default_rng(6)
    angles = list(rng.uniform(0, np.pi, 50)) + [1e-12, 1e-7, np.pi - 1e-5, np.pi - 1e-8, np.pi]
    for angle in angles:
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        R_WE = RotationMatrix(AngleAxis(rng.uniform(0, np.pi), _unit(rng))).matrix()
        R_delta = RotationMatrix(AngleAxis(angle, axis)).matrix()
        error = rotation_error(R_delta @ R_WE, R_WE)
        if angle > np.pi - 1e-6:
            # At π the axis sign is ambiguous: ±axis·π are the same rotation.
            assert min(np.linalg.norm(error - axis * angle), np.linalg.norm(error + axis * angle)) < 1e-6
        else:
            np.testing.assert_allclose(error, axis * angle, atol=1e-9)


def _unit(rng):
    a = rng.normal(size=3)
    return a / np.linalg.norm(a)


def test_specification_matrices_are_complementary_projectors_in_any_task_frame():
    R_WT = frame_rotation([0.3, -0.2, 1.1])
    Omega, Omega_bar = specification_matrices(R_WT, ["vz", "wx"], ["wx", "wy", "wz", "vx", "vy", "vz"])
    np.testing.assert_allclose(Omega + Omega_bar, np.eye(6), atol=1e-15)
    np.testing.assert_allclose(Omega @ Omega, Omega, atol=1e-14)
    np.testing.assert_allclose(Omega_bar @ Omega_bar, Omega_bar, atol=1e-14)
    # Ω̄ selects the task frame's z force and x moment, expressed in world.
    z_T = R_WT[:, 2]
    x_T = R_WT[:, 0]
    np.testing.assert_allclose(Omega_bar[3:, 3:], np.outer(z_T, z_T), atol=1e-14)
    np.testing.assert_allclose(Omega_bar[:3, :3], np.outer(x_T, x_T), atol=1e-14)


def test_specification_must_fit_the_operational_directions():
    with pytest.raises(ValueError, match="force_directions"):
        specification_matrices(frame_rotation([0.3, 0, 0]), ["vz"], ["wz", "vx", "vy"])
    with pytest.raises(ValueError, match="direction='vw'"):
        direction_indices(["vx", "vw"])


def test_theorem_1_bounds_hold_for_random_macro_micro_matrices():
    """λ_k(Λ)/λ_k(Λ_μ) ∈ [1/(1 + η λ_k(Λ_μ)), 1] for random SPD A and J (m ≤ n_μ).

    Λ comes from J A⁻¹ Jᵀ of the whole system, Λ_μ from the micro block of A alone, η from the
    Schur complement of the macro block: three separate computations. The identity they rest on,
    Λ⁻¹ − Λ_μ⁻¹ = W S⁻¹ Wᵀ, is checked too. Tolerances: rounding (1e-9 relative).
    """
    from opspace.systems.operational_space import reduced_effective_inertia

    rng = np.random.default_rng(8)
    for n, micro, m in [(6, [3, 4, 5], 3), (9, [6, 7, 8], 3), (12, [6, 7, 8, 9, 10, 11], 6)]:
        micro = np.array(micro)
        for _ in range(200):
            A = random_spd(rng, n) * rng.uniform(0.1, 10)
            J = rng.normal(size=(m, n))
            result = reduced_effective_inertia(A, J, micro)
            assert np.all(result.ratios <= 1 + 1e-9)
            assert np.all(result.ratios >= result.lower_bounds * (1 - 1e-9))
            macro = np.setdiff1d(np.arange(n), micro)
            A_mm = A[np.ix_(micro, micro)]
            S = A[np.ix_(macro, macro)] - A[np.ix_(macro, micro)] @ np.linalg.solve(A_mm, A[np.ix_(micro, macro)])
            W = J[:, macro] - J[:, micro] @ np.linalg.solve(A_mm, A[np.ix_(micro, macro)])
            difference = J @ np.linalg.solve(A, J.T) - J[:, micro] @ np.linalg.solve(A_mm, J[:, micro].T)
            np.testing.assert_allclose(difference, W @ np.linalg.solve(S, W.T), atol=1e-9 * np.abs(difference).max())


def test_load_wrench_equals_drake_inverse_dynamics_of_the_free_object():
    """F_L = Λ_L ẍ + μ_L + p_L at a point O off the centre of mass, against Drake's inverse dynamics
    of the object as a free body (its generalized forces are the wrench at its origin, in world)."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import MultibodyForces, SpatialInertia, UnitInertia

    from opspace.systems.operational_space import load_wrench

    plant = MultibodyPlant(0.0)
    M_BBo_B = SpatialInertia(2.5, [0.03, -0.02, 0.05], UnitInertia(0.02, 0.03, 0.04, 0.002, -0.001, 0.003))
    body = plant.AddRigidBody("object", M_BBo_B)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(9)
    X_BO = RigidTransform(RollPitchYaw(0.3, -0.2, 0.5), [0.1, 0.05, -0.04])
    M_O = M_BBo_B.Shift(X_BO.translation()).ReExpress(X_BO.rotation().inverse()).CopyToFullMatrix6()
    gravity = plant.gravity_field().gravity_vector()
    for _ in range(5):
        X_WB = RigidTransform(RollPitchYaw(rng.uniform(-1, 1, 3)), rng.uniform(-1, 1, 3))
        omega, v_Bo = rng.uniform(-2, 2, 3), rng.uniform(-1, 1, 3)
        plant.SetFreeBodyPose(context, body, X_WB)
        plant.SetVelocities(context, np.concatenate([omega, v_Bo]))
        alpha, a_O = rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
        r = X_WB.rotation() @ X_BO.translation()  # p_BoO in world
        a_Bo = a_O - np.cross(alpha, r) - np.cross(omega, np.cross(omega, r))
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(context, forces)
        tau_Bo, f = np.split(plant.CalcInverseDynamics(context, np.concatenate([alpha, a_Bo]), forces), 2)
        reference = np.concatenate([tau_Bo - np.cross(r, f), f])  # shifted from Bo to O
        R_WO = (X_WB @ X_BO).rotation().matrix()
        np.testing.assert_allclose(
            load_wrench(M_O, R_WO, omega, np.concatenate([alpha, a_O]), gravity), reference, atol=1e-12 * 100
        )
