"""Theorem 1 (reduced effective inertia) over random configurations and random mass distributions.

Khatib (1988), "MACRO/MICRO-MANIPULATOR SYSTEMS": for a macro-manipulator (n_M joints, M) carrying
a micro-manipulator (n_μ ≥ m joints, μ), the combined system's pseudo kinetic energy matrix Λ and
the micro's alone (macro joints locked) Λ_μ satisfy

    1 / (1 + η λ_k(Λ_μ))  ≤  λ_k(Λ) / λ_k(Λ_μ)  ≤  1,        k = 1..m (largest first).

How η is obtained. Partition A and J over the macro and micro velocities,
A = [[A_MM, A_Mμ], [A_μM, A_μμ]], J = [J_M, J_μ]. Inverting A by blocks around A_μμ gives

    Λ⁻¹ = J A⁻¹ Jᵀ = J_μ A_μμ⁻¹ J_μᵀ + W S⁻¹ Wᵀ = Λ_μ⁻¹ + W S⁻¹ Wᵀ,
    S = A_MM − A_Mμ A_μμ⁻¹ A_μM     (the Schur complement of A_μμ in A: the macro's inertia with
                                     the micro joints free, i.e. unactuated),
    W = J_M − J_μ A_μμ⁻¹ A_μM       (the effector velocity per unit macro velocity when the free
                                     micro joints move so as to carry no generalized momentum).

W S⁻¹ Wᵀ is positive semi-definite, so Λ⁻¹ ⪰ Λ_μ⁻¹ and every λ_k(Λ) ≤ λ_k(Λ_μ): the upper bound.
Weyl's inequality on the sum gives λ_k(Λ⁻¹) ≤ λ_k(Λ_μ⁻¹) + λ_max(W S⁻¹ Wᵀ), and inverting (the
k-th largest eigenvalue of Λ is the k-th smallest of Λ⁻¹) gives the lower bound with

    η = λ_max(W S⁻¹ Wᵀ) = λ_max(Λ⁻¹ − Λ_μ⁻¹),    and the computable bound  η ≤ σ_max(W)² / λ_min(S),

since ‖W S⁻¹ Wᵀ‖ ≤ ‖W‖² ‖S⁻¹‖. η is the largest inverse inertia the macro adds at the effector:
small when the macro is heavy (λ_min(S) large); the lower bound is near 1 when η λ_k(Λ_μ) ≪ 1, i.e.
when the combined system feels like the micro alone. `systems.operational_space.
reduced_effective_inertia` evaluates Λ, Λ_μ, their eigenvalues and η; this module samples them.

The study draws configurations uniformly within the joint limits and, for each, a random mass
distribution: every moving body's mass and its rotational inertia about its centre of mass are
scaled by two independent factors, log-uniform in `mass_scale_range` (so a factor and its
reciprocal are equally likely), the centre of mass kept. A positive multiple of a valid central
inertia is valid (the triangle inequalities are homogeneous), and Drake's
`SpatialInertia.MakeFromCentralInertia` checks it. The factors are set as parameters of the
plant's Context (`RigidBody.SetSpatialInertiaInBodyFrame`); the motors' reflected (rotor)
inertias, joint parameters and not body ones, keep their nominal values.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.multibody.tree import BodyIndex, RotationalInertia, SpatialInertia

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.joints import one_dof_joint_indices
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.operational_space import reduced_effective_inertia

PLANAR_MACRO_MICRO = "package://opspace_models/macro_micro/planar_macro_micro.urdf"
PUMA_MICRO = "package://opspace_models/macro_micro/puma_micro.urdf"

# The built-in macro/micro models (models/README.md): micro joints, operational frame, its rows.
MACRO_MICRO_MODELS = {
    "planar 3R + 3R": dict(
        model_file=PLANAR_MACRO_MICRO,
        micro_joints=["micro_joint1", "micro_joint2", "micro_joint3"],
        frame="tool_tip",
        directions=["wz", "vx", "vy"],
    ),
    "PUMA 560 + 3R": dict(
        model_file=PUMA_MICRO,
        micro_joints=["micro_joint1", "micro_joint2", "micro_joint3"],
        frame="tool_tip",
        directions=["vx", "vy", "vz"],
    ),
}

# Configurations where the micro's Jacobian J_μ has a smaller singular value are rejected.
MIN_SINGULAR_VALUE = 1e-3


def macro_micro_terms(A: np.ndarray, J: np.ndarray, micro) -> tuple[np.ndarray, np.ndarray]:
    """(S, W) of the block inversion: S = A_MM − A_Mμ A_μμ⁻¹ A_μM, W = J_M − J_μ A_μμ⁻¹ A_μM."""
    micro = np.asarray(micro, dtype=int)
    macro = np.setdiff1d(np.arange(A.shape[0]), micro)
    A_mm, A_mM = A[np.ix_(micro, micro)], A[np.ix_(micro, macro)]
    coupling = np.linalg.solve(A_mm, A_mM)  # A_μμ⁻¹ A_μM
    S = A[np.ix_(macro, macro)] - A_mM.T @ coupling
    W = J[:, macro] - J[:, micro] @ coupling
    return 0.5 * (S + S.T), W


def eta_upper_bound(A: np.ndarray, J: np.ndarray, micro) -> float:
    """σ_max(W)² / λ_min(S) ≥ η: the bound on η that needs no eigen-decomposition of W S⁻¹ Wᵀ."""
    S, W = macro_micro_terms(A, J, micro)
    return float(np.linalg.norm(W, 2) ** 2 / np.linalg.eigvalsh(S)[0])


def locked_effective_inertia_eigenvalues(A: np.ndarray, J: np.ndarray, joints) -> np.ndarray:
    """Eigenvalues (largest first) of (J_j A_jj⁻¹ J_jᵀ)⁻¹: the effective inertia of the joints `joints`
    with every other joint locked. A direction those joints cannot move in has infinite inertia."""
    joints = np.asarray(joints, dtype=int)
    J_j = J[:, joints]
    inverse = J_j @ np.linalg.solve(A[np.ix_(joints, joints)], J_j.T)
    sigma = np.linalg.eigvalsh(0.5 * (inverse + inverse.T))  # ascending
    with np.errstate(divide="ignore"):
        return np.where(sigma > 0, 1.0 / np.maximum(sigma, 1e-300), np.inf)


def moving_bodies(plant) -> list:
    """The bodies of `plant` that have mass and are not welded to the world (they enter A)."""
    welded = {body.index() for body in plant.GetBodiesWeldedTo(plant.world_body())}
    bodies = []
    for i in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        if body.index() in welded or not body.default_mass() > 0:
            continue
        bodies.append(body)
    return bodies


def scaled_spatial_inertia(M_BBo_B: SpatialInertia, *, mass_factor: float, inertia_factor: float) -> SpatialInertia:
    """The spatial inertia with the mass scaled by `mass_factor` and the central rotational inertia
    by `inertia_factor`, the centre of mass kept (physically valid for positive factors)."""
    p_BoBcm = M_BBo_B.get_com()
    I_BBcm = M_BBo_B.Shift(p_BoBcm).CalcRotationalInertia().CopyToFullMatrix3() * inertia_factor
    I = RotationalInertia(I_BBcm[0, 0], I_BBcm[1, 1], I_BBcm[2, 2], I_BBcm[0, 1], I_BBcm[0, 2], I_BBcm[1, 2])
    return SpatialInertia.MakeFromCentralInertia(M_BBo_B.get_mass() * mass_factor, p_BoBcm, I)


def theorem1_study(
    *,
    model_file: str,
    micro_joints: list[str],
    frame: str,
    directions: list[str],
    samples: int,
    seed: int,
    mass_scale_range=(0.5, 2.0),
    min_singular_value: float = MIN_SINGULAR_VALUE,
) -> dict:
    """Theorem 1 at `samples` random configurations × random mass distributions of a macro/micro model.

    A = CalcMassMatrix and J = the rows `directions` of `frame`'s spatial Jacobian (world) are
    evaluated on the controller model `make_controller_plant(RobotConfig(file=model_file))`, with
    each sample's masses set in the Context. A configuration where σ_min(J_μ) < min_singular_value
    is rejected and redrawn (counted in `rejected`); Λ_μ needs J_μ of full rank, and since
    σ_min(J) ≥ σ_min(J_μ) the combined J is then no closer to singular.

    Args:
        model_file: a URDF/SDFormat file or package:// URI of the combined robot.
        micro_joints: the micro-manipulator's joints (one-degree-of-freedom each).
        frame: the operational frame; directions: its rows, from ("wx", ..., "vz").
        samples: accepted samples; seed: of numpy's default_rng.
        mass_scale_range: (low, high) of the log-uniform mass and inertia factors.

    Returns:
        A dict of arrays, one row per sample (m operational directions, k = 1..m largest first):
        `ratios` λ_k(Λ)/λ_k(Λ_μ), `lower_bounds` 1/(1 + η λ_k(Λ_μ)), `eta`, `eta_bound`
        (σ_max(W)²/λ_min(S)), `eigenvalues` λ_k(Λ), `eigenvalues_micro` λ_k(Λ_μ),
        `eigenvalues_macro` λ_k(Λ_M) of the macro alone (micro locked), `q`, `A`, `J`,
        `mass_factors` and `inertia_factors` (per body of `bodies`), `micro_singular_value`
        σ_min(J_μ); and `micro_velocity_indices`, `bodies`, `directions`, `rejected`, `samples`,
        `seed`, `mass_scale_range`, `min_singular_value`.

    Raises:
        ValueError: an unknown joint, a joint that is not one-degree-of-freedom, a bad range.
    """
    low, high = (float(v) for v in mass_scale_range)
    if not (0 < low <= high and math.isfinite(high)):
        raise ValueError(f"mass_scale_range={mass_scale_range!r} must be 0 < low <= high")
    if samples < 1:
        raise ValueError(f"samples={samples!r} must be at least 1")
    plant = make_controller_plant(RobotConfig(file=model_file))
    frames = OperationalFrames(plant, [OperationalFrameConfig(frame=frame, directions=list(directions))])
    micro = one_dof_joint_indices(plant, micro_joints, setting="micro_joints", kind="velocity")
    n, m = plant.num_velocities(), frames.num_directions
    macro = np.setdiff1d(np.arange(n), micro)
    if len(micro) < m:
        raise ValueError(f"micro_joints={list(micro_joints)}: the micro needs at least m = {m} joints")
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ValueError(f"{model_file!r} has joints without finite position limits")

    context = plant.CreateDefaultContext()
    bodies = moving_bodies(plant)
    nominal = [body.CalcSpatialInertiaInBodyFrame(context) for body in bodies]
    rng = np.random.default_rng(seed)
    result = {
        key: []
        for key in (
            "q",
            "A",
            "J",
            "mass_factors",
            "inertia_factors",
            "ratios",
            "lower_bounds",
            "eta",
            "eta_bound",
            "eigenvalues",
            "eigenvalues_micro",
            "eigenvalues_macro",
            "micro_singular_value",
        )
    }
    rejected = 0
    while len(result["q"]) < samples:
        q = rng.uniform(lower, upper)
        plant.SetPositions(context, q)
        J = frames.jacobian(context)
        sigma_micro = float(np.linalg.svd(J[:, micro], compute_uv=False)[-1])
        if sigma_micro < min_singular_value:
            rejected += 1
            continue
        mass_factors = np.exp(rng.uniform(math.log(low), math.log(high), len(bodies)))
        inertia_factors = np.exp(rng.uniform(math.log(low), math.log(high), len(bodies)))
        for body, M, s_m, s_I in zip(bodies, nominal, mass_factors, inertia_factors):
            body.SetSpatialInertiaInBodyFrame(context, scaled_spatial_inertia(M, mass_factor=s_m, inertia_factor=s_I))
        A = plant.CalcMassMatrix(context)
        theorem = reduced_effective_inertia(A, J, micro)
        for key, value in (
            ("q", q),
            ("A", A),
            ("J", J),
            ("mass_factors", mass_factors),
            ("inertia_factors", inertia_factors),
            ("ratios", theorem.ratios),
            ("lower_bounds", theorem.lower_bounds),
            ("eta", theorem.eta),
            ("eta_bound", eta_upper_bound(A, J, micro)),
            ("eigenvalues", theorem.eigenvalues),
            ("eigenvalues_micro", theorem.eigenvalues_micro),
            ("eigenvalues_macro", locked_effective_inertia_eigenvalues(A, J, macro)),
            ("micro_singular_value", sigma_micro),
        ):
            result[key].append(value)
    arrays = {key: np.array(values, dtype=float) for key, values in result.items()}
    return arrays | {
        "micro_velocity_indices": micro,
        "bodies": np.array([body.name() for body in bodies]),
        "directions": np.array(list(directions)),
        "rejected": np.array(rejected),
        "samples": np.array(samples),
        "seed": np.array(seed),
        "mass_scale_range": np.array([low, high]),
        "min_singular_value": np.array(min_singular_value),
    }


WITHIN_BOUNDS_RTOL = 1e-11


def within_bounds(study: dict, *, rtol: float = WITHIN_BOUNDS_RTOL) -> np.ndarray:
    """Per sample and k: lower_bound (1 − rtol) ≤ ratio ≤ 1 + rtol.

    rtol is for rounding. The eigenvalues are those of Λ⁻¹ and Λ_μ⁻¹ themselves (no explicit
    inverse, which would cost about κ(Λ⁻¹)·ε, 1e-9 on a heavy gantry carrying an arm where
    κ(Λ_μ⁻¹) ≈ 1e7); measured, the ratios then keep to the bounds within 1e-13 on the built-in
    models and on that gantry (tests/test_theorem1.py), so 1e-11 leaves a factor of 100.
    """
    ratios, lower = study["ratios"], study["lower_bounds"]
    return (ratios <= 1.0 + rtol) & (ratios >= lower * (1.0 - rtol))
