"""Robot descriptions none of us wrote, used unedited: a Kinova Gen3 and a UR5 from their vendors.

tests/data/third_party holds the URDF files byte for byte as published (see each PROVENANCE.md);
their binary meshes are not vendored, so the tests lay placeholder meshes of the same formats at
the referenced paths (STL and COLLADA), or none at all.
"""

import hashlib
import importlib.util
import pathlib

import numpy as np
import pytest

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import RobotConfig, load_scenario

THIRD_PARTY = pathlib.Path(__file__).parent / "data" / "third_party"
ROBOTS = {
    # name: (package, URDF inside the package, operational frame, a non-singular initial q)
    "gen3": (
        "kortex_description",
        "arms/gen3/7dof/urdf/GEN3_URDF_V12.urdf",
        "Bracelet_Link",
        [0.0, 0.4, 0.0, 1.8, 0.0, 0.9, 0.0],
    ),
    "ur5": ("ur_description", "urdf/ur5_robot.urdf", "ee_link", [0.0, -1.2, 1.6, -1.9, -1.57, 0.0]),
}


def _placeholder_module():
    spec = importlib.util.spec_from_file_location("make_placeholder_meshes", THIRD_PARTY / "make_placeholder_meshes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def install(tmp_path, name, *, meshes: bool) -> tuple[pathlib.Path, pathlib.Path]:
    """A copy of the vendor's package as a user would have it; returns (package root, URDF)."""
    package, relative, *_ = ROBOTS[name]
    source_root = THIRD_PARTY / package
    if meshes:
        root = _placeholder_module().write_placeholder_meshes(source_root, source_root / relative, tmp_path)
    else:
        import shutil

        root = tmp_path / package
        shutil.copytree(source_root, root)
    urdf = root / relative
    assert hashlib.sha256(urdf.read_bytes()).digest() == hashlib.sha256((source_root / relative).read_bytes()).digest()
    return root, urdf


def scenario_file(tmp_path, name, root, urdf) -> pathlib.Path:
    package, _, frame, q0 = ROBOTS[name]
    path = tmp_path / f"{name}.yaml"
    path.write_text(
        f"""
description: {name} holding and moving its flange
duration: 1.0
robots:
- file: {urdf}
  package_paths: {{{package}: {root}}}
  initial_positions: {q0}
operational_frames:
- frame: {frame}
  offset: [0.0, 0.0, 0.05]
servo:
  tasks:
  - kp: [100.0]
    kv: [20.0]
trajectories:
- key_poses:
  - {{time: 0.8, xyz: __TARGET__, rpy: null}}
"""
    )
    return path


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_controller_model_loads_unedited_without_meshes(tmp_path, name):
    root, urdf = install(tmp_path, name, meshes=False)
    package = ROBOTS[name][0]
    plant = make_controller_plant(RobotConfig(file=str(urdf), package_paths={package: str(root)}))
    nq = len(ROBOTS[name][3])
    assert plant.num_positions() == nq and plant.num_actuators() == nq  # actuators added where missing
    # Effort limits come from the file's <limit effort>.
    assert np.all(np.isfinite(plant.GetEffortUpperLimits())) and np.all(plant.GetEffortUpperLimits() > 0)


@pytest.mark.parametrize("name", sorted(ROBOTS))
@pytest.mark.parametrize("meshes", [True, False])
@pytest.mark.slow
def test_user_robot_runs_a_scenario_unedited(tmp_path, name, meshes):
    """Loads the vendor's URDF with SceneGraph (STL collision meshes converted, or missing meshes
    dropped), welds its base, actuates it, and tracks a 5 cm move of a point on its last link."""
    root, urdf = install(tmp_path, name, meshes=meshes)
    path = scenario_file(tmp_path, name, root, urdf)
    package, _, frame, q0 = ROBOTS[name]
    plant = make_controller_plant(RobotConfig(file=str(urdf), package_paths={package: str(root)}, initial_positions=q0))
    X = plant.GetFrameByName(frame).CalcPoseInWorld(plant.CreateDefaultContext())
    target = X.translation() + X.rotation().matrix() @ [0, 0, 0.05] + [0.03, -0.02, 0.03]
    path.write_text(path.read_text().replace("__TARGET__", str([float(x) for x in target])))
    result = run_scenario(load_scenario(str(path)))
    metrics = result.metrics
    # 5 cm in 0.8 s with k_p = 100: a few millimetres of lag at most, settled by the end.
    assert metrics["position_error_max"] < 5e-3
    final_error = np.linalg.norm(result.log["p_desired"][-1] - result.log["p_measured"][-1])
    assert final_error < 1e-3
    assert metrics["torque_ratio_max"] < 1.0
    assert np.all(np.isfinite(result.log["tau"]))
