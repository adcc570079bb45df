"""The topology of a tree-structured robot: root, branching bodies, end effectors, one sub-model per arm.

After S. M. Megahed, "Topological and kinematical study of tree structure robot manipulators",
4th Cairo University MDP Conference, 1988: a tree with several end effectors is decomposed into one
sub-model per arm, the serial chain of joints from the root to that arm's end effector. Two
sub-models share the joints of the trunk, from the root to the body where their chains part; the
stacked Jacobian of all effectors therefore has structurally zero blocks: the rows of effector i
are zero in the columns of every joint that is not on i's chain.

`TreeTopology.FromPlant` reads this off any finalized MultibodyPlant (URDF or SDFormat, welded or
floating base). It walks the plant's joints from the world body outwards, so it does not depend on
the order in which a file lists links or on which end of a joint the file calls the parent.

Terms used below:

* *mobile joint*: a joint with at least one velocity (revolute, prismatic, floating, ...); a
  *weld* (URDF "fixed") has none.
* *anchor* of a body: the body itself when its inboard joint is mobile, else the anchor of its
  parent: all bodies welded together share one anchor (the world's anchor is the world).
* *leaf*: a body with no outboard joint.

Default end effectors (`end_effectors=None`): one per leaf whose anchor moves and carries no further
mobile joint; a massless tool or tip welded to an arm's last link is therefore that arm's effector.
Of several leaves welded to the same moving body the one farthest from that body's origin (at the
default configuration; then the one most welds away, then the first declared) is chosen, the
others are listed as alternatives,
while a leaf welded to the world, or to a body that carries further joints (a camera on a torso),
is not an effector (listed as ignored). Named frames (`end_effectors=["left_tip", ...]`, any frame
of the plant, including `<frame>`s and scoped names `instance::frame`) override the default.

Mimic joints (URDF `<mimic>`, SDFormat `<drake:mimic>`) become Drake coupler constraints,
q_follower = gear_ratio · q_leader + offset. A coupler closes no loop: the follower stays a joint
of the tree (it moves its bodies), but its position and velocity are functions of its leader's.
Named to `FromPlant` (`mimic_joints=`, read off the file by `diagrams.robot.stated_mimic_joints`,
since pydrake does not expose a constraint's kind), the couplings are part of the topology: a
sub-model's `velocity_indices` / `position_indices` are the *independent* coordinates its
effector depends on (a follower on its chain contributes its leader's), and the stacked Jacobian
whose structure `column_blocks` and `jacobian_mask` describe is the folded one,
`fold_couplings(J)` = J with each follower's column, times its gear ratio, added to its leader's
column and then zeroed: the Jacobian w.r.t. the independent velocities, kept nv columns wide.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    BallRpyJoint,
    BodyIndex,
    FixedOffsetFrame,
    FrameIndex,
    JointIndex,
    ModelInstanceIndex,
    PlanarJoint,
    PrismaticJoint,
    QuaternionFloatingJoint,
    RevoluteJoint,
    RpyFloatingJoint,
    UniversalJoint,
    WeldJoint,
)


@dataclasses.dataclass(frozen=True)
class ChainJoint:
    """One joint on a sub-model's chain.

    Attributes:
        name: the joint's name.
        type_name: Drake's joint type ("revolute", "weld", "quaternion_floating", ...).
        index: the plant's JointIndex, as an int.
        inboard_body, outboard_body: the bodies it connects, nearer the world first.
        position_indices, velocity_indices: its entries of the plant's q and v.
    """

    name: str
    type_name: str
    index: int
    inboard_body: str
    outboard_body: str
    position_indices: tuple[int, ...]
    velocity_indices: tuple[int, ...]

    @property
    def mobile(self) -> bool:
        return len(self.velocity_indices) > 0


@dataclasses.dataclass(frozen=True)
class JointCoupling:
    """A mimic joint: q_follower = gear_ratio · q_leader + offset (Drake's coupler constraint).

    Attributes:
        follower, leader: the joints' names, as the model file gives them.
        gear_ratio, offset: as the file states them (offset in the follower's units).
        follower_position, follower_velocity: the follower's entries of the plant's q and v.
        independent: the joint the follower moves with: its leader, or, when the leader mimics
            another joint in turn, the first joint of that chain that mimics none.
        independent_position, independent_velocity: that joint's entries of q and v.
        ratio, bias: q_follower = ratio · q_independent + bias (= gear_ratio, offset unless
            mimic joints chain); v_follower = ratio · v_independent.
    """

    follower: str
    leader: str
    gear_ratio: float
    offset: float
    follower_position: int
    follower_velocity: int
    independent: str
    independent_position: int
    independent_velocity: int
    ratio: float
    bias: float

    def equation(self) -> str:
        """'finger_right mimics finger_left: q = 1·q + 0' in the joints' names."""
        return (
            f"{self.follower} mimics {self.leader}: q_{self.follower} = {self.gear_ratio:g}·q_{self.leader} "
            f"{'-' if self.offset < 0 else '+'} {abs(self.offset):g}"
        )


@dataclasses.dataclass(frozen=True)
class SubModel:
    """The serial chain from the world to one end effector (Megahed's sub-model of one arm).

    Attributes:
        effector: the effector's name (its frame's name).
        frame_index: the plant's FrameIndex of the effector frame, as an int.
        body: the body the effector frame is attached to.
        bodies: the bodies from the root to `body` (the world excluded).
        joints: the joints from the world to `body`, welds included, in order.
        shared: for every other effector, the mobile joints this chain shares with it (the trunk).
        couplings: the mimic joints on this chain (followers), each with its leader.
    """

    effector: str
    frame_index: int
    body: str
    bodies: tuple[str, ...]
    joints: tuple[ChainJoint, ...]
    shared: dict[str, tuple[str, ...]]
    couplings: tuple[JointCoupling, ...] = ()

    @property
    def mobile_joints(self) -> tuple[ChainJoint, ...]:
        return tuple(j for j in self.joints if j.mobile)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the mobile joints, root first."""
        return tuple(j.name for j in self.mobile_joints)

    @property
    def position_indices(self) -> tuple[int, ...]:
        """The independent plant positions this effector's pose depends on, root first (a mimic
        joint on the chain contributes its independent joint's position, once)."""
        followers = {c.follower_position: c.independent_position for c in self.couplings}
        indices = (followers.get(i, i) for j in self.mobile_joints for i in j.position_indices)
        return tuple(dict.fromkeys(indices))

    @property
    def velocity_indices(self) -> tuple[int, ...]:
        """The independent plant velocities (folded Jacobian columns) this effector's motion
        depends on, root first; without mimic joints, those of the chain's mobile joints."""
        followers = {c.follower_velocity: c.independent_velocity for c in self.couplings}
        indices = (followers.get(i, i) for j in self.mobile_joints for i in j.velocity_indices)
        return tuple(dict.fromkeys(indices))

    @property
    def chain_velocity_indices(self) -> tuple[int, ...]:
        """The plant velocities of the chain's own mobile joints (followers included): the columns
        in which Drake's unfolded Jacobian of this effector is nonzero."""
        return tuple(i for j in self.mobile_joints for i in j.velocity_indices)

    @property
    def num_velocities(self) -> int:
        return len(self.velocity_indices)


@dataclasses.dataclass(frozen=True)
class BranchingBody:
    """A body where the tree branches.

    Attributes:
        body: its name.
        mobile_child_joints: its outboard joints that have mobility.
        effector_subtrees: its outboard joints (welds included) whose subtree holds an effector,
            each with the effectors it holds.
    """

    body: str
    mobile_child_joints: tuple[str, ...]
    effector_subtrees: tuple[tuple[str, tuple[str, ...]], ...]


@dataclasses.dataclass(frozen=True)
class ColumnBlock:
    """A group of velocity columns of the stacked Jacobian shared by the same set of effectors.

    Attributes:
        velocity_indices: the columns.
        joints: the joints those velocities belong to.
        effectors: the effectors whose rows are (structurally) nonzero in these columns; the rows of
            every other effector are exactly zero there.
    """

    velocity_indices: tuple[int, ...]
    joints: tuple[str, ...]
    effectors: tuple[str, ...]


@dataclasses.dataclass
class SubModelPlant:
    """A sub-model as its own MultibodyPlant: the chain's bodies and joints only.

    Attributes:
        plant: the finalized chain plant (bodies keep their default spatial inertias).
        frame: the effector frame in `plant`.
        position_indices: q_chain = q[position_indices] (indices into the tree plant's q).
        velocity_indices: J_chain = J[:, velocity_indices] (indices into the tree plant's v).
    """

    plant: MultibodyPlant
    frame: object
    position_indices: np.ndarray
    velocity_indices: np.ndarray


class TreeTopology:
    """Root, branching bodies, end effectors and per-effector sub-models of a MultibodyPlant.

    Build with `TreeTopology.FromPlant(plant, end_effectors)`.

    Attributes:
        plant: the plant it describes.
        root: the body joined to the world that carries every effector (or "world" when the
            effectors lie on separate trees joined to the world).
        root_joint: the joint between the world and `root` ("" when `root` is the world).
        effectors: the effector names, in row order of the stacked Jacobian.
        submodels: effector name -> SubModel.
        branching: the branching bodies, outward from the root.
        ignored_leaves: leaf bodies that are not effectors, with the reason.
        alternatives: effector -> other leaves welded to the same moving body (default effectors).
    """

    def __init__(self):
        raise TypeError("use TreeTopology.FromPlant(plant, end_effectors=None)")

    # ------------------------------------------------------------------ construction

    @staticmethod
    def FromPlant(
        plant,
        end_effectors: list[str] | None = None,
        *,
        mimic_joints=None,
        ignore_constraints: bool = False,
    ) -> TreeTopology:
        """The topology of a finalized `plant`.

        Args:
            plant: a finalized MultibodyPlant (double or another scalar type).
            end_effectors: frame names (plain, unique in the plant, or scoped `instance::name`);
                None: the default effectors (see the module docstring).
            mimic_joints: the model's mimic joints, (follower, leader, gear_ratio, offset) each,
                q_follower = gear_ratio · q_leader + offset (`diagrams.robot.stated_mimic_joints`
                reads them off a URDF or SDFormat file). Drake made each a coupler constraint,
                which closes no loop; the plant's other constraints may.
            ignore_constraints: accept a plant with constraints other than the named couplers
                (which may close loops) and describe its joint tree only.

        Raises:
            ValueError: the plant is not finalized, has no mobile joint, has constraints beyond
                the named mimic joints (unless `ignore_constraints`), a mimic joint is not a
                single-dof joint of the plant, an effector name is not a frame of the plant or
                names a frame no joint moves, or a name repeats.
        """
        self = object.__new__(TreeTopology)
        self.plant = plant
        if not plant.is_finalized():
            raise ValueError("plant is not finalized: call plant.Finalize() before TreeTopology.FromPlant")
        if plant.num_velocities() == 0:
            raise ValueError(f"model {_model_names(plant)!r} has no moving joints (num_velocities = 0)")
        self.couplings: tuple[JointCoupling, ...] = _resolve_couplings(plant, mimic_joints or ())
        others = plant.num_constraints() - len(self.couplings)
        if others < 0:
            raise ValueError(
                f"model {_model_names(plant)!r} has {plant.num_constraints()} constraint(s) but mimic_joints names "
                f"{len(self.couplings)} mimic joint(s): Drake ignored some of them (a coupler needs two single-dof "
                "joints; SDFormat's <axis><mimic> is not read, <drake:mimic> is)"
            )
        if others > 0 and not ignore_constraints:
            besides = (
                f" besides the coupler constraints of its {len(self.couplings)} mimic joint(s)"
                if self.couplings
                else ""
            )
            raise ValueError(
                f"model {_model_names(plant)!r} has {others} constraint(s){besides}; a ball, distance or weld "
                "constraint closes a kinematic loop, which a tree topology cannot describe, a coupler constraint "
                "(a mimic joint) does not: name the mimic joints (mimic_joints=) or pass ignore_constraints=True "
                "to describe the joint tree alone"
            )
        self._build_tree()
        if end_effectors is None:
            frames = self._default_effector_frames()
        else:
            frames = self._named_effector_frames(end_effectors)
        self._build_submodels(frames)
        return self

    def _label(self, body_index: int) -> str:
        return self._body_labels[body_index]

    def _build_tree(self) -> None:
        plant = self.plant
        bodies = [plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies())]
        names = [b.name() for b in bodies]
        self._body_labels = [b.name() if names.count(b.name()) == 1 else b.scoped_name().get_full() for b in bodies]
        world = plant.world_body().index()
        self._world = int(world)
        adjacency: dict[int, list[tuple[int, int]]] = {i: [] for i in range(len(bodies))}
        for j in sorted(int(j) for j in plant.GetJointIndices()):
            joint = plant.get_joint(JointIndex(j))
            a, b = int(joint.parent_body().index()), int(joint.child_body().index())
            adjacency[a].append((j, b))
            adjacency[b].append((j, a))
        self._parent_joint: dict[int, int | None] = {self._world: None}
        self._parent: dict[int, int | None] = {self._world: None}
        self._outboard: dict[int, list[int]] = {i: [] for i in range(len(bodies))}
        self._depth = {self._world: 0}
        self._joint_outboard: dict[int, int] = {}
        order = [self._world]
        for body in order:  # breadth first; `order` grows while iterating
            for joint_index, other in adjacency[body]:
                if joint_index == self._parent_joint[body]:
                    continue
                if other in self._parent:
                    raise ValueError(
                        f"joint {plant.get_joint(JointIndex(joint_index)).name()!r} closes a kinematic loop "
                        f"between bodies {self._label(body)!r} and {self._label(other)!r}"
                    )
                self._parent[other] = body
                self._parent_joint[other] = joint_index
                self._joint_outboard[joint_index] = other
                self._outboard[body].append(joint_index)
                self._depth[other] = self._depth[body] + 1
                order.append(other)
        self._order = order
        self._mobile = {
            j: plant.get_joint(JointIndex(j)).num_velocities() > 0 for j in map(int, plant.GetJointIndices())
        }
        self._anchor: dict[int, int] = {}
        for body in order:
            joint = self._parent_joint[body]
            if joint is None:
                self._anchor[body] = body
            elif self._mobile[joint]:
                self._anchor[body] = body
            else:
                self._anchor[body] = self._anchor[self._parent[body]]
        self._mobile_below = {body: False for body in order}
        for body in reversed(order):
            for joint in self._outboard[body]:
                child = self._child_of(joint)
                if self._mobile[joint] or self._mobile_below[child]:
                    self._mobile_below[body] = True

    def _child_of(self, joint_index: int) -> int:
        """The outboard body of a joint (the one farther from the world)."""
        return self._joint_outboard[joint_index]

    def _default_effector_frames(self) -> list[tuple[str, int]]:
        plant = self.plant
        self.ignored_leaves: dict[str, str] = {}
        self.alternatives: dict[str, tuple[str, ...]] = {}
        candidates: dict[int, list[int]] = {}
        for body in self._order:
            if body == self._world or self._outboard[body]:
                continue
            anchor = self._anchor[body]
            if anchor == self._world:
                self.ignored_leaves[self._label(body)] = "welded to the world"
            elif self._mobile_below[anchor]:
                self.ignored_leaves[self._label(body)] = (
                    f"welded to {self._label(anchor)!r}, which carries further joints"
                )
            else:
                candidates.setdefault(anchor, []).append(body)
        if not candidates:
            raise ValueError(f"model {_model_names(plant)!r} has no leaf body that a joint moves: name end_effectors")
        frames = []
        context = plant.CreateDefaultContext()

        def reach(leaf: int, anchor: int) -> float:
            # Distance of the leaf's origin from the moving body's origin (0 for non-double plants).
            X = (
                plant.get_body(BodyIndex(leaf))
                .body_frame()
                .CalcPose(context, plant.get_body(BodyIndex(anchor)).body_frame())
            )
            try:
                return round(float(np.linalg.norm(X.translation())), 9)
            except (TypeError, RuntimeError, ValueError):
                return 0.0

        for anchor in sorted(candidates, key=self._order.index):
            leaves = sorted(candidates[anchor], key=lambda b: (-reach(b, anchor), -self._depth[b], b))
            chosen = leaves[0]
            name = self._label(chosen)
            frames.append((name, int(plant.get_body(BodyIndex(chosen)).body_frame().index())))
            if len(leaves) > 1:
                self.alternatives[name] = tuple(self._label(b) for b in leaves[1:])
        return frames

    def _named_effector_frames(self, end_effectors) -> list[tuple[str, int]]:
        plant = self.plant
        self.ignored_leaves = {}
        self.alternatives = {}
        if isinstance(end_effectors, str):
            raise ValueError(f"end_effectors={end_effectors!r} must be a list of frame names, not one string")
        names = list(end_effectors)
        if not names:
            raise ValueError("end_effectors=[] names no end effector")
        frames = []
        for name in names:
            if not isinstance(name, str) or not name:
                raise ValueError(f"end_effectors: {name!r} is not a frame name")
            if names.count(name) > 1:
                raise ValueError(f"end_effectors: {name!r} is named more than once")
            frame = _find_frame(plant, name)
            body = int(frame.body().index())
            if self._anchor[body] == self._world:
                raise ValueError(f"end effector {name!r} is welded to the world: no joint moves it")
            frames.append((name, int(frame.index())))
        return frames

    def _path(self, body: int) -> list[int]:
        """Bodies from the world's child to `body`."""
        path = []
        while body != self._world:
            path.append(body)
            body = self._parent[body]
        return path[::-1]

    def _chain_joint(self, joint_index: int) -> ChainJoint:
        joint = self.plant.get_joint(JointIndex(joint_index))
        outboard = self._child_of(joint_index)
        return ChainJoint(
            name=joint.name(),
            type_name=joint.type_name(),
            index=joint_index,
            inboard_body=self._label(self._parent[outboard]),
            outboard_body=self._label(outboard),
            position_indices=tuple(range(joint.position_start(), joint.position_start() + joint.num_positions())),
            velocity_indices=tuple(range(joint.velocity_start(), joint.velocity_start() + joint.num_velocities())),
        )

    def _build_submodels(self, frames: list[tuple[str, int]]) -> None:
        plant = self.plant
        self.effectors = tuple(name for name, _ in frames)
        paths = {}
        joints = {}
        bodies = {}
        for name, frame_index in frames:
            body = int(plant.get_frame(FrameIndex(frame_index)).body().index())
            bodies[name] = body
            paths[name] = self._path(body)
            joints[name] = tuple(self._chain_joint(self._parent_joint[b]) for b in paths[name])
        self.submodels: dict[str, SubModel] = {}
        for name, frame_index in frames:
            shared = {}
            for other, _ in frames:
                if other == name:
                    continue
                mine, theirs = joints[name], joints[other]
                common = []
                for a, b in zip(mine, theirs):
                    if a.index != b.index:
                        break
                    if a.mobile:
                        common.append(a.name)
                shared[other] = tuple(common)
            on_chain = {v for j in joints[name] for v in j.velocity_indices}
            self.submodels[name] = SubModel(
                effector=name,
                frame_index=frame_index,
                body=self._label(bodies[name]),
                bodies=tuple(self._label(b) for b in paths[name]),
                joints=joints[name],
                shared=shared,
                couplings=tuple(c for c in self.couplings if c.follower_velocity in on_chain),
            )
        bases = {paths[name][0] for name in self.effectors}
        if len(bases) == 1:
            (root,) = bases
            self.root = self._label(root)
            self.root_joint = plant.get_joint(JointIndex(self._parent_joint[root])).name()
            self._root_index = root
        else:
            self.root = self._label(self._world)
            self.root_joint = ""
            self._root_index = self._world
        holds: dict[int, set[str]] = {b: set() for b in self._order}
        for name in self.effectors:
            for b in [self._world] + paths[name]:
                holds[b].add(name)
        branching = []
        for body in self._order:
            mobile_children = tuple(
                self.plant.get_joint(JointIndex(j)).name() for j in self._outboard[body] if self._mobile[j]
            )
            subtrees = tuple(
                (
                    self.plant.get_joint(JointIndex(j)).name(),
                    tuple(e for e in self.effectors if e in holds[self._child_of(j)]),
                )
                for j in self._outboard[body]
                if holds[self._child_of(j)]
            )
            if body == self._world and len(subtrees) < 2:
                continue
            if len(mobile_children) > 1 or len(subtrees) > 1:
                branching.append(BranchingBody(self._label(body), mobile_children, subtrees))
        self.branching: tuple[BranchingBody, ...] = tuple(branching)

    # ------------------------------------------------------------------ queries

    def submodel(self, effector: str) -> SubModel:
        if effector not in self.submodels:
            raise ValueError(
                f"effector={effector!r} is not an end effector of this topology (effectors: {list(self.effectors)})"
            )
        return self.submodels[effector]

    def effector_frame(self, effector: str, plant=None):
        """The effector's frame in `plant` (default: the topology's plant; or its ToSymbolic() copy)."""
        plant = self.plant if plant is None else plant
        return plant.get_frame(FrameIndex(self.submodel(effector).frame_index))

    def shared_joints(self, a: str, b: str) -> tuple[str, ...]:
        """The mobile joints on both effectors' chains (the trunk they share)."""
        return self.submodel(a).shared[self.submodel(b).effector] if a != b else self.submodel(a).joint_names

    def divergence_body(self, a: str, b: str) -> str:
        """The last body the two effectors' chains have in common (where they part)."""
        pa, pb = self.submodel(a).bodies, self.submodel(b).bodies
        last = self._label(self._world)
        for x, y in zip(pa, pb):
            if x != y:
                break
            last = x
        return last

    def coupled_joints(self, a: str, b: str) -> tuple[JointCoupling, ...]:
        """The mimic joints on effector a's chain whose independent joint is on b's chain only."""
        mine, theirs = self.submodel(a), self.submodel(b)
        return tuple(
            c
            for c in mine.couplings
            if c.independent_velocity in theirs.chain_velocity_indices
            and c.independent_velocity not in mine.chain_velocity_indices
        )

    @property
    def independent_velocity_indices(self) -> tuple[int, ...]:
        """The plant velocities of every joint that mimics none (all of v without mimic joints)."""
        followers = {c.follower_velocity for c in self.couplings}
        return tuple(v for v in range(self.plant.num_velocities()) if v not in followers)

    @property
    def independent_position_indices(self) -> tuple[int, ...]:
        """The plant positions of every joint that mimics none (all of q without mimic joints)."""
        followers = {c.follower_position for c in self.couplings}
        return tuple(i for i in range(self.plant.num_positions()) if i not in followers)

    def coupled_positions(self, q: np.ndarray) -> np.ndarray:
        """q with every follower's position set from its independent joint's (q_f = ratio·q_i + bias)."""
        q = np.array(q, copy=True)
        for c in self.couplings:
            q[c.follower_position] = c.ratio * q[c.independent_position] + c.bias
        return q

    def fold_couplings(self, J: np.ndarray) -> np.ndarray:
        """J (rows × nv, w.r.t. the plant's v) folded onto the independent velocities: each follower's
        column, times its ratio, added to its independent joint's column, then zeroed. For v that
        satisfies the couplings, J v = fold_couplings(J) v; works on float and Expression arrays."""
        return fold_couplings(J, self.couplings)

    def column_blocks(self) -> tuple[ColumnBlock, ...]:
        """The stacked (folded) Jacobian's independent columns grouped by the set of effectors that
        depend on them; a mimic joint's column is in its independent joint's block."""
        plant = self.plant
        owners: dict[int, tuple[str, ...]] = {}
        columns = self.independent_velocity_indices
        for v in columns:
            owners[v] = tuple(e for e in self.effectors if v in self.submodels[e].velocity_indices)
        joint_of = {}
        for j in map(int, plant.GetJointIndices()):
            joint = plant.get_joint(JointIndex(j))
            for v in range(joint.velocity_start(), joint.velocity_start() + joint.num_velocities()):
                joint_of[v] = joint.name()
        groups: dict[tuple[str, ...], list[int]] = {}
        for v in columns:
            groups.setdefault(owners[v], []).append(v)
        blocks = []
        for effectors, columns in sorted(groups.items(), key=lambda item: item[1][0]):
            names = tuple(dict.fromkeys(joint_of[v] for v in columns))
            blocks.append(ColumnBlock(tuple(columns), names, effectors))
        return tuple(blocks)

    def jacobian_mask(self) -> np.ndarray:
        """(6·k) × nv booleans: False where the stacked Jacobian [J_1; ...; J_k] is structurally zero.

        Rows of effector i (6 of them, [ω; v] as Drake orders a spatial velocity) are True exactly in
        the columns of the velocities on i's chain. With mimic joints, of the folded Jacobian
        (`fold_couplings`): a follower's column is False throughout, its leader's True for every
        effector whose chain holds either.
        """
        mask = np.zeros((6 * len(self.effectors), self.plant.num_velocities()), dtype=bool)
        for i, name in enumerate(self.effectors):
            mask[6 * i : 6 * i + 6, list(self.submodels[name].velocity_indices)] = True
        return mask

    # ------------------------------------------------------------------ sub-model plants

    def make_submodel_plant(self, effector: str) -> SubModelPlant:
        """The sub-model of `effector` as its own MultibodyPlant: its chain's bodies and joints only.

        Supports revolute, prismatic, weld, quaternion and rpy floating, ball, universal and planar
        joints; ValueError names any other joint type on the chain. A mimic joint on the chain is
        copied as a joint with its own coordinate (its leader may be off the chain): the chain
        plant's q and v map to the tree plant's through `position_indices`, `velocity_indices`,
        followers included; couple them with `TreeTopology.coupled_positions` / `fold_couplings`.
        """
        submodel = self.submodel(effector)
        plant = self.plant
        chain = MultibodyPlant(time_step=0.0)
        instances = {
            int(ModelInstanceIndex(0)): ModelInstanceIndex(0),
            int(ModelInstanceIndex(1)): ModelInstanceIndex(1),
        }

        def instance_of(original_instance) -> ModelInstanceIndex:
            key = int(original_instance)
            if key not in instances:
                instances[key] = chain.AddModelInstance(plant.GetModelInstanceName(original_instance))
            return instances[key]

        body_map = {self._world: chain.world_body()}
        for label in submodel.bodies:
            body = plant.get_body(BodyIndex(self._body_labels.index(label)))
            body_map[int(body.index())] = chain.AddRigidBody(
                body.name(), instance_of(body.model_instance()), body.default_spatial_inertia()
            )
        frame_map = {}

        def copy_frame(frame):
            key = int(frame.index())
            if key in frame_map:
                return frame_map[key]
            body = body_map[int(frame.body().index())]
            if frame.is_body_frame():
                copied = body.body_frame()
            else:
                copied = chain.AddFrame(
                    FixedOffsetFrame(
                        frame.name(),
                        body.body_frame(),
                        frame.GetFixedPoseInBodyFrame(),
                        instance_of(frame.model_instance()),
                    )
                )
            frame_map[key] = copied
            return copied

        pairs = []
        for chain_joint in submodel.joints:
            joint = plant.get_joint(JointIndex(chain_joint.index))
            parent, child = copy_frame(joint.frame_on_parent()), copy_frame(joint.frame_on_child())
            copied = chain.AddJoint(_copy_joint(joint, parent, child))
            if joint.num_positions():
                copied.set_position_limits(joint.position_lower_limits(), joint.position_upper_limits())
            pairs.append((joint, copied))
        frame = copy_frame(plant.get_frame(FrameIndex(submodel.frame_index)))
        chain.Finalize()
        positions = np.zeros(chain.num_positions(), dtype=int)
        velocities = np.zeros(chain.num_velocities(), dtype=int)
        for joint, copied in pairs:
            for k in range(joint.num_positions()):
                positions[copied.position_start() + k] = joint.position_start() + k
            for k in range(joint.num_velocities()):
                velocities[copied.velocity_start() + k] = joint.velocity_start() + k
        return SubModelPlant(plant=chain, frame=frame, position_indices=positions, velocity_indices=velocities)

    # ------------------------------------------------------------------ report

    def describe(self) -> str:
        """A readable report: root, branching bodies, effectors and their chains, shared joints,
        the block structure of the stacked Jacobian."""
        plant = self.plant
        lines = []
        moving = sum(1 for j in map(int, plant.GetJointIndices()) if self._mobile[j])
        coupled = (
            f", {len(self.couplings)} of them mimic joints ({len(self.independent_velocity_indices)} independent "
            "velocities)"
            if self.couplings
            else ""
        )
        lines.append(
            f"Tree topology of {_model_names(plant)}: {plant.num_bodies() - 1} bodies, {moving} mobile joints"
            f"{coupled}, nq = {plant.num_positions()}, nv = {plant.num_velocities()}"
        )
        if self.root_joint:
            joint = plant.get_joint(JointIndex(self._parent_joint[self._root_index]))
            how = (
                "welded to the world"
                if joint.num_velocities() == 0
                else f"joined to the world by {joint.type_name()} joint {joint.name()!r}"
            )
            lines.append(f"Root: {self.root} ({how})")
        else:
            lines.append("Root: world (the effectors lie on separate trees)")
        if self.branching:
            lines.append("Branching bodies:")
            for b in self.branching:
                parts = []
                if b.mobile_child_joints:
                    parts.append(
                        f"{len(b.mobile_child_joints)} mobile child joint(s): {', '.join(b.mobile_child_joints)}"
                    )
                if b.effector_subtrees:
                    subtrees = "; ".join(f"{j} -> {', '.join(e)}" for j, e in b.effector_subtrees)
                    parts.append(f"{len(b.effector_subtrees)} subtree(s) with effectors: {subtrees}")
                lines.append(f"  {b.body}: " + "; ".join(parts))
        else:
            lines.append("Branching bodies: none (a serial chain)")
        lines.append(f"End effectors ({len(self.effectors)}):")
        for name in self.effectors:
            s = self.submodels[name]
            frame = plant.get_frame(FrameIndex(s.frame_index))
            on = "body frame" if frame.is_body_frame() else f"frame on body {s.body!r}"
            lines.append(
                f"  {name} ({on}): sub-model of {len(s.mobile_joints)} mobile joint(s), {s.num_velocities} velocities"
            )
            mimics = {c.follower_velocity: c for c in s.couplings}
            for j in s.mobile_joints:
                v = _ranges(j.velocity_indices)
                coupling = mimics.get(j.velocity_indices[0]) if len(j.velocity_indices) == 1 else None
                note = (
                    f"  (mimics {coupling.leader}: moves with v[{coupling.independent_velocity}])" if coupling else ""
                )
                lines.append(
                    f"    {j.name:<28s} {j.type_name:<20s} v[{v}]  {j.inboard_body} -> {j.outboard_body}{note}"
                )
            welds = [j.name for j in s.joints if not j.mobile]
            if welds:
                lines.append(f"    welds on the chain: {', '.join(welds)}")
            if name in self.alternatives:
                lines.append(f"    also welded to the same moving body: {', '.join(self.alternatives[name])}")
        if self.couplings:
            lines.append("Coupled joints (mimic joints: Drake coupler constraints, which close no loop):")
            for c in self.couplings:
                chained = (
                    f" (so q_{c.follower} = {c.ratio:g}·q_{c.independent} {'-' if c.bias < 0 else '+'} {abs(c.bias):g})"
                    if c.independent != c.leader
                    else ""
                )
                lines.append(f"  {c.equation()}{chained}")
        if self.ignored_leaves:
            lines.append("Leaves that are not effectors:")
            for leaf, why in self.ignored_leaves.items():
                lines.append(f"  {leaf}: {why}")
        if len(self.effectors) > 1:
            lines.append("Shared joints (trunk) per pair of effectors:")
            for i, a in enumerate(self.effectors):
                for b in self.effectors[i + 1 :]:
                    shared = self.shared_joints(a, b)
                    where = self.divergence_body(a, b)
                    coupled = [c.equation() for c in (*self.coupled_joints(a, b), *self.coupled_joints(b, a))]
                    through = f"; coupled: {'; '.join(coupled)}" if coupled else ""
                    lines.append(
                        f"  {a} & {b}: {', '.join(shared) if shared else 'none'} (chains part at {where}){through}"
                    )
        lines.append(
            "Stacked Jacobian [J_1; ...; J_k] block structure (rows: 6 per effector; J nonzero, 0 structurally zero"
            + (
                "; w.r.t. the independent velocities, a mimic joint's column folded into its leader's"
                if self.couplings
                else ""
            )
            + "):"
        )
        blocks = self.column_blocks()
        headers = [f"v[{_ranges(b.velocity_indices)}]" for b in blocks]
        width = max(len(e) for e in self.effectors)
        column_width = [max(len(h), 2) for h in headers]
        lines.append("  " + " " * width + "  " + "  ".join(h.rjust(w) for h, w in zip(headers, column_width)))
        for name in self.effectors:
            cells = ["J" if name in b.effectors else "0" for b in blocks]
            lines.append("  " + name.ljust(width) + "  " + "  ".join(c.rjust(w) for c, w in zip(cells, column_width)))
        lines.append("  column groups:")
        for header, b in zip(headers, blocks):
            who = ", ".join(b.effectors) if b.effectors else "no effector"
            lines.append(f"    {header}: {', '.join(b.joints)} -> {who}")
        return "\n".join(lines)


def _ranges(indices) -> str:
    """'0-2, 5' for (0, 1, 2, 5)."""
    indices = list(indices)
    if not indices:
        return ""
    parts = []
    start = previous = indices[0]
    for i in indices[1:] + [None]:
        if i is not None and i == previous + 1:
            previous = i
            continue
        parts.append(f"{start}" if start == previous else f"{start}-{previous}")
        if i is not None:
            start = previous = i
    return ", ".join(parts)


def _model_names(plant) -> str:
    names = []
    for i in range(2, plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        if plant.num_bodies() and plant.GetBodyIndices(instance):
            names.append(plant.GetModelInstanceName(instance))
    if not names:
        names = ["DefaultModelInstance"]
    return ", ".join(names)


def fold_couplings(J: np.ndarray, couplings) -> np.ndarray:
    """`TreeTopology.fold_couplings` for any JointCouplings (indices of J's columns)."""
    folded = np.array(J, copy=True)
    # Entry by entry: numpy's object-array arithmetic (Expressions) raises spurious FP warnings.
    for c in couplings:
        for row in range(folded.shape[0]):
            folded[row, c.independent_velocity] = (
                folded[row, c.independent_velocity] + float(c.ratio) * J[row, c.follower_velocity]
            )
    for c in couplings:
        for row in range(folded.shape[0]):
            folded[row, c.follower_velocity] = 0.0 * J[row, c.follower_velocity]
    return folded


def _find_joint(plant, name: str, role: str):
    """The plant's single-dof joint `name` (unique, or scoped `instance::name`) for a mimic coupling."""
    if "::" in name:
        instance_name, joint_name = name.rsplit("::", 1)
        matches = [
            plant.get_joint(j)
            for j in plant.GetJointIndices()
            if plant.get_joint(j).name() == joint_name
            and plant.GetModelInstanceName(plant.get_joint(j).model_instance()) == instance_name
        ]
    else:
        matches = [plant.get_joint(j) for j in plant.GetJointIndices() if plant.get_joint(j).name() == name]
    if not matches:
        raise ValueError(f"mimic joint {role} {name!r} is not a joint of model {_model_names(plant)!r}")
    if len(matches) > 1:
        scoped = ", ".join(f"{plant.GetModelInstanceName(j.model_instance())}::{j.name()}" for j in matches)
        raise ValueError(f"mimic joint {role} {name!r} is a joint of several model instances ({scoped})")
    joint = matches[0]
    if joint.num_positions() != 1 or joint.num_velocities() != 1:
        raise ValueError(
            f"mimic joint {role} {name!r} is a {joint.type_name()} joint; a coupler needs single-dof joints"
        )
    return joint


def _resolve_couplings(plant, mimic_joints) -> tuple[JointCoupling, ...]:
    """JointCouplings of (follower, leader, gear_ratio, offset) names, chains of mimics resolved."""
    stated = {}
    for entry in mimic_joints:
        try:
            follower_name, leader_name, gear_ratio, offset = entry
            gear_ratio, offset = float(gear_ratio), float(offset)
        except (TypeError, ValueError):
            raise ValueError(f"mimic_joints entry {entry!r} is not (follower, leader, gear_ratio, offset)") from None
        if not (np.isfinite(gear_ratio) and np.isfinite(offset)):
            raise ValueError(f"mimic_joints entry {entry!r}: gear_ratio and offset must be finite")
        follower, leader = _find_joint(plant, follower_name, "follower"), _find_joint(plant, leader_name, "leader")
        if follower.index() == leader.index():
            raise ValueError(f"mimic joint {follower_name!r} mimics itself")
        if int(follower.index()) in stated:
            raise ValueError(f"mimic joint {follower_name!r} is named more than once in mimic_joints")
        stated[int(follower.index())] = (follower_name, leader_name, follower, leader, gear_ratio, offset)
    couplings = []
    for follower_name, leader_name, follower, leader, gear_ratio, offset in stated.values():
        # q_f = ratio·q_l + bias; while l mimics m (q_l = r·q_m + b): q_f = ratio·r·q_m + ratio·b + bias.
        ratio, bias, independent, seen = gear_ratio, offset, leader, {int(follower.index())}
        while int(independent.index()) in stated:
            if int(independent.index()) in seen:
                raise ValueError(f"mimic joint {follower_name!r}: its leaders mimic each other in a cycle")
            seen.add(int(independent.index()))
            *_, next_leader, r, b = stated[int(independent.index())]
            ratio, bias, independent = ratio * r, ratio * b + bias, next_leader
        couplings.append(
            JointCoupling(
                follower=follower_name,
                leader=leader_name,
                gear_ratio=gear_ratio,
                offset=offset,
                follower_position=follower.position_start(),
                follower_velocity=follower.velocity_start(),
                independent=independent.name(),
                independent_position=independent.position_start(),
                independent_velocity=independent.velocity_start(),
                ratio=ratio,
                bias=bias,
            )
        )
    return tuple(sorted(couplings, key=lambda c: c.follower_velocity))


def _find_frame(plant, name: str):
    if "::" in name:
        instance_name, frame_name = name.rsplit("::", 1)
        if plant.HasModelInstanceNamed(instance_name):
            instance = plant.GetModelInstanceByName(instance_name)
            if plant.HasFrameNamed(frame_name, instance):
                return plant.GetFrameByName(frame_name, instance)
    matches = []
    for i in range(plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        if plant.HasFrameNamed(name, instance):
            matches.append(plant.GetFrameByName(name, instance))
    if not matches:
        from opspace.systems.operational_frames import model_frame_names

        available = model_frame_names(plant)
        hint = ", ".join(available[:16]) + (", ..." if len(available) > 16 else "")
        raise ValueError(f"end effector {name!r} is not a frame of model {_model_names(plant)!r} (frames: {hint})")
    if len(matches) > 1:
        scoped = ", ".join(f.scoped_name().get_full() for f in matches)
        raise ValueError(f"end effector {name!r} is a frame of several model instances ({scoped}): use a scoped name")
    return matches[0]


def _copy_joint(joint, parent, child):
    """A joint of the same type and parameters as `joint` between the frames `parent` and `child`."""
    kind = joint.type_name()
    name = joint.name()
    if kind == RevoluteJoint.kTypeName:
        return RevoluteJoint(name, parent, child, joint.revolute_axis(), joint.default_damping())
    if kind == PrismaticJoint.kTypeName:
        return PrismaticJoint(name, parent, child, joint.translation_axis(), damping=joint.default_damping())
    if kind == WeldJoint.kTypeName:
        return WeldJoint(name, parent, child, joint.X_FM())
    if kind == QuaternionFloatingJoint.kTypeName:
        return QuaternionFloatingJoint(name, parent, child)
    if kind == RpyFloatingJoint.kTypeName:
        return RpyFloatingJoint(name, parent, child)
    if kind == BallRpyJoint.kTypeName:
        return BallRpyJoint(name, parent, child)
    if kind == UniversalJoint.kTypeName:
        return UniversalJoint(name, parent, child)
    if kind == PlanarJoint.kTypeName:
        return PlanarJoint(name, parent, child)
    raise ValueError(f"joint {name!r} of type {kind!r} is not supported by make_submodel_plant")
