"""Theorem 2, the augmented object, against an independent model of the closed chain.

Khatib (1988), "MULTI-EFFECTOR ROBOT SYSTEM": N effectors rigidly hold an object; at its
operational point O the kinetic energy matrix of the augmented object is
Λ⊕ = Λ_L + Σ Λ_i (Theorem 2), and the gravity term p⊕ of eq. (14) is additive too. The controller
(`diagrams/builder.py`, `systems/servo.py`) forms Λ⊕ and p⊕ as the sums of the diagonal blocks of
the estimator's stacked model, O through every grasp, with the object a payload welded to the
first effector (`make_controller_plant(..., held_object=...)`). Checked here, at random
configurations that close every grasp (an object pose near the nominal one, then every arm's
configuration by InverseKinematics for its grasp pose, polished by Newton steps to rounding):

(a) the load is additive: Λ_L + Σ Λ_i (arms alone) = Σ Λ_i (payload on arm 1), with Λ_L the
    object's spatial inertia about O in world (Drake's SpatialInertia of the body, shifted to O
    and re-expressed in world), restricted to the object's directions; likewise p.
(b) the closed chain, built independently: a MultibodyPlant with every robot and the object as a
    free body, no constraint in the plant; M its mass matrix (n + 6), C the grasp constraints
    C v = 0 (per grasp, the spatial velocity of the object's frame O minus that of the point O
    carried by the effector frame, in world) and J_O the object's spatial velocity at O. A wrench
    F at O with every actuator passive accelerates the chain by v̇ = P J_Oᵀ F with
        P = M⁻¹ − M⁻¹ Cᵀ (C M⁻¹ Cᵀ)⁺ C M⁻¹,
    so Λ_cc = (J_O P J_Oᵀ)⁻¹ over the object's directions must equal Λ⊕, and the force at O that
    holds the chain still under gravity, p_cc = Λ_cc J_O P g (g = −τ_g of the whole chain), must
    equal p⊕.

Rank of C. The PUMAs' 6N = 12 rows are independent. The planar arms cannot leave their plane, so
for every grasp the three out-of-plane rows (wx, wy, vz) of C are the same rows, the object's
own out-of-plane velocity: C has rank 3N + 3 = 12, not 6N = 18. C M⁻¹ Cᵀ is then singular and
its pseudo-inverse gives the right P (the M-orthogonal projection on the motions that C allows,
which a rank-deficient but consistent C still defines). The test checks the rank of C M⁻¹ Cᵀ
(n + 6 − m: the closed chain has exactly the object's m degrees of freedom), the gap between
its kept and dropped eigenvalues, and compares with a full-rank choice of rows (every grasp's
rows in the object's directions, the other rows of the first grasp only).
"""

import dataclasses
import functools

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.solvers import Solve

from opspace.diagrams.builder import object_frames
from opspace.diagrams.robot import add_object, add_robot, grasp_frame, make_controller_plant, robot_instance
from opspace.diagrams.scenario import load_scenario
from opspace.systems.estimator import DynamicParameterEstimator
from opspace.systems.operational_space import direction_indices

SCENARIOS = ["dual_puma_object", "triple_planar_object"]
NUM_SAMPLES = 6  # random closed configurations per scenario, plus the initial one
# Object poses: O moved by up to this much in each translational direction it has (m) and turned
# by up to this angle about a random axis in its rotational directions (rad).
TRANSLATION_RANGE = {"dual_puma_object": 0.08, "triple_planar_object": 0.10}
ROTATION_RANGE = {"dual_puma_object": 0.3, "triple_planar_object": 0.4}
STANDARD_GRAVITY = (0.0, 0.0, -9.81)
# Tilted so that gravity loads the planar arms' joints as well (p⊕ ≠ 0 for the planar system).
TILTED_GRAVITY = (2.5, -1.5, -9.3)

# Λ⊕ and Λ_cc come from different plants through different inverses of matrices with condition
# numbers up to ~1e4 (rotor inertias against a 0.1 kg tool): rounding leaves ~1e-12 relative; the
# asserted 1e-9 is that with margin. The load Λ_L itself is 1e-2 to 1 of ‖Λ⊕‖ (asserted too), so a
# missing or misplaced load fails by many orders of magnitude.
RTOL = 1e-9
CLOSURE_TOLERANCE = 1e-12  # m and rad: grasp poses after the Newton polish


def _relative_difference(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


@dataclasses.dataclass
class ClosedChain:
    """The robots and the object as a free body, no constraint: the independent reference."""

    plant: MultibodyPlant
    context: object
    robots: list
    body: object
    effector_frames: list
    X_BO: RigidTransform
    X_FO: list


@dataclasses.dataclass
class System:
    scenario: object
    rows: np.ndarray  # the object's directions, indices into [ω; v]
    arms: MultibodyPlant  # the controller model without the object
    payload: MultibodyPlant  # the controller model, the object welded to the first effector
    arms_estimator: DynamicParameterEstimator
    payload_estimator: DynamicParameterEstimator
    chain: ClosedChain


def _set_gravity(plant, gravity):
    plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity, dtype=float))


def _closed_chain(scenario, gravity) -> ClosedChain:
    plant = MultibodyPlant(time_step=0.0)
    robots = [add_robot(plant, config, with_geometry=False) for config in scenario.robots]
    body = add_object(plant, scenario.object, with_geometry=False)
    plant.Finalize()  # the object is a free body: six more velocities
    _set_gravity(plant, gravity)
    frames = [grasp_frame(plant, scenario.robots, grasp) for grasp in scenario.object.grasps]
    return ClosedChain(
        plant=plant,
        context=plant.CreateDefaultContext(),
        robots=robots,
        body=body,
        effector_frames=frames,
        X_BO=scenario.object.X_BO.GetDeterministicValue(),
        X_FO=[grasp.X_FO.GetDeterministicValue() for grasp in scenario.object.grasps],
    )


@functools.cache
def _system(name: str, gravity: tuple) -> System:
    scenario = load_scenario(name)
    arms = make_controller_plant(scenario.robots)
    payload = make_controller_plant(scenario.robots, held_object=scenario.object)
    for plant in (arms, payload):
        _set_gravity(plant, gravity)
    frames = object_frames(scenario)
    return System(
        scenario=scenario,
        rows=direction_indices(scenario.object.directions),
        arms=arms,
        payload=payload,
        arms_estimator=DynamicParameterEstimator(plant=arms, frames=frames, config=scenario.estimator),
        payload_estimator=DynamicParameterEstimator(plant=payload, frames=frames, config=scenario.estimator),
        chain=_closed_chain(scenario, gravity),
    )


def _effector_poses(system: System, context):
    """X_WO of the operational point through every grasp, in the arms-alone controller model."""
    poses = []
    for grasp in system.scenario.object.grasps:
        X_WF = grasp_frame(system.arms, system.scenario.robots, grasp).CalcPoseInWorld(context)
        poses.append(X_WF @ grasp.X_FO.GetDeterministicValue())
    return poses


def _pose_error(X_target: RigidTransform, X: RigidTransform) -> np.ndarray:
    """[rotation vector of R_target Rᵀ; p_target − p], world."""
    angle_axis = (X_target.rotation() @ X.rotation().inverse()).ToAngleAxis()
    return np.concatenate([angle_axis.angle() * angle_axis.axis(), X_target.translation() - X.translation()])


def _grasp_configuration(system: System, X_WO: RigidTransform) -> np.ndarray | None:
    """q of every arm (arms-alone model) with each effector at its grasp pose for the object at X_WO.

    Drake's InverseKinematics from the initial configuration, then Newton steps on the grasp pose
    errors in the object's directions (the others vanish identically) until they are rounding.
    None when it does not converge or leaves a joint limit.
    """
    plant, scenario = system.arms, system.scenario
    world = plant.world_frame()
    frames = [grasp_frame(plant, scenario.robots, grasp) for grasp in scenario.object.grasps]
    targets = [X_WO @ grasp.X_FO.GetDeterministicValue().inverse() for grasp in scenario.object.grasps]
    ik = InverseKinematics(plant)
    for frame, X_WF in zip(frames, targets):
        ik.AddPositionConstraint(frame, np.zeros(3), world, X_WF.translation(), X_WF.translation())
        ik.AddOrientationConstraint(frame, RotationMatrix(), world, X_WF.rotation(), 1e-3)
    q0 = plant.GetPositions(plant.CreateDefaultContext())
    ik.prog().SetInitialGuess(ik.q(), q0)
    result = Solve(ik.prog())
    if not result.is_success():
        return None
    q = result.GetSolution(ik.q())
    context = plant.CreateDefaultContext()
    rows = system.rows
    for _ in range(20):
        plant.SetPositions(context, q)
        errors = [_pose_error(X_WF, frame.CalcPoseInWorld(context)) for frame, X_WF in zip(frames, targets)]
        if max(np.abs(e).max() for e in errors) < CLOSURE_TOLERANCE:
            break
        J = np.vstack(
            [
                plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
                for frame in frames
            ]
        )[np.concatenate([6 * i + rows for i in range(len(frames))])]
        q = q + np.linalg.solve(J, np.concatenate([e[rows] for e in errors]))
    else:
        return None
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    if np.any(q < lower) or np.any(q > upper):
        return None
    return q


@functools.cache
def _samples(name: str) -> list[tuple[np.ndarray, RigidTransform]]:
    """(q of the arms-alone model, X_WO): the initial object pose and NUM_SAMPLES random ones."""
    system = _system(name, STANDARD_GRAVITY)
    plant = system.arms
    context = plant.CreateDefaultContext()
    # The initial pose of O (through the first grasp, as the builder places the object); the
    # scenario's initial positions close the other grasps only to their printed digits, so the
    # arms' configuration is solved for it like every other sample.
    X_WO_initial = _effector_poses(system, context)[0]
    samples = [(_grasp_configuration(system, X_WO_initial), X_WO_initial)]
    rng = np.random.default_rng(20240611)
    rotational = system.rows[system.rows < 3]
    translational = system.rows[system.rows >= 3] - 3
    for _attempt in range(10 * NUM_SAMPLES):
        if len(samples) == NUM_SAMPLES + 1:
            break
        axis = np.zeros(3)
        axis[rotational] = rng.normal(size=len(rotational))
        angle = rng.uniform(-1.0, 1.0) * ROTATION_RANGE[name]
        offset = np.zeros(3)
        offset[translational] = rng.uniform(-1.0, 1.0, size=len(translational)) * TRANSLATION_RANGE[name]
        R = RotationMatrix(AngleAxis(angle, axis / np.linalg.norm(axis))) @ X_WO_initial.rotation()
        X_WO = RigidTransform(R, X_WO_initial.translation() + offset)
        q = _grasp_configuration(system, X_WO)
        if q is not None:
            samples.append((q, X_WO))
    if samples[0][0] is None or len(samples) < NUM_SAMPLES + 1:
        raise RuntimeError(f"{name}: InverseKinematics closed the grasps at only {len(samples)} object poses")
    return samples


def _model(estimator: DynamicParameterEstimator, q: np.ndarray):
    """The estimator's operational model at (q, v = 0), through its own update."""
    plant = estimator.plant
    context = estimator.CreateDefaultContext()
    estimator.get_estimated_state_input_port().FixValue(context, np.concatenate([q, np.zeros(plant.num_velocities())]))
    estimator.ExecuteInitializationEvents(context)
    model = estimator.get_operational_model_output_port().Eval(context)
    assert not model.bounded, "a sample is near a singularity: the bounded inverse would change Λ"
    return model


def _sum_of_blocks(model, m: int, num_grasps: int):
    """Σ_i of the diagonal blocks of the stacked Λ and of p: Λ⊕ and p⊕ as the servo forms them."""
    Lambda_plus = sum(model.Lambda[m * i : m * (i + 1), m * i : m * (i + 1)] for i in range(num_grasps))
    p_plus = sum(model.p[m * i : m * (i + 1)] for i in range(num_grasps))
    # The servo's sum stands for the whole stacked model only if the blocks do not couple.
    off_diagonal = model.Lambda.copy()
    for i in range(num_grasps):
        off_diagonal[m * i : m * (i + 1), m * i : m * (i + 1)] = 0.0
    np.testing.assert_allclose(off_diagonal, 0.0, atol=1e-12 * np.abs(model.Lambda).max())
    return Lambda_plus, p_plus


def _payload_q(system: System, q_arms: np.ndarray) -> np.ndarray:
    """The arms' positions in the payload model's order (matched by robot)."""
    source, target = system.arms, system.payload
    source_context, target_context = source.CreateDefaultContext(), target.CreateDefaultContext()
    source.SetPositions(source_context, q_arms)
    for config in system.scenario.robots:
        values = source.GetPositions(source_context, robot_instance(source, config))
        target.SetPositions(target_context, robot_instance(target, config), values)
    return target.GetPositions(target_context)


def _object_load(system: System, X_WO: RigidTransform, gravity) -> tuple[np.ndarray, np.ndarray]:
    """Λ_L (the object's spatial inertia about O in world, [ω; v]) and p_L (the wrench at O that
    holds its weight), restricted to the object's directions."""
    chain = system.chain
    M_BBo_B = chain.body.default_spatial_inertia()
    X_WB = X_WO @ chain.X_BO.inverse()
    M_BO_W = M_BBo_B.Shift(chain.X_BO.translation()).ReExpress(X_WB.rotation())
    Lambda_L = M_BO_W.CopyToFullMatrix6()[np.ix_(system.rows, system.rows)]
    mass = M_BBo_B.get_mass()
    p_OBcm_W = X_WB @ M_BBo_B.get_com() - X_WO.translation()
    weight = mass * np.asarray(gravity, dtype=float)
    p_L = np.concatenate([np.cross(p_OBcm_W, -weight), -weight])[system.rows]
    return Lambda_L, p_L


@dataclasses.dataclass
class ClosedChainResult:
    Lambda: np.ndarray
    p: np.ndarray
    rank: int
    eigenvalue_gap: tuple[float, float]  # (largest dropped, smallest kept) / largest
    Lambda_independent_rows: np.ndarray


def _closed_chain_model(system: System, q_arms: np.ndarray, X_WO: RigidTransform) -> ClosedChainResult:
    chain = system.chain
    plant, context = chain.plant, chain.context
    arms_context = system.arms.CreateDefaultContext()
    system.arms.SetPositions(arms_context, q_arms)
    for instance, config in zip(chain.robots, system.scenario.robots):
        q_robot = system.arms.GetPositions(arms_context, robot_instance(system.arms, config))
        plant.SetPositions(context, instance, q_robot)
    plant.SetFreeBodyPose(context, chain.body, X_WO @ chain.X_BO.inverse())
    world = plant.world_frame()

    def J_spatial(frame, p_FO):
        return plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame, p_FO, world, world)

    J_O_full = J_spatial(chain.body.body_frame(), chain.X_BO.translation())
    blocks = []
    for frame, X_FO in zip(chain.effector_frames, chain.X_FO):
        # The grasp closes: O carried by the effector is the object's O (to rounding).
        X_WO_effector = frame.CalcPoseInWorld(context) @ X_FO
        assert np.abs(_pose_error(X_WO, X_WO_effector)).max() < 1e-10
        blocks.append(J_O_full - J_spatial(frame, X_FO.translation()))
    C = np.vstack(blocks)
    M = plant.CalcMassMatrix(context)
    M_inv = np.linalg.inv(M)
    g = -plant.CalcGravityGeneralizedForces(context)  # the paper's g

    def constrained_inverse_inertia(C_rows, pseudo_inverse: bool):
        G = C_rows @ M_inv @ C_rows.T
        if pseudo_inverse:
            sigma, U = np.linalg.eigh(0.5 * (G + G.T))
            keep = sigma > 1e-9 * sigma[-1]
            G_inv = (U[:, keep] / sigma[keep]) @ U[:, keep].T
            dropped = sigma[~keep].max() / sigma[-1] if (~keep).any() else 0.0
            gap = (float(dropped), float(sigma[keep].min() / sigma[-1]))
            rank = int(keep.sum())
        else:
            G_inv, gap, rank = np.linalg.inv(G), None, C_rows.shape[0]
        P = M_inv - M_inv @ C_rows.T @ G_inv @ C_rows @ M_inv
        return P, rank, gap

    rows = system.rows
    J_O = J_O_full[rows]
    P, rank, gap = constrained_inverse_inertia(C, pseudo_inverse=True)
    Lambda_cc = np.linalg.inv(J_O @ P @ J_O.T)
    p_cc = Lambda_cc @ J_O @ P @ g
    # Independent rows: every grasp's rows in the object's directions, the others once.
    others = np.setdiff1d(np.arange(6), rows)
    selected = np.concatenate([6 * i + rows for i in range(len(blocks))] + [others])
    P_selected, _, _ = constrained_inverse_inertia(C[np.sort(selected)], pseudo_inverse=False)
    Lambda_selected = np.linalg.inv(J_O @ P_selected @ J_O.T)
    return ClosedChainResult(
        Lambda=0.5 * (Lambda_cc + Lambda_cc.T),
        p=p_cc,
        rank=rank,
        eigenvalue_gap=gap,
        Lambda_independent_rows=0.5 * (Lambda_selected + Lambda_selected.T),
    )


@pytest.mark.parametrize("name", SCENARIOS)
def test_samples_close_every_grasp(name):
    """The reference configurations are what the test claims: every grasp closed, inside limits."""
    system = _system(name, STANDARD_GRAVITY)
    assert len(_samples(name)) == NUM_SAMPLES + 1
    context = system.arms.CreateDefaultContext()
    for q, X_WO in _samples(name):
        system.arms.SetPositions(context, q)
        for X in _effector_poses(system, context):
            assert np.abs(_pose_error(X_WO, X)).max() < 1e-10


@pytest.mark.parametrize("name", SCENARIOS)
def test_object_load_is_additive(name):
    """Theorem 2's load term: Λ_L + Σ Λ_i(arms alone) = Σ Λ_i(payload on the first effector)."""
    system = _system(name, STANDARD_GRAVITY)
    m, num_grasps = len(system.rows), len(system.scenario.object.grasps)
    for q, X_WO in _samples(name):
        Lambda_arms, p_arms = _sum_of_blocks(_model(system.arms_estimator, q), m, num_grasps)
        Lambda_plus, p_plus = _sum_of_blocks(_model(system.payload_estimator, _payload_q(system, q)), m, num_grasps)
        Lambda_L, p_L = _object_load(system, X_WO, STANDARD_GRAVITY)
        # The load is not negligible: leaving it out would fail by far more than the tolerance.
        assert np.linalg.norm(Lambda_L) / np.linalg.norm(Lambda_plus) > 1e-3
        assert _relative_difference(Lambda_L + Lambda_arms, Lambda_plus) < RTOL
        np.testing.assert_allclose(p_L + p_arms, p_plus, rtol=0, atol=RTOL * max(1.0, np.abs(p_plus).max()))


@pytest.mark.parametrize("name", SCENARIOS)
def test_augmented_object_inertia_equals_the_closed_chain(name):
    """Theorem 2: Λ⊕ = Σ Λ_i (the estimator's blocks) equals the inertia felt at O of the closed chain."""
    system = _system(name, STANDARD_GRAVITY)
    m, num_grasps = len(system.rows), len(system.scenario.object.grasps)
    n = system.arms.num_velocities()
    for q, X_WO in _samples(name):
        Lambda_plus, _ = _sum_of_blocks(_model(system.payload_estimator, _payload_q(system, q)), m, num_grasps)
        reference = _closed_chain_model(system, q, X_WO)
        # The closed chain has the object's m degrees of freedom: rank C = n + 6 − m, with a gap
        # of many orders of magnitude between the kept and the dropped eigenvalues of C M⁻¹ Cᵀ.
        assert reference.rank == n + 6 - m
        largest_dropped, smallest_kept = reference.eigenvalue_gap
        assert largest_dropped < 1e-13 and smallest_kept > 1e-7
        assert _relative_difference(reference.Lambda_independent_rows, reference.Lambda) < RTOL
        assert _relative_difference(Lambda_plus, reference.Lambda) < RTOL
        # The same closed chain without the object's inertia differs from Λ⊕ by Λ_L: far above RTOL.
        Lambda_L, _ = _object_load(system, X_WO, STANDARD_GRAVITY)
        assert _relative_difference(Lambda_plus - Lambda_L, reference.Lambda) > 1e3 * RTOL


@pytest.mark.parametrize("gravity", [STANDARD_GRAVITY, TILTED_GRAVITY], ids=["standard", "tilted"])
@pytest.mark.parametrize("name", SCENARIOS)
def test_augmented_object_gravity_equals_the_closed_chain(name, gravity):
    """Eq. (14): p⊕ = Σ p_i is the force at O that holds the whole closed chain still.

    Under standard gravity the planar system's p⊕ is zero (every joint axis is vertical, the
    bearings carry the weight), so the tilted case puts gravity into its plane as well.
    """
    system = _system(name, gravity)
    m, num_grasps = len(system.rows), len(system.scenario.object.grasps)
    scale = 9.81 * (system.chain.plant.CalcTotalMass(system.chain.context))  # N: the chain's weight
    for q, X_WO in _samples(name):
        _, p_plus = _sum_of_blocks(_model(system.payload_estimator, _payload_q(system, q)), m, num_grasps)
        reference = _closed_chain_model(system, q, X_WO)
        np.testing.assert_allclose(p_plus, reference.p, rtol=0, atol=RTOL * scale)
        if gravity == TILTED_GRAVITY or name == "dual_puma_object":
            assert np.abs(reference.p).max() > 1.0  # N or N·m: a real load, not a trivial zero
