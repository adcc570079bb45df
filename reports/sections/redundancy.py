"""Redundancy and macro/micro manipulators: Theorem 1 over random samples
(reports/inertia_study.py), and dextrous coordination (eq. 11-13) on and off."""

from __future__ import annotations

import json
import math
import pathlib
from collections.abc import Iterable

import numpy as np
from matplotlib.figure import Figure

from opspace.diagrams.run import dextrous_joint_metrics
from opspace.diagrams.scenario import load_scenario
from opspace.reports.context import ReportContext, Section
from opspace.reports.inertia_study import (
    MACRO_MICRO_MODELS,
    MIN_SINGULAR_VALUE,
    WITHIN_BOUNDS_RTOL,
    theorem1_study,
    within_bounds,
)
from opspace.reports.pages import (
    BODY_SIZE,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    SMALL_SIZE,
    add_table,
    add_text_block,
    figure_page,
    new_page,
    wrap,
)
from opspace.reports.runs import ScenarioRun
from opspace.reports.sections.common import (
    METRIC_UNITS,
    column_labels,
    format_metric,
    mark_key_poses,
    motion_position_error,
    readable_metric,
)

# The redundancy section: Theorem 1 over random samples of each macro/micro model (seeds
# REDUNDANCY_THEOREM1_SEED, + 1, ... in MACRO_MICRO_MODELS order), and every covered scenario
# with a `dextrous` section run again with the override below; outputs in REDUNDANCY_DIR.
REDUNDANCY_THEOREM1_SAMPLES = 1000
REDUNDANCY_THEOREM1_SEED = 0
REDUNDANCY_WITHOUT_DEXTROUS = "dextrous=null"
REDUNDANCY_DIR = "redundancy"
REDUNDANCY_METRICS = (
    "position_error_max",
    "rotation_error_max",
    "dextrous_joint_margin_min",
    "dextrous_center_deviation_max",
    "torque_ratio_max",
)


def theorem1_statistics(study: dict) -> dict:
    """The numbers the report shows for one Theorem 1 study (SI units; k = 1..m, largest first)."""
    within = within_bounds(study)
    ratios, lower = study["ratios"], study["lower_bounds"]
    directions = []
    for k in range(ratios.shape[1]):
        directions.append(
            {
                "k": k + 1,
                "ratio_min": float(ratios[:, k].min()),
                "ratio_max": float(ratios[:, k].max()),
                "lower_bound_min": float(lower[:, k].min()),
                "within_bounds_share": float(within[:, k].mean()),
                "macro_median": float(np.median(study["eigenvalues_macro"][:, k])),
                "micro_median": float(np.median(study["eigenvalues_micro"][:, k])),
                "combined_median": float(np.median(study["eigenvalues"][:, k])),
            }
        )
    return {
        "samples": int(study["samples"]),
        "rejected": int(study["rejected"]),
        "seed": int(study["seed"]),
        "within_bounds_share": float(within.all(axis=1).mean()),
        "eta_min": float(study["eta"].min()),
        "eta_median": float(np.median(study["eta"])),
        "eta_p95": float(np.percentile(study["eta"], 95)),
        "eta_max": float(study["eta"].max()),
        "eta_bound_median": float(np.median(study["eta_bound"])),
        "eta_bound_p95": float(np.percentile(study["eta_bound"], 95)),
        "directions": directions,
    }


def format_statistic(value: float) -> str:
    """A statistic in the Theorem 1 tables: six significant digits."""
    return f"{value:.6g}"


def format_ratio(value: float) -> str:
    """A ratio or bound near 1 in the Theorem 1 tables: nine significant digits (so 1 − 1e-7 is not 1)."""
    return f"{value:.9g}"


def format_share(share: float) -> str:
    return f"{100 * share:.4g} %"


def theorem1_studies(context: ReportContext) -> dict[str, dict]:
    """Model name -> Theorem 1 study of every built-in macro/micro model; arrays and statistics saved."""
    folder = context.out_dir / REDUNDANCY_DIR
    folder.mkdir(parents=True, exist_ok=True)
    studies, statistics = {}, {}
    for index, (name, spec) in enumerate(MACRO_MICRO_MODELS.items()):
        context.say(f"Theorem 1 study of {name}: {REDUNDANCY_THEOREM1_SAMPLES} samples")
        study = theorem1_study(**spec, samples=REDUNDANCY_THEOREM1_SAMPLES, seed=REDUNDANCY_THEOREM1_SEED + index)
        np.savez_compressed(folder / f"theorem1_{pathlib.Path(spec['model_file']).stem}.npz", **study)
        studies[name] = study
        statistics[name] = theorem1_statistics(study) | {"model_file": spec["model_file"]}
    (folder / "theorem1_statistics.json").write_text(json.dumps(statistics, indent=2) + "\n")
    return studies


def dextrous_scenario_names(context: ReportContext) -> list[str]:
    """The report's scenarios whose resolved scenario has a `dextrous` section."""
    return [name for name in context.scenario_names if load_scenario(name, context.overrides).dextrous is not None]


def redundancy_intro_page(number: int, dextrous_names: list[str]) -> Figure:
    samples = REDUNDANCY_THEOREM1_SAMPLES
    models = "; ".join(
        f"{name}: {pathlib.Path(spec['model_file']).name}, micro joints {', '.join(spec['micro_joints'])}, "
        f"operational frame {spec['frame']}, rows [{', '.join(spec['directions'])}]"
        for name, spec in MACRO_MICRO_MODELS.items()
    )
    if dextrous_names:
        runs = (
            f"Scenarios of this report with a dextrous section: {', '.join(dextrous_names)}. Each is run as is "
            f"and again with --set {REDUNDANCY_WITHOUT_DEXTROUS}, which removes the null-space torques of eq. "
            "(11)-(13) and leaves plain minimum-kinetic-energy redundancy (the joint motion of J̄, eq. 8; "
            "the servo's own null-space damping of eq. 10 only where the scenario sets servo.null_space_damping)."
        )
    else:
        runs = "None of the scenarios this report covers has a dextrous section, so no runs are compared."
    text = (
        "Theorem 1 (reduced effective inertia). For a macro-manipulator (n_M joints, M) carrying a "
        "micro-manipulator (n_μ ≥ m joints, μ), the pseudo kinetic energy matrix of the combined system, "
        "Λ = (J A⁻¹ Jᵀ)⁻¹, and that of the micro alone with the macro joints locked, Λ_μ = (J_μ A_μμ⁻¹ J_μᵀ)⁻¹, "
        "satisfy 1/(1 + η λ_k(Λ_μ)) ≤ λ_k(Λ)/λ_k(Λ_μ) ≤ 1 for k = 1..m, eigenvalues largest first: in no "
        "direction is the combined system heavier than the micro alone.\n\n"
        "How η is obtained. Inverting A by blocks around the micro block A_μμ gives Λ⁻¹ = Λ_μ⁻¹ + W S⁻¹ Wᵀ, with "
        "S = A_MM − A_Mμ A_μμ⁻¹ A_μM (the Schur complement of A_μμ: the macro's inertia with the micro joints "
        "free) and W = J_M − J_μ A_μμ⁻¹ A_μM. The added term is positive semi-definite, which gives the upper "
        "bound; Weyl's inequality, λ_k(Λ⁻¹) ≤ λ_k(Λ_μ⁻¹) + λ_max(W S⁻¹ Wᵀ), gives the lower bound with "
        "η = λ_max(W S⁻¹ Wᵀ) = λ_max(Λ⁻¹ − Λ_μ⁻¹), the largest inverse inertia the macro adds at the effector. "
        "Since ‖W S⁻¹ Wᵀ‖ ≤ ‖W‖² ‖S⁻¹‖, η ≤ σ_max(W)²/λ_min(S), a bound computable without an eigen-"
        "decomposition: a heavy macro (λ_min(S) large) gives a small η and a lower bound near 1.\n\n"
        f"The study. {samples} configurations per model, uniform within the joint limits (a configuration where "
        f"the micro's Jacobian has σ_min(J_μ) < {MIN_SINGULAR_VALUE:g} is redrawn; σ_min(J) ≥ σ_min(J_μ)), each "
        "with its own mass distribution: every moving body's mass and its rotational inertia about its centre of "
        "mass are scaled by independent factors, log-uniform in [0.5, 2], set as parameters of the controller "
        "model's Context (centres of mass and the motors' reflected inertias nominal). A = CalcMassMatrix, J = "
        "the operational rows of the frame's spatial Jacobian; Λ, Λ_μ and η from "
        "systems.operational_space.reduced_effective_inertia. For the comparison of Fig. 3, the macro alone "
        "(micro joints locked): Λ_M = (J_M A_MM⁻¹ J_Mᵀ)⁻¹. Models: " + models + ".\n\n"
        "Dextrous dynamic coordination (eq. 11-13) treats macro and micro as one redundant system and uses "
        "null-space torques to attract the micro joints toward their mid-range (or a configured centre), so "
        "that they keep a margin to their limits while the effector follows its task unaffected. " + runs
    )
    figure = new_page(
        f"{number}  Redundancy and macro/micro manipulators",
        subtitle="Theorem 1 (reduced effective inertia) and dextrous dynamic coordination",
    )
    add_text_block(figure, wrap(text))
    return figure


def theorem1_page(number: int, name: str, study: dict) -> Figure:
    """Ratios against their bounds (linear and as 1 - ratio on log axes), eta, and Fig. 3's inertias."""
    statistics = theorem1_statistics(study)
    figure, axes = figure_page(
        f"{number}  Theorem 1: {name}",
        nrows=2,
        ncols=2,
        hspace=0.5,
        wspace=0.25,
        subtitle=(
            f"{statistics['samples']} random configurations x mass distributions (seed {statistics['seed']}, "
            f"{statistics['rejected']} near-singular redrawn); rows [{', '.join(study['directions'])}]; within "
            f"bounds: {format_share(statistics['within_bounds_share'])} of the samples"
        ),
    )
    ratios, lower = study["ratios"], study["lower_bounds"]
    m = ratios.shape[1]
    ax = axes[0, 0]
    for k in range(m):
        ax.scatter(lower[:, k], ratios[:, k], s=3, color=f"C{k}", label=f"k = {k + 1}", rasterized=True)
    ax.plot([0, 1], [0, 1], color="k", linewidth=0.8, label="y = x (lower bound)")
    ax.axhline(1.0, color="k", linestyle="--", linewidth=0.8, label="y = 1 (upper bound)")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("lower bound 1/(1 + η λ_k(Λ_μ))")
    ax.set_ylabel("λ_k(Λ) / λ_k(Λ_μ)")
    ax.set_title("eigenvalue ratios against their bounds (between the lines)", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="lower right")

    ax = axes[0, 1]
    gap, bound_gap = 1.0 - ratios, 1.0 - lower
    floor = 1e-12
    for k in range(m):
        ax.scatter(
            np.maximum(bound_gap[:, k], floor),
            np.maximum(gap[:, k], floor),
            s=3,
            color=f"C{k}",
            label=f"k = {k + 1}",
            rasterized=True,
        )
    span = [max(min(bound_gap.min(), gap.min()), floor), 1.0]
    ax.plot(span, span, color="k", linewidth=0.8, label="y = x")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("1 − lower bound = η λ_k(Λ_μ) / (1 + η λ_k(Λ_μ))")
    ax.set_ylabel("1 − λ_k(Λ) / λ_k(Λ_μ)")
    ax.set_title("the same on log axes: 0 ≤ 1 − ratio ≤ 1 − bound (on or below y = x)", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="upper left")

    ax = axes[1, 0]
    eta, eta_bound = study["eta"], study["eta_bound"]
    bins = np.geomspace(min(eta.min(), eta_bound.min()), max(eta.max(), eta_bound.max()), 50)
    ax.hist(eta, bins=bins, color="C0", alpha=0.8, label="η = λ_max(W S⁻¹ Wᵀ)")
    ax.hist(eta_bound, bins=bins, histtype="step", color="C3", label="its bound σ_max(W)² / λ_min(S)")
    ax.axvline(
        statistics["eta_median"],
        color="k",
        linewidth=0.8,
        label=f"median η {format_statistic(statistics['eta_median'])}",
    )
    ax.axvline(
        statistics["eta_p95"],
        color="k",
        linestyle="--",
        linewidth=0.8,
        label=f"95th percentile {format_statistic(statistics['eta_p95'])}",
    )
    ax.set_xscale("log")
    ax.set_ylim(0, 1.6 * ax.get_ylim()[1])  # room for the legend
    ax.set_xlabel("η, 1/kg (1/(kg·m²) in rotation)")
    ax.set_ylabel("samples")
    ax.set_title("distribution of η", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="upper left")

    ax = axes[1, 1]
    kinds = [
        ("macro alone", "eigenvalues_macro", "C7"),
        ("micro alone", "eigenvalues_micro", "C1"),
        ("combined", "eigenvalues", "C0"),
    ]
    for j, (label, key, color) in enumerate(kinds):
        positions = np.arange(m) * (len(kinds) + 1) + j
        parts = ax.boxplot(
            [study[key][:, k] for k in range(m)],
            positions=positions,
            widths=0.8,
            whis=(5, 95),
            showfliers=False,
            patch_artist=True,
        )
        for box in parts["boxes"]:
            box.set_facecolor(color)
            box.set_alpha(0.7)
        ax.plot([], [], color=color, linewidth=6, alpha=0.7, label=label)
    ax.set_xticks(np.arange(m) * (len(kinds) + 1) + 1, [f"k = {k + 1}" for k in range(m)])
    ax.set_yscale("log")
    ax.set_ylabel("λ_k, kg (kg·m² in rotation)")
    ax.set_title("effective inertia (Fig. 3): box 25-75 %, whiskers 5-95 %", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="upper right")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=SMALL_SIZE)
    return figure


THEOREM1_SUMMARY_COLUMNS = [
    "model",
    "samples",
    "redrawn",
    "within bounds",
    "η median",
    "η 95th pct",
    "η max",
    "η bound median",
    "η bound 95th pct",
]
THEOREM1_DIRECTION_COLUMNS = [
    "model, k",
    "min ratio",
    "max ratio",
    "min bound",
    "within bounds",
    "macro λ_k(Λ_M)",
    "micro λ_k(Λ_μ)",
    "combined λ_k(Λ)",
]


def theorem1_summary_row(name: str, statistics: dict) -> list[str]:
    return [
        name,
        str(statistics["samples"]),
        str(statistics["rejected"]),
        format_share(statistics["within_bounds_share"]),
    ] + [
        format_statistic(statistics[key])
        for key in ("eta_median", "eta_p95", "eta_max", "eta_bound_median", "eta_bound_p95")
    ]


def theorem1_direction_row(name: str, direction: dict) -> list[str]:
    return [
        f"{name}, k = {direction['k']}",
        format_ratio(direction["ratio_min"]),
        format_ratio(direction["ratio_max"]),
        format_ratio(direction["lower_bound_min"]),
        format_share(direction["within_bounds_share"]),
    ] + [format_statistic(direction[key]) for key in ("macro_median", "micro_median", "combined_median")]


def theorem1_table_page(number: int, studies: dict[str, dict], out_dir: pathlib.Path) -> Figure:
    statistics = {name: theorem1_statistics(study) for name, study in studies.items()}
    figure = new_page(
        f"{number}  Theorem 1: statistics",
        subtitle=f"{out_dir / REDUNDANCY_DIR}/theorem1_statistics.json, theorem1_<model>.npz",
    )
    top = add_text_block(
        figure,
        wrap(
            "η = λ_max(W S⁻¹ Wᵀ) and its bound σ_max(W)²/λ_min(S) over the samples, 1/kg (1/(kg·m²) in rotation); "
            "redrawn: configurations rejected as near-singular (σ_min(J_μ) < "
            f"{MIN_SINGULAR_VALUE:g}); within bounds: the share of samples with (1 − {WITHIN_BOUNDS_RTOL:g})/"
            f"(1 + η λ_k(Λ_μ)) ≤ λ_k(Λ)/λ_k(Λ_μ) ≤ 1 + {WITHIN_BOUNDS_RTOL:g} for every k (a rounding tolerance, "
            "the eigenvalues taken from Λ⁻¹ and Λ_μ⁻¹ directly; Theorem 1 demands 100 %)."
        ),
    )
    rows = [theorem1_summary_row(name, s) for name, s in statistics.items()]
    height = 0.045 * (len(rows) + 1)
    add_table(
        figure,
        THEOREM1_SUMMARY_COLUMNS,
        rows,
        fontsize=SMALL_SIZE + 1,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[1.5, 0.8, 0.8, 1.1, 1.0, 1.0, 1.0, 1.25, 1.35],
    )
    top = top - height - 0.05
    top = add_text_block(
        figure,
        wrap(
            "Per eigenvalue k (largest first): the smallest and largest ratio λ_k(Λ)/λ_k(Λ_μ) and the smallest lower "
            "bound 1/(1 + η λ_k(Λ_μ)) over the samples, and the medians over the samples of the effective inertia λ_k "
            "of the macro alone (micro joints locked, Λ_M), the micro alone (macro joints locked, Λ_μ) and the "
            "combined system (Λ), kg. The planar model's rows [wz, vx, vy] mix kg·m² (rotation) and kg: "
            "its smallest eigenvalue is mostly rotational. There (k = 3) "
            "the lower bound is nearly attained (the points on y = x of the log plot): the micro's lightest direction "
            "and the direction of the macro's largest inverse inertia W S⁻¹ Wᵀ are both close to the rotation wz, "
            "and Weyl's inequality is an equality when the two top eigenvectors coincide."
        ),
        top=top,
    )
    rows = [theorem1_direction_row(name, d) for name, s in statistics.items() for d in s["directions"]]
    height = 0.04 * (len(rows) + 1)
    add_table(
        figure,
        THEOREM1_DIRECTION_COLUMNS,
        rows,
        fontsize=SMALL_SIZE + 1,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[1.9, 1.0, 1.0, 1.15, 1.05, 1.4, 1.4, 1.3],
    )
    return figure


def dextrous_pair(context: ReportContext, name: str) -> tuple[ScenarioRun, ScenarioRun]:
    """The scenario as is (shared with its own section) and with dextrous=null."""
    with_dextrous = context.run(name)
    without = context.run(
        name,
        [REDUNDANCY_WITHOUT_DEXTROUS],
        subdir=f"{REDUNDANCY_DIR}/{name}_dextrous_null",
        label=f"{name}, {REDUNDANCY_WITHOUT_DEXTROUS}",
    )
    return with_dextrous, without


def dextrous_comparison_metrics(with_dextrous: ScenarioRun, without: ScenarioRun) -> tuple[dict, dict]:
    """The REDUNDANCY_METRICS of both runs: metrics.json's, and for the run without a DextrousNullSpace
    the dextrous joint metrics measured over the dextrous run's joints and centre."""
    plant = with_dextrous.model.controller_plant
    joints = with_dextrous.model.dextrous.joint_indices
    lower, upper = plant.GetPositionLowerLimits()[joints], plant.GetPositionUpperLimits()[joints]
    measured = dextrous_joint_metrics(
        without.log, joints=joints, center=with_dextrous.model.dextrous.center, lower=lower, upper=upper
    )
    first = {key: with_dextrous.metrics[key] for key in REDUNDANCY_METRICS if key in with_dextrous.metrics}
    second = {
        key: without.metrics.get(key, measured.get(key))
        for key in REDUNDANCY_METRICS
        if key in without.metrics or key in measured
    }
    return first, second


def dextrous_joints_page(number: int, with_dextrous: ScenarioRun, without: ScenarioRun) -> Figure:
    dextrous = with_dextrous.model.dextrous
    plant = with_dextrous.model.controller_plant
    joints, center = dextrous.joint_indices, dextrous.center
    names, units = column_labels(with_dextrous, "q")
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    count = len(joints)
    ncols = 1 if count == 1 else 2 if count <= 4 else 3
    nrows = math.ceil(count / ncols)
    figure, axes = figure_page(
        f"{number}  {with_dextrous.scenario.name}: dextrous joints with and without eq. (11)-(13)",
        nrows=nrows,
        ncols=ncols,
        sharex=True,
        hspace=0.6,
        subtitle=(
            f"k_d {with_dextrous.scenario.dextrous.k_d:g}; dashed red: position limits; dotted black: the "
            "potential's centre c_i; grey: mid-range (when it differs from c_i)"
        ),
    )
    for i, ax in enumerate(axes.flat):
        if i >= count:
            ax.set_axis_off()
            continue
        j = joints[i]
        for run, color, label in ((with_dextrous, "C0", "dextrous"), (without, "C1", REDUNDANCY_WITHOUT_DEXTROUS)):
            ax.plot(run.log["time"], run.log["q"][:, j], color=color, linewidth=1.0, label=label)
        for limit in (lower[j], upper[j]):
            if np.isfinite(limit):
                ax.axhline(limit, color="C3", linestyle="--", linewidth=0.8)
        ax.axhline(center[i], color="k", linestyle=":", linewidth=1.0)
        middle = 0.5 * (lower[j] + upper[j])
        if np.isfinite(middle) and abs(middle - center[i]) > 1e-12:
            ax.axhline(middle, color="0.6", linestyle=":", linewidth=1.0)
        ax.set_title(
            f"{names[j]}: limits [{lower[j]:.4g}, {upper[j]:.4g}], centre {center[i]:.4g} {units[j]}",
            fontsize=SMALL_SIZE + 1,
        )
        ax.set_ylabel(f"q, {units[j]}", fontsize=SMALL_SIZE)
        ax.tick_params(labelsize=SMALL_SIZE)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(with_dextrous.log["time"][0], with_dextrous.log["time"][-1])
        if i == 0:
            ax.legend(fontsize=SMALL_SIZE, loc="best")
    for ax in axes[-1, :]:
        ax.set_xlabel("time, s", fontsize=SMALL_SIZE)
    return figure


REDUNDANCY_COLUMNS = [
    "metric",
    "dextrous: value",
    "readable",
    f"{REDUNDANCY_WITHOUT_DEXTROUS}: value",
    "readable",
    "meaning",
]


def dextrous_metric_rows(first: dict, second: dict) -> list[list[str]]:
    rows = []
    for key in REDUNDANCY_METRICS:
        if key not in first and key not in second:
            continue  # e.g. rotation_error_max where no rotation is controlled
        a, b = first.get(key), second.get(key)
        rows.append(
            [
                key,
                format_metric(a),
                readable_metric(key, a),
                format_metric(b),
                readable_metric(key, b),
                METRIC_UNITS[key][3],
            ]
        )
    return rows


def dextrous_error_page(number: int, with_dextrous: ScenarioRun, without: ScenarioRun) -> Figure:
    name = with_dextrous.scenario.name
    figure = new_page(
        f"{number}  {name}: effector error and metrics with and without eq. (11)-(13)",
        subtitle=f"{with_dextrous.out_dir}/ and {without.out_dir}/",
    )
    width = (MARGIN_RIGHT - MARGIN_LEFT - 0.08) / 2
    axes = [figure.add_axes((MARGIN_LEFT + 0.03 + i * (width + 0.06), 0.47, width, 0.36)) for i in range(2)]
    frames = with_dextrous.model.operational_frames
    rotation_controlled = any(np.any(frames.rows(k) < 3) for k in range(frames.num_frames))
    peaks = ([], [])
    for run, color, label in ((with_dextrous, "C0", "dextrous"), (without, "C1", REDUNDANCY_WITHOUT_DEXTROUS)):
        t = run.log["time"]
        errors = (
            np.max(motion_position_error(run), axis=1) * 1e3,
            np.max(run.log["rotation_error"], axis=1) * 1e3,
        )
        for ax, error, peak in zip(axes, errors, peaks):
            ax.plot(t, error, color=color, linewidth=1.0, label=label)
            peak.append(float(error.max()))
    for ax, peak in zip(axes, peaks):
        if min(peak) > 0 and max(peak) > 20 * min(peak):
            ax.set_yscale("log")  # errors orders of magnitude apart: both visible
    axes[0].set_ylabel("position error, mm")
    axes[0].set_title("position error norm in the motion directions", fontsize=BODY_SIZE)
    axes[1].set_ylabel("rotation error, mrad")
    axes[1].set_title(
        "orientation error angle |log(R_d R^T)|" + ("" if rotation_controlled else " (rotation not controlled)"),
        fontsize=BODY_SIZE,
    )
    for ax in axes:
        mark_key_poses(ax, with_dextrous.scenario)
        ax.set_xlabel("time, s")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=SMALL_SIZE, loc="best")
        ax.set_xlim(with_dextrous.log["time"][0], with_dextrous.log["time"][-1])
    first, second = dextrous_comparison_metrics(with_dextrous, without)
    rows = dextrous_metric_rows(first, second)
    height = 0.04 * (len(rows) + 1)
    add_table(
        figure,
        REDUNDANCY_COLUMNS,
        rows,
        fontsize=SMALL_SIZE,
        monospace_columns=(0, 1, 3),
        rect=(MARGIN_LEFT, 0.36 - height, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[2.1, 1.7, 0.9, 1.7, 0.9, 3.2],
    )
    add_text_block(
        figure,
        wrap(
            "Values as metrics.json stores them (SI units). Without a DextrousNullSpace the run's metrics.json has no "
            "dextrous_* metrics: they are measured here from its log over the dextrous run's joints and centre, with "
            "the formula of diagrams/run.py."
            + (
                ""
                if rotation_controlled
                else " The operational frames do not control rotation: "
                "there is no rotation_error_max, and the plotted angle is not a "
                "tracking error."
            ),
            fontsize=SMALL_SIZE,
        ),
        top=0.36 - height - 0.02,
        fontsize=SMALL_SIZE,
    )
    return figure


def redundancy_pages(context: ReportContext, number: int) -> Iterable[Figure]:
    names = dextrous_scenario_names(context)
    yield redundancy_intro_page(number, names)
    studies = theorem1_studies(context)
    for name, study in studies.items():
        yield theorem1_page(number, name, study)
    yield theorem1_table_page(number, studies, context.out_dir)
    for name in names:
        with_dextrous, without = dextrous_pair(context, name)
        yield dextrous_joints_page(number, with_dextrous, without)
        yield dextrous_error_page(number, with_dextrous, without)


def redundancy_sections(context: ReportContext) -> list[Section]:
    if not context.redundancy_study:
        return []
    return [
        Section(
            title="Redundancy and macro/micro manipulators",
            pages=redundancy_pages,
            summary=f"Theorem 1 over {REDUNDANCY_THEOREM1_SAMPLES} random configurations and mass distributions of "
            "each macro/micro model; dextrous coordination (eq. 11-13) on and off",
        )
    ]
