"""The `opspace tree MODEL_FILE` report: a model's tree topology and its closed-form kinematics counts.

`tree_report_text` loads any URDF or SDFormat file the way the controller does
(`diagrams.robot.make_controller_plant`: a base that is not joined to the world is welded to it),
decomposes it into one sub-model per end effector (`systems.topology.TreeTopology`, with the mimic
joints the file states as couplings), derives each sub-model's and the whole tree's symbolic pose
and Jacobian from the plant (`systems.symbolic_kinematics`) and returns the printed topology and
operation-count table.
"""

from __future__ import annotations

from pydrake.multibody.plant import MultibodyPlant

from opspace.diagrams.robot import make_controller_plant, make_parser, resolve_model_file, stated_mimic_joints
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.expression_graph import DEFAULT_TOLERANCE
from opspace.systems.symbolic_kinematics import TreeKinematicsAnalysis, analyze_tree_kinematics
from opspace.systems.topology import TreeTopology


def load_tree_plant(model_file: str, package_paths: dict[str, str] | None = None):
    """The controller plant of `model_file`; ValueError (naming the file) when it cannot be built."""
    config = RobotConfig(name="robot", file=model_file, package_paths=dict(package_paths or {}))
    try:
        return make_controller_plant(config)
    except RuntimeError as error:
        lines = [line for line in str(error).strip().splitlines() if line.strip()]
        first = lines[0] if lines else type(error).__name__
        if "loop" in first:
            raise ValueError(f"model_file={model_file!r} forms a closed kinematic loop: {first}") from None
        raise ValueError(f"model_file={model_file!r} could not be loaded: {first}") from None


def analyze_model(
    model_file: str,
    package_paths: dict[str, str] | None = None,
    end_effectors: list[str] | None = None,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
) -> TreeKinematicsAnalysis:
    """Topology and symbolic kinematics of a model file (see `tree_report_text`)."""
    plant = load_tree_plant(model_file, package_paths)
    topology = TreeTopology.FromPlant(plant, end_effectors, mimic_joints=model_mimic_joints(model_file, package_paths))
    return analyze_tree_kinematics(topology, tolerance=tolerance)


def model_mimic_joints(model_file: str, package_paths: dict[str, str] | None = None):
    """The mimic joints `model_file` states (see `diagrams.robot.stated_mimic_joints`)."""
    parser = make_parser(MultibodyPlant(time_step=0.0), package_paths=package_paths)
    return stated_mimic_joints(resolve_model_file(parser, model_file, "model_file"), "model_file")


def tree_report_text(
    model_file: str,
    package_paths: dict[str, str] | None = None,
    end_effectors: list[str] | None = None,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
) -> str:
    """The topology report and the per-sub-model operation-count table of a model file.

    Args:
        model_file: a URDF or SDFormat file: a path or a `package://` URI (`opspace_models` is
            always known).
        package_paths: extra packages, name -> folder (as `robot.package_paths` of a scenario).
        end_effectors: effector frame names; None: the model's leaf bodies (see
            `systems.topology`).
        tolerance: the noise-cleaning snap threshold (see `systems.symbolic_kinematics`). A file
            that rounds its angles (rpy="3.1416" for π) holds real 1e-5 deviations, which the
            default keeps; a larger tolerance snaps them too and moves the kinematics by as much.

    Raises:
        ValueError: naming the bad value (a missing file, an unknown frame, a closed loop, a
            model with no moving joints, ...).
    """
    analysis = analyze_model(model_file, package_paths, end_effectors, tolerance=tolerance)
    tree = analysis.tree
    parameters = tree.parameter_cleaning
    constants = [k.expression_cleaning for k in [*analysis.submodels.values(), tree]]
    snapped = sum(c.snapped_constants for c in constants)
    largest = max(c.max_deviation for c in constants)
    lines = [
        f"Model file: {model_file}",
        analysis.topology.describe(),
        "",
        analysis.table(),
        "",
        f"Noise cleaning (tolerance {parameters.tolerance:g}): {parameters.snapped_constants} fixed-frame pose entries "
        f"snapped (largest change {parameters.max_deviation:.2g}); {snapped} expression constants snapped "
        f"(largest change {largest:.2g}).",
    ]
    return "\n".join(lines) + "\n"
