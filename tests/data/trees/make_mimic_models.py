"""Writes the test-only vendor-style models with mimic joints (run from anywhere; they are committed).

Written after the code under test, for tests/test_mimic_joints.py, the way vendors' descriptions
are: no `<transmission>`, gripper fingers as `<mimic>` joints, prismatic and revolute fingers,
full-precision rpy (what xacro expands ${pi/2} to), a `world` link with a fixed joint in some.

- `arm7_gripper.urdf`: a 7-DoF arm (Franka Panda's joint frames) with a parallel gripper, two
  prismatic fingers, the second mimicking the first; a `world` link welds it.
- `dual_arm_grippers.urdf`: a body with two 7-DoF arms (YuMi-like), each with a parallel gripper
  (the `_m` finger mimics the other); a `world` link welds it.
- `humanoid_grippers.urdf`: a floating pelvis (no `world` link), two 6-DoF legs, a 2-DoF waist, a
  2-DoF neck with a camera welded to the head, two 7-DoF arms; the left hand has two revolute
  fingers with distal phalanges (finger_b mimics finger_a with ratio -1, each distal mimics its
  proximal, so finger_b_distal's leader mimics in turn), the right hand two prismatic fingers.
Masses are placeholders; only the kinematics matter to the tests.
"""

import math
import pathlib

HERE = pathlib.Path(__file__).parent
HALF_PI = repr(math.pi / 2)
MINUS_HALF_PI = repr(-math.pi / 2)


def link(name, mass=1.0):
    if mass == 0.0:
        return f'  <link name="{name}"/>'
    inertia = 0.01 * mass
    return (
        f'  <link name="{name}">\n    <inertial>\n      <origin xyz="0 0 0.02"/>\n      <mass value="{mass:g}"/>\n'
        f'      <inertia ixx="{inertia:g}" iyy="{inertia:g}" izz="{inertia:g}" ixy="0" ixz="0" iyz="0"/>\n'
        "    </inertial>\n  </link>"
    )


def joint(name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", axis="0 0 1", limit=None, mimic=None):
    lines = [
        f'  <joint name="{name}" type="{kind}">',
        f'    <origin xyz="{xyz}" rpy="{rpy}"/>',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
    ]
    if kind != "fixed":
        lines.append(f'    <axis xyz="{axis}"/>')
        lower, upper, effort = limit or (-2.9, 2.9, 80.0)
        lines.append(f'    <limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="2.0"/>')
    if mimic:
        leader, multiplier, offset = mimic
        lines.append(f'    <mimic joint="{leader}" multiplier="{multiplier}" offset="{offset}"/>')
    lines.append("  </joint>")
    return "\n".join(lines)


# Franka Panda's joint frames (franka_description), full precision.
PANDA = [
    ("0 0 0.333", "0 0 0", (-2.8973, 2.8973, 87)),
    ("0 0 0", f"{MINUS_HALF_PI} 0 0", (-1.7628, 1.7628, 87)),
    ("0 -0.316 0", f"{HALF_PI} 0 0", (-2.8973, 2.8973, 87)),
    ("0.0825 0 0", f"{HALF_PI} 0 0", (-3.0718, -0.0698, 87)),
    ("-0.0825 0.384 0", f"{MINUS_HALF_PI} 0 0", (-2.8973, 2.8973, 12)),
    ("0 0 0", f"{HALF_PI} 0 0", (-0.0175, 3.7525, 12)),
    ("0.088 0 0", f"{HALF_PI} 0 0", (-2.8973, 2.8973, 12)),
]


def panda_arm(prefix, parent, mount_xyz="0 0 0", mount_rpy="0 0 0"):
    parts = [link(f"{prefix}link0", 3.0)]
    parts.append(joint(f"{prefix}mount", "fixed", parent, f"{prefix}link0", mount_xyz, mount_rpy))
    for i, (xyz, rpy, limit) in enumerate(PANDA, start=1):
        parts.append(link(f"{prefix}link{i}", 2.0))
        parts.append(
            joint(f"{prefix}joint{i}", "revolute", f"{prefix}link{i - 1}", f"{prefix}link{i}", xyz, rpy, limit=limit)
        )
    parts.append(link(f"{prefix}link8", 0.0))
    parts.append(joint(f"{prefix}joint8", "fixed", f"{prefix}link7", f"{prefix}link8", "0 0 0.107"))
    parts.append(link(f"{prefix}hand", 0.7))
    parts.append(joint(f"{prefix}hand_joint", "fixed", f"{prefix}link8", f"{prefix}hand", rpy=f"0 0 {-math.pi / 4!r}"))
    for side in ("left", "right"):
        parts.append(link(f"{prefix}{side}finger", 0.015))
    parts.append(
        joint(
            f"{prefix}finger_joint1",
            "prismatic",
            f"{prefix}hand",
            f"{prefix}leftfinger",
            "0 0 0.0584",
            axis="0 1 0",
            limit=(0.0, 0.04, 20),
        )
    )
    parts.append(
        joint(
            f"{prefix}finger_joint2",
            "prismatic",
            f"{prefix}hand",
            f"{prefix}rightfinger",
            "0 0 0.0584",
            axis="0 -1 0",
            limit=(0.0, 0.04, 20),
            mimic=(f"{prefix}finger_joint1", 1, 0),
        )
    )
    return parts


def arm7_gripper():
    parts = [
        '<?xml version="1.0"?>',
        "<!-- Test-only model; see make_mimic_models.py. -->",
        '<robot name="arm7_gripper">',
    ]
    parts.append('  <link name="world"/>')
    parts += panda_arm("panda_", "world")
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def yumi_arm(side, sign):
    """A 7-DoF arm with a parallel gripper whose `_m` finger mimics the other."""
    s = side
    frames = [
        (f"0.05355 {sign * 0.07250} 0.41492", f"{sign * -0.9795} -0.5682 {sign * -2.3155}"),
        ("0 0 0.1", "0 0 0"),
        ("0.03 0 0.1", f"{HALF_PI} 0 0"),
        ("-0.03 0.17283 0", f"{MINUS_HALF_PI} 0 0"),
        ("-0.04188 0 0.07873", f"{HALF_PI} {MINUS_HALF_PI} 0"),
        ("0.0405 0.16461 0", f"{MINUS_HALF_PI} 0 0"),
        ("-0.027 0 0.10039", f"{HALF_PI} 0 0"),
    ]
    parts = []
    previous = "body"
    for i, (xyz, rpy) in enumerate(frames, start=1):
        name = f"link_{i}_{s}"
        parts.append(link(name, 1.5))
        parts.append(joint(f"joint_{i}_{s}", "revolute", previous, name, xyz, rpy, limit=(-2.9, 2.9, 36)))
        previous = name
    parts.append(link(f"gripper_{s}_base", 0.2))
    parts.append(
        joint(f"gripper_{s}_base_joint", "fixed", previous, f"gripper_{s}_base", "0 0 0.007", f"0 0 {math.pi!r}")
    )
    parts.append(link(f"gripper_{s}_finger_r", 0.01))
    parts.append(link(f"gripper_{s}_finger_l", 0.01))
    parts.append(
        joint(
            f"gripper_{s}_joint",
            "prismatic",
            f"gripper_{s}_base",
            f"gripper_{s}_finger_r",
            "0 -0.0065 0.0837",
            axis="-1 0 0",
            limit=(0.0, 0.025, 20),
        )
    )
    parts.append(
        joint(
            f"gripper_{s}_joint_m",
            "prismatic",
            f"gripper_{s}_base",
            f"gripper_{s}_finger_l",
            "0 0.0065 0.0837",
            f"0 0 {math.pi!r}",
            axis="-1 0 0",
            limit=(0.0, 0.025, 20),
            mimic=(f"gripper_{s}_joint", 1, 0),
        )
    )
    return parts


def dual_arm_grippers():
    parts = [
        '<?xml version="1.0"?>',
        "<!-- Test-only model; see make_mimic_models.py. -->",
        '<robot name="dual_arm_grippers">',
    ]
    parts.append('  <link name="world"/>')
    parts.append(link("body", 15.0))
    parts.append(joint("world_joint", "fixed", "world", "body"))
    parts += yumi_arm("l", 1)
    parts += yumi_arm("r", -1)
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def chain(names, parent, frames, axes, mass=1.0, limit=None):
    parts = []
    for name, (xyz, rpy), axis in zip(names, frames, axes):
        parts.append(link(f"{name}_link", mass))
        parts.append(joint(name, "revolute", parent, f"{name}_link", xyz, rpy, axis, limit=limit))
        parent = f"{name}_link"
    return parts, parent


def humanoid_grippers():
    parts = [
        '<?xml version="1.0"?>',
        "<!-- Test-only model; see make_mimic_models.py. -->",
        '<robot name="humanoid_grippers">',
    ]
    parts.append(link("pelvis", 8.0))
    for side, y in (("l", 0.09), ("r", -0.09)):
        names = [
            f"{side}_hip_yaw",
            f"{side}_hip_roll",
            f"{side}_hip_pitch",
            f"{side}_knee",
            f"{side}_ankle_pitch",
            f"{side}_ankle_roll",
        ]
        frames = [
            (f"0 {y} -0.05", "0 0 0"),
            ("0 0 -0.06", "0 0 0"),
            ("0 0 0", "0 0 0"),
            ("0 0 -0.38", "0 0 0"),
            ("0 0 -0.36", "0 0 0"),
            ("0 0 0", "0 0 0"),
        ]
        axes = ["0 0 1", "1 0 0", "0 1 0", "0 1 0", "0 1 0", "1 0 0"]
        legs, last = chain(names, "pelvis", frames, axes, 2.0)
        parts += legs
        parts.append(link(f"{side}_foot", 0.8))
        parts.append(joint(f"{side}_foot_joint", "fixed", last, f"{side}_foot", "0.04 0 -0.05"))
    waist, chest = chain(
        ["waist_yaw", "waist_pitch"], "pelvis", [("0 0 0.1", "0 0 0"), ("0 0 0.12", "0 0 0")], ["0 0 1", "0 1 0"], 6.0
    )
    parts += waist
    neck, head = chain(
        ["neck_yaw", "neck_pitch"], chest, [("0 0 0.35", "0 0 0"), ("0 0 0.05", "0 0 0")], ["0 0 1", "0 1 0"], 0.8
    )
    parts += neck
    parts.append(link("head_camera", 0.0))
    parts.append(
        joint("head_camera_joint", "fixed", head, "head_camera", "0.08 0 0.1", f"{MINUS_HALF_PI} 0 {MINUS_HALF_PI}")
    )
    for side, y in (("l", 1), ("r", -1)):
        names = [
            f"{side}_shoulder_pitch",
            f"{side}_shoulder_roll",
            f"{side}_shoulder_yaw",
            f"{side}_elbow",
            f"{side}_wrist_yaw",
            f"{side}_wrist_pitch",
            f"{side}_wrist_roll",
        ]
        frames = [
            (f"0 {y * 0.2} 0.3", f"{y * 0.2} 0 0"),
            ("0 0 0", "0 0 0"),
            ("0 0 -0.12", "0 0 0"),
            ("0 0 -0.16", "0 0 0"),
            ("0 0 -0.1", "0 0 0"),
            ("0 0 -0.14", "0 0 0"),
            ("0 0 0", "0 0 0"),
        ]
        axes = ["0 1 0", "1 0 0", "0 0 1", "0 1 0", "0 0 1", "0 1 0", "1 0 0"]
        arm, wrist = chain(names, chest, frames, axes, 1.2)
        parts += arm
        parts.append(link(f"{side}_hand", 0.4))
        parts.append(joint(f"{side}_hand_joint", "fixed", wrist, f"{side}_hand", "0 0 -0.06"))
    # Left hand: two revolute fingers with distal phalanges (finger_b_distal -> finger_b -> finger_a).
    for finger, y, mimic in (("a", 0.02, None), ("b", -0.02, ("l_finger_a", -1, 0))):
        parts.append(link(f"l_finger_{finger}_proximal", 0.03))
        parts.append(
            joint(
                f"l_finger_{finger}",
                "revolute",
                "l_hand",
                f"l_finger_{finger}_proximal",
                f"0 {y} -0.05",
                axis="1 0 0",
                limit=(-0.8, 0.8, 5),
                mimic=mimic,
            )
        )
        parts.append(link(f"l_finger_{finger}_distal", 0.02))
        parts.append(
            joint(
                f"l_finger_{finger}_distal_joint",
                "revolute",
                f"l_finger_{finger}_proximal",
                f"l_finger_{finger}_distal",
                "0 0 -0.04",
                axis="1 0 0",
                limit=(-0.8, 0.8, 5),
                mimic=(f"l_finger_{finger}", 0.5, 0.05),
            )
        )
    # Right hand: a parallel gripper, two prismatic fingers.
    for finger, axis, mimic in (("a", "0 1 0", None), ("b", "0 -1 0", ("r_finger_a_joint", 1, 0))):
        parts.append(link(f"r_finger_{finger}", 0.02))
        parts.append(
            joint(
                f"r_finger_{finger}_joint",
                "prismatic",
                "r_hand",
                f"r_finger_{finger}",
                "0 0 -0.05",
                axis=axis,
                limit=(0.0, 0.04, 20),
                mimic=mimic,
            )
        )
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


if __name__ == "__main__":
    for name, make in (
        ("arm7_gripper.urdf", arm7_gripper),
        ("dual_arm_grippers.urdf", dual_arm_grippers),
        ("humanoid_grippers.urdf", humanoid_grippers),
    ):
        (HERE / name).write_text(make())
        print(f"wrote {HERE / name}")
