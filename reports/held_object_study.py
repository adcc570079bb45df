"""Several arms on one object: the allocation of F⊕ recomputed on a run's logged ticks.

The report's held-object section plots what these functions compute from a run of a scenario
with an object and an allocator (`AugmentedObjectAllocator`, systems/allocator.py):

- `compare_allocations`: on every logged tick (state x, F⊕, the effectors' own dynamics a, the
  null-space torques Γ_N the allocator adds), three splits of F⊕ and the effort ‖Γ‖²_W of the
  torques the joints receive, Γ = Σ_i J_iᵀ F_i + Γ_N (a shared joint counted once; W = the
  allocator's joint weights, 1/τ_limit², so 1 means one joint at its limit): the allocator's QP
  (logged), the naive equal split F_i = F⊕/N, and the closed-form minimum (the minimum effort
  without any inequality), all with J and E from `allocator.CalcKinematics` at the logged state;
  and on which ticks each would leave an effort limit or the internal-wrench band s ± δ (the
  internal wrenches are those of what the effectors apply to the object, E (F − a), as the
  allocator bounds them).
- `measured_internal_wrenches`: E W with W the wrenches the tools apply to the object as the grasp
  wrist sensors measure them (`grasp_wrenches`, 6 per grasp, at O in world).
- `solve_times`: the allocator's QP (a MinimumEffortQP set up as the allocator's) solved again,
  warm, on the logged ticks in order, and the closed form on the same ticks, each call timed
  (wall time of this machine, for information).
"""

from __future__ import annotations

import gc
import time

import numpy as np

from opspace.systems.force_allocation import (
    AllocationStatus,
    equal_split_wrenches,
    minimum_effort_wrenches,
    total_effort,
)

# The three allocations, in the report's order: key -> label.
ALLOCATIONS = {
    "qp": "QP (logged)",
    "equal": "equal split F_i = F⊕/N",
    "closed": "closed form (no inequalities)",
}
# A torque or internal wrench counts as outside its bound beyond this, N·m or N: OSQP's tolerance
# (1e-6 absolute + 1e-6 relative to forces of tens of N) with a margin.
BOUND_TOLERANCE = 1e-4


def num_directions(allocator) -> int:
    return int(allocator.operational_frames.rows(0).size)


def null_space_torque(log: dict, i: int, n: int) -> np.ndarray:
    """Γ_N the allocator added on logged tick i (zero in a log without it)."""
    if "allocator_null_space_torque" in log:
        return np.asarray(log["allocator_null_space_torque"][i], dtype=float)
    return np.zeros(n)


def compare_allocations(log: dict, allocator, *, tolerance: float = BOUND_TOLERANCE) -> dict:
    """Effort and bound violations of the QP, equal-split and closed-form allocations, per tick.

    Returns a dict: `time` (s); `effort`, `torque_violation`, `internal_violation` (None without
    internal bounds) and `internal` (k components, E (F − a)), each a dict over ALLOCATIONS of
    per-tick arrays; `bounds` ((s − δ, s + δ) or None); `labels` (the internal components).
    """
    m = num_directions(allocator)
    N = allocator.operational_frames.num_frames
    weights = allocator.joint_weights
    lower, upper = allocator.torque_limits
    bounds = allocator.internal_bounds
    count = len(log["time"])
    effort = {key: np.zeros(count) for key in ALLOCATIONS}
    torque_violation = {key: np.zeros(count, dtype=bool) for key in ALLOCATIONS}
    k = len(allocator.internal_labels)
    internal = {key: np.zeros((count, k)) for key in ALLOCATIONS}
    for i in range(count):
        x = np.concatenate([log["q"][i], log["v"][i]])
        J, _, _, E = allocator.CalcKinematics(x)
        F_plus = log["operational_force"][i]
        Gamma_N = null_space_torque(log, i, J.shape[1])
        splits = {
            "qp": log["effector_wrenches"][i],
            "equal": equal_split_wrenches(F_plus, N),
            "closed": minimum_effort_wrenches(J, weights, F_plus, Gamma_N),
        }
        a = log["effector_dynamics"][i]
        for key, F in splits.items():
            effort[key][i] = total_effort(J, weights, F, m, Gamma_N)
            Gamma = J.T @ F + Gamma_N
            torque_violation[key][i] = bool(np.any(Gamma > upper + tolerance) or np.any(Gamma < lower - tolerance))
            internal[key][i] = E @ (F - a)
    internal_violation = None
    if bounds is not None:
        low, high = bounds
        internal_violation = {
            key: np.any((values < low - tolerance) | (values > high + tolerance), axis=1)
            for key, values in internal.items()
        }
    return {
        "time": np.asarray(log["time"]),
        "effort": effort,
        "torque_violation": torque_violation,
        "internal_violation": internal_violation,
        "internal": internal,
        "bounds": bounds,
        "labels": allocator.internal_labels,
    }


def allocation_statistics(comparison: dict) -> dict:
    """Per allocation: mean and max effort, and how many ticks leave a limit or the band."""
    count = len(comparison["time"])
    statistics = {}
    for key in ALLOCATIONS:
        torque = comparison["torque_violation"][key]
        internal = None if comparison["internal_violation"] is None else comparison["internal_violation"][key]
        either = torque if internal is None else torque | internal
        statistics[key] = {
            "effort_mean": float(np.mean(comparison["effort"][key])),
            "effort_max": float(np.max(comparison["effort"][key])),
            "torque_violation_ticks": int(torque.sum()),
            "internal_violation_ticks": None if internal is None else int(internal.sum()),
            "any_violation_ticks": int(either.sum()),
            "ticks": count,
        }
    return statistics


def measured_internal_wrenches(log: dict, allocator) -> np.ndarray | None:
    """E W per tick, W the wrenches the tools apply to the object as the grasp sensors read them;
    None when the run logged no `grasp_wrenches`."""
    if "grasp_wrenches" not in log:
        return None
    frames = allocator.operational_frames
    rows, N = frames.rows(0), frames.num_frames
    internal = []
    for q, v, wrenches in zip(log["q"], log["v"], log["grasp_wrenches"]):
        *_, E = allocator.CalcKinematics(np.concatenate([q, v]))
        internal.append(E @ wrenches.reshape(N, 6)[:, rows].reshape(-1))
    return np.array(internal)


def solve_times(log: dict, allocator, config) -> dict:
    """Wall time of the allocator's QP and of the closed form on every logged tick but the first.

    The QP runs warm, tick after tick in the logged order (consecutive logged ticks are one logging
    period apart), after one untimed solve of the first that sets OSQP up; the two calls alternate
    which goes first from tick to tick. The garbage collector is off while timing. Returns `qp_us`,
    `closed_us` (per tick), `median_ratio` (median QP time over median closed-form time),
    `max_relative_difference` (re-solved against logged F), `statuses`.
    """
    weights = allocator.joint_weights
    bounds = allocator.internal_bounds
    qp = allocator.MakeQP()
    ticks = []
    for i in range(1, len(log["time"])):
        x = np.concatenate([log["q"][i], log["v"][i]])
        J, _, _, E = allocator.CalcKinematics(x)
        if bounds is None:
            lower = upper = None
            E = None
        else:
            offset = E @ log["effector_dynamics"][i]
            lower, upper = bounds[0] + offset, bounds[1] + offset
        ticks.append(
            (
                J,
                E,
                log["operational_force"][i],
                lower,
                upper,
                null_space_torque(log, i, J.shape[1]),
                log["effector_wrenches"][i],
            )
        )
    qp_us, closed_us, differences, statuses = [], [], [], []
    if ticks:  # the first solve sets OSQP up: not timed
        J, E, F_plus, lower, upper, Gamma_N, _ = ticks[0]
        qp.solve(J=J, F_plus=F_plus, E=E, internal_lower=lower, internal_upper=upper, null_space_torque=Gamma_N)
    clock = time.perf_counter_ns
    enabled = gc.isenabled()
    gc.disable()
    try:
        for k, (J, E, F_plus, lower, upper, Gamma_N, F_logged) in enumerate(ticks):
            arguments = dict(J=J, F_plus=F_plus, E=E, internal_lower=lower, internal_upper=upper)
            arguments["null_space_torque"] = Gamma_N
            if k % 2:
                start = clock()
                minimum_effort_wrenches(J, weights, F_plus, Gamma_N)
                middle = clock()
                F, status, _ = qp.solve(**arguments)
                end = clock()
                closed_us.append((middle - start) * 1e-3)
                qp_us.append((end - middle) * 1e-3)
            else:
                start = clock()
                F, status, _ = qp.solve(**arguments)
                middle = clock()
                minimum_effort_wrenches(J, weights, F_plus, Gamma_N)
                end = clock()
                qp_us.append((middle - start) * 1e-3)
                closed_us.append((end - middle) * 1e-3)
            statuses.append(int(status))
            differences.append(float(np.abs(F - F_logged).max() / max(np.abs(F_logged).max(), 1e-300)))
    finally:
        if enabled:
            gc.enable()
    qp_us, closed_us = np.array(qp_us), np.array(closed_us)
    return {
        "qp_us": qp_us,
        "closed_us": closed_us,
        "median_ratio": float(np.median(qp_us) / np.median(closed_us)),
        "max_relative_difference": max(differences) if differences else float("nan"),
        "statuses": {s.name: statuses.count(int(s)) for s in AllocationStatus if statuses.count(int(s))},
    }
