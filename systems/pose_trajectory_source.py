"""Desired motions of an operational point through key poses: `PoseTrajectory` and its sources."""

from __future__ import annotations

import bisect

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial, PiecewisePose

from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.servo import DESIRED_MOTION_SIZE


def minimum_jerk(tau: float) -> tuple[float, float, float]:
    """s(τ), ds/dτ, d²s/dτ² of the rest-to-rest quintic 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1]."""
    tau = min(max(tau, 0.0), 1.0)
    s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return s, ds, dds


class PoseTrajectory:
    """Desired pose, spatial velocity and acceleration through key poses, at rest at each one.

    Between consecutive key poses the operational point moves along a straight line and the
    frame rotates about a fixed axis (Drake's `PiecewisePose.MakeLinear`: linear position,
    slerp orientation), timed by a minimum-jerk profile, so velocity and acceleration are
    continuous and vanish at every key pose. `Evaluate(t)` returns the servo's `desired_motion`
    layout: R_WD (9, row-major), p_WD (3), V_WD (6) and A_WD (6), [ω; v] in world; before the
    first and after the last time it holds the end poses.

    Args:
        times: strictly increasing arrival times, s; the first is the start time.
        poses: the key poses X_WD (RigidTransform), one per time.
    """

    def __init__(self, *, times, poses: list[RigidTransform]):
        times = np.asarray(times, dtype=float)
        if len(times) != len(poses) or len(times) < 1:
            raise ValueError(f"{len(times)} times for {len(poses)} key poses")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise ValueError(f"times={times.tolist()} must be finite and strictly increasing")
        if len(poses) == 1:
            times = np.array([times[0], times[0] + 1.0])
            poses = [poses[0], poses[0]]
        self._times = times.tolist()
        # Parametrised by segment index s ∈ [0, N]: segment k spans s ∈ [k, k + 1].
        self._path = PiecewisePose.MakeLinear(np.arange(len(times), dtype=float), list(poses))
        # The path's velocity per unit s is constant within a segment (linear, slerp).
        self._segment_velocities = [self._path.GetVelocity(k + 0.5) for k in range(len(times) - 1)]

    @property
    def start_time(self) -> float:
        return self._times[0]

    @property
    def end_time(self) -> float:
        return self._times[-1]

    def Evaluate(self, t: float) -> np.ndarray:
        """The desired motion at time t."""
        times = self._times
        k = min(max(bisect.bisect_right(times, t) - 1, 0), len(times) - 2)
        duration = times[k + 1] - times[k]
        s, ds, dds = minimum_jerk((t - times[k]) / duration)
        X = self._path.GetPose(k + s).GetAsMatrix4()
        dX_ds = self._segment_velocities[k]
        out = np.empty(DESIRED_MOTION_SIZE)
        out[0:9] = X[:3, :3].ravel()
        out[9:12] = X[:3, 3]
        out[12:18] = dX_ds * (ds / duration)
        out[18:24] = dX_ds * (dds / duration**2)
        return out

    def SampledAtTicks(
        self, *, period: float, lookahead: float = 0.0, until: float | None = None
    ) -> PiecewisePolynomial:
        """A zero-order hold whose value at every tick t = k·period is exactly Evaluate(t + lookahead).

        For a servo that reads its reference only at its ticks, this is the same reference as
        `Evaluate`, served by Drake's C++ `TrajectorySource` (no Python call per tick). The hold
        switches half a period before each tick, so a tick time computed with rounding error
        still reads its own sample; after the last key pose the final sample is held.

        Args:
            until: the last time the hold must serve (a simulation's duration), s; the samples
                stop at the earlier of it and the last key pose, so a key pose far beyond the
                simulated time costs nothing.
        """
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"period={period!r} must be a positive number of seconds")
        last = self.end_time - lookahead
        if until is not None:
            if not (np.isfinite(until) and until >= 0):
                raise ValueError(f"until={until!r} must be a non-negative number of seconds")
            last = min(last, until)
        count = int(np.ceil(last / period)) + 2
        ticks = period * np.arange(max(count, 2))
        samples = np.column_stack([self.Evaluate(t + lookahead) for t in ticks])
        return PiecewisePolynomial.ZeroOrderHold(ticks - 0.5 * period, samples)


class PoseTrajectorySource(LeafSystemWithoutWitnesses):
    """A `PoseTrajectory` as a Drake source, exact at any time (one Python call per evaluation).

    .. pydrake_system::

        name: PoseTrajectorySource
        output_ports:
        - desired_motion

    Args:
        trajectory: the desired motion.
        lookahead: the output at time t is the motion at t + lookahead, s. A servo that reads a
            discrete MultibodyPlant with sampled output ports sees, at its tick t, the state the
            plant has just advanced to t + h, and its command acts from t + h on: it needs the
            reference for t + h (lookahead = h).
    """

    def __init__(self, *, trajectory: PoseTrajectory, lookahead: float = 0.0):
        super().__init__()
        if not np.isfinite(lookahead) or lookahead < 0:
            raise ValueError(f"lookahead={lookahead!r} must be a non-negative number of seconds")
        self._trajectory = trajectory
        self._lookahead = float(lookahead)
        self.DeclareVectorOutputPort("desired_motion", BasicVector(DESIRED_MOTION_SIZE), self._calc)

    @property
    def trajectory(self) -> PoseTrajectory:
        return self._trajectory

    def _calc(self, context, output):
        output.SetFromVector(self._trajectory.Evaluate(context.get_time() + self._lookahead))


def MakeSampledPoseTrajectorySource(
    *, trajectory: PoseTrajectory, period: float, lookahead: float = 0.0, until: float | None = None
):
    """A C++ `TrajectorySource` equal to `PoseTrajectorySource` at every tick k·period (up to `until`)."""
    return TrajectorySource(trajectory.SampledAtTicks(period=period, lookahead=lookahead, until=until))
