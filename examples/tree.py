"""A tree-structured robot (Megahed): its topology, per-arm sub-models and operation counts.

The torso with two iiwa arms shares its waist and torso joints between both hands. The topology
is read from the MultibodyPlant; each hand's sub-model is the chain of joints that moves it, and
the symbolic forward kinematics and Jacobians of each sub-model, derived with Drake's symbolic
scalar type, are counted in arithmetic operations, raw and after common-subexpression elimination.

    python examples/tree.py
"""

from opspace.diagrams.tree import analyze_model

MODEL = "package://opspace_models/tree/torso_bimanual.urdf"


def main():
    analysis = analyze_model(MODEL, end_effectors=["left_tool_tip", "right_tool_tip"])
    topology = analysis.topology
    print(topology.describe())
    print()
    print("joints both hands share:", ", ".join(topology.shared_joints("left_tool_tip", "right_tool_tip")))
    print()
    print(analysis.table())
    return analysis


if __name__ == "__main__":
    main()
