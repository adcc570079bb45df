"""The MuJoCo peer of benchmarks/bench_mujoco_peer.py runs the robot our controller models.

Its MJCF is written from the controller MultibodyPlant; these tests check that MuJoCo then has
Drake's dynamics and kinematics at random states (A, g, b, J, J̇v), that one MuJoCo step is the
semi-implicit Euler step of Drake's dynamics, and that the peer's control law is the law it
states, evaluated with Drake's terms. Skipped without MuJoCo (`pip install -e .[bench]`).
"""

import importlib.util
import pathlib

import numpy as np
import pytest

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig, load_scenario
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames

mujoco = pytest.importorskip("mujoco", reason="MuJoCo is not installed (the bench extra: pip install -e .[bench])")

BENCHMARK = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "bench_mujoco_peer.py"
# Every comparison below is of double-precision evaluations of the same rigid-body model by two
# libraries (different recursions, the MJCF's numbers written with 17 significant digits): they
# agree to rounding, about 1e-14 relative to the entries (A's diagonal reaches ~4 kg·m², g ~100 N·m);
# 1e-9 leaves room for that and would still catch any wrong inertia, axis, offset or armature.
TOLERANCE = 1e-9


def _load_benchmark():
    spec = importlib.util.spec_from_file_location("bench_mujoco_peer", BENCHMARK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bench():
    return _load_benchmark()


def _random_states(plant, count, seed):
    rng = np.random.default_rng(seed)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    n = plant.num_velocities()
    return [(rng.uniform(lower, upper), rng.normal(scale=1.0, size=n)) for _ in range(count)]


def _drake_terms(plant, frames, q, v):
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    R_WE, p_WO = frames.pose(context, 0)
    return {
        "A": plant.CalcMassMatrix(context),
        "g": -plant.CalcGravityGeneralizedForces(context),  # the torque that holds the arm
        "b": plant.CalcBiasTerm(context),
        "J": frames.jacobian(context),
        "Jdot_v": frames.bias_acceleration(context),
        "R_WE": R_WE,
        "p_WO": p_WO,
    }


def _mujoco_terms(peer, q, v):
    m, d = peer.model, peer.data
    peer.reset(q, v)
    mujoco.mj_forward(m, d)
    n = m.nv
    M = np.zeros((n, n))
    mujoco.mj_fullM(m, M, d.qM)
    bias = d.qfrc_bias.copy()  # b + g at (q, v)
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    gravity = d.qfrc_bias.copy()  # g alone at v = 0
    d.qvel[:] = peer.to_mujoco(v)
    mujoco.mj_forward(m, d)
    site = peer.sites[0]
    jacp, jacr = np.zeros((3, n)), np.zeros((3, n))
    mujoco.mj_jacSite(m, d, jacp, jacr, site)
    J = np.vstack([jacr, jacp])
    mujoco.mj_jacDot(m, d, jacp, jacr, d.site_xpos[site], m.site_bodyid[site])
    Jdot = np.vstack([jacr, jacp])
    perm = peer.drake_index
    A = np.zeros((n, n))
    A[np.ix_(perm, perm)] = M
    return {
        "A": A,
        "g": peer.to_drake(gravity),
        "b": peer.to_drake(bias - gravity),
        "J": J[:, np.argsort(perm)],
        "Jdot_v": Jdot @ d.qvel,
        "R_WE": d.site_xmat[site].reshape(3, 3).copy(),
        "p_WO": d.site_xpos[site].copy(),
    }


PUMA = RobotConfig(file="package://opspace_models/puma560/puma560.urdf")
IIWA = RobotConfig(file="package://opspace_models/iiwa14/iiwa14.urdf")


@pytest.mark.parametrize("robot", [PUMA, IIWA], ids=["puma560", "iiwa14"])
def test_peer_model_has_drakes_dynamics(bench, robot):
    """A (with the rotor inertias), g, b, J, J̇v and the tool tip's pose equal Drake's at 20 random states."""
    plant = make_controller_plant(robot)
    frame_configs = [OperationalFrameConfig(frame="tool_tip")]
    frames = OperationalFrames(plant, frame_configs)
    peer = bench.PeerModel(plant, frames=frame_configs, time_step=1e-3)
    for q, v in _random_states(plant, 20, seed=1):
        drake, mj = _drake_terms(plant, frames, q, v), _mujoco_terms(peer, q, v)
        for name in drake:
            scale = max(1.0, float(np.max(np.abs(drake[name]))))
            np.testing.assert_allclose(mj[name], drake[name], rtol=0, atol=TOLERANCE * scale, err_msg=name)


def test_peer_step_is_drakes_semi_implicit_euler_step(bench):
    """One MuJoCo step under a torque τ: v⁺ = v + h A⁻¹(τ − b − g), q⁺ = q + h v⁺, with Drake's A, b, g."""
    plant = make_controller_plant(PUMA)
    frame_configs = [OperationalFrameConfig(frame="tool_tip")]
    frames = OperationalFrames(plant, frame_configs)
    h = 1e-3
    peer = bench.PeerModel(plant, frames=frame_configs, time_step=h)
    rng = np.random.default_rng(2)
    for q, v in _random_states(plant, 5, seed=3):
        # Within the joint limits (no limit constraint acts) and within the effort limits.
        q = np.clip(q, plant.GetPositionLowerLimits() + 0.2, plant.GetPositionUpperLimits() - 0.2)
        tau = rng.uniform(-0.5, 0.5) * peer.to_drake(peer.effort_limit)
        drake = _drake_terms(plant, frames, q, v)
        v_next = v + h * np.linalg.solve(drake["A"], tau - drake["b"] - drake["g"])
        q_next = q + h * v_next
        peer.reset(q, v)
        peer.data.ctrl[:] = peer.to_mujoco(tau)[peer.dof_of_actuator]
        mujoco.mj_step(peer.model, peer.data)
        # Velocities ~1 rad/s, accelerations up to ~1e3 rad/s²: h·a ~1; rounding of one solve.
        np.testing.assert_allclose(peer.to_drake(peer.data.qvel), v_next, rtol=0, atol=TOLERANCE)
        np.testing.assert_allclose(peer.to_drake(peer.data.qpos), q_next, rtol=0, atol=TOLERANCE)


@pytest.mark.parametrize("lean", [False, True], ids=["robosuite", "lean"])
def test_peer_controller_applies_its_law_with_drakes_terms(bench, lean):
    """The peer's first ticks of puma_free_motion: Γ = Jᵀ Λ (F* − J̇v) + b + g − N_T k_vn A v, each
    term from Drake (Λ = (J A⁻¹ Jᵀ)⁻¹ by a solve, not the peer's pinv), at the state MuJoCo reached."""
    scenario = load_scenario("puma_free_motion")
    plant = make_controller_plant(scenario.robots)
    peer, controller, table, q0 = bench.make_peer(scenario, plant, lean=lean)
    frames = OperationalFrames(plant, scenario.operational_frames)
    task = scenario.servo.tasks[0]
    kp, kv, k_vn = task.kp[0], task.kv[0], scenario.servo.null_space_damping
    m, d = peer.model, peer.data
    peer.reset(q0)
    controller.reset()
    # Ticks 0 to 299 (0.3 s into the first move, the tip already at speed); checked every 50.
    for tick in range(300):
        mujoco.mj_step1(m, d)
        Gamma = peer.to_drake(controller.control(table[tick]))
        if tick % 50 == 0:
            q, v = peer.to_drake(d.qpos), peer.to_drake(d.qvel)
            t = _drake_terms(plant, frames, q, v)
            desired = table[tick]
            R_WD, p_WD = desired[0:9].reshape(3, 3), desired[9:12]
            from pydrake.math import RotationMatrix

            error_rotation = RotationMatrix(R_WD @ t["R_WE"].T).ToAngleAxis()
            error = np.concatenate([error_rotation.axis() * error_rotation.angle(), p_WD - t["p_WO"]])
            J, A = t["J"], t["A"]
            F_star = desired[18:24] + kp * error + kv * (desired[12:18] - J @ v)
            Lambda = np.linalg.inv(J @ np.linalg.solve(A, J.T))
            Jbar = np.linalg.solve(A, J.T) @ Lambda
            N_T = np.eye(len(v)) - J.T @ Jbar.T
            expected = J.T @ (Lambda @ (F_star - t["Jdot_v"])) + t["b"] + t["g"] - k_vn * N_T @ A @ v
            expected = np.clip(expected, -peer.to_drake(peer.effort_limit), peer.to_drake(peer.effort_limit))
            # Γ reaches ~100 N·m; Λ's inverse amplifies rounding by its condition number (< 1e4
            # along this path), so 1e-9 N·m relative to the torques' size.
            np.testing.assert_allclose(Gamma, expected, rtol=0, atol=TOLERANCE * np.max(np.abs(expected)))
        d.ctrl[:] = peer.to_mujoco(Gamma)[peer.dof_of_actuator]
        mujoco.mj_step2(m, d)
    # It tracks: at 0.3 s the tool tip is within 1 mm of its reference (ours is within 0.17 mm
    # over the whole run; an unmatched model or a wrong sign would be centimetres off).
    mujoco.mj_step1(m, d)
    assert np.linalg.norm(d.site_xpos[peer.sites[0]] - table[300, 9:12]) < 1e-3
