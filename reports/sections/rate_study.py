"""The two-level architecture (Fig. 2): tracking against the dynamic-parameter (estimator) rate."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from matplotlib.figure import Figure

from opspace.reports.context import ReportContext, Section
from opspace.reports.pages import (
    BODY_BOTTOM,
    BODY_SIZE,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    SMALL_SIZE,
    add_table,
    add_text_block,
    new_page,
    wrap,
)
from opspace.reports.sections.common import motion_position_error, readable_metric

# The two-level architecture study: puma_free_motion at a fixed servo rate, estimator rates below.
RATE_STUDY_SCENARIO = "puma_free_motion"
RATE_STUDY_SERVO_RATE = 1000.0  # Hz
RATE_STUDY_ESTIMATOR_RATES = (1000.0, 200.0, 50.0, 10.0)  # Hz
RATE_STUDY_METRICS = (
    "position_error_rms",
    "position_error_max",
    "rotation_error_max",
    "torque_ratio_max",
    "real_time_factor",
)


def rate_study_runs(context: ReportContext) -> list[tuple[str, list[str], str]]:
    """(scenario, overrides, subdir) of the study's runs."""
    return [
        (
            RATE_STUDY_SCENARIO,
            [f"servo.rate={RATE_STUDY_SERVO_RATE:g}", f"estimator.rate={rate:g}"],
            f"two_level/estimator_rate_{rate:g}",
        )
        for rate in RATE_STUDY_ESTIMATOR_RATES
    ]


def rate_study_pages(context: ReportContext, number: int) -> Iterable[Figure]:
    runs = [
        (rate, context.run(scenario, overrides, subdir=subdir, label=f"estimator.rate={rate:g}"))
        for rate, (scenario, overrides, subdir) in zip(RATE_STUDY_ESTIMATOR_RATES, rate_study_runs(context))
    ]
    figure = new_page(
        f"{number}  Two-level architecture: tracking against the dynamic-parameter rate",
        subtitle=f"{RATE_STUDY_SCENARIO} with the servo level at {RATE_STUDY_SERVO_RATE:g} Hz",
    )
    intro = wrap(
        "Fig. 2 of the paper splits the controller into a low-rate dynamic-parameter evaluation level "
        "(here the estimator: Λ, J̄, N_T, p evaluated at the current configuration and held) and a high-rate "
        "servo level that computes the command from the held coefficients. The same large-range free motion is "
        "run with the estimator at each rate below while the servo stays at the rate above; kinematics (J, J̇v) "
        "and the bias term b(q, v) are evaluated at the servo rate in every run. Outputs: "
        f"{context.out_dir / 'two_level'}/estimator_rate_<rate>/."
    )
    top = add_text_block(figure, intro)
    columns = [
        "estimator rate",
        "position_error_rms",
        "position_error_max",
        "rotation_error_max",
        "torque_ratio_max",
        "real_time_factor",
    ]
    rows = []
    for rate, run in runs:
        rows.append([f"{rate:g} Hz"] + [readable_metric(name, run.metrics[name]) for name in RATE_STUDY_METRICS])
    height = 0.045 * (len(rows) + 1)
    add_table(
        figure,
        columns,
        rows,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        fontsize=BODY_SIZE,
    )
    plot_top = top - height - 0.08
    axes = figure.add_axes(
        (MARGIN_LEFT + 0.03, BODY_BOTTOM + 0.04, MARGIN_RIGHT - MARGIN_LEFT - 0.03, plot_top - BODY_BOTTOM - 0.04)
    )
    peaks = []
    for i, (rate, run) in enumerate(runs):
        error = np.max(motion_position_error(run), axis=1) * 1e3
        peaks.append(error.max())
        axes.plot(run.log["time"], error, linewidth=1.0, color=f"C{i}", label=f"estimator {rate:g} Hz")
    positive = [p for p in peaks if p > 0]
    if positive and max(positive) > 20 * min(positive):
        axes.set_yscale("log")
    axes.set_xlabel("time, s")
    axes.set_ylabel("position error, mm")
    axes.set_title("position error norm in the motion directions (worst frame)", fontsize=BODY_SIZE)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=SMALL_SIZE)
    yield figure


def rate_study_sections(context: ReportContext) -> list[Section]:
    if not context.rate_study:
        return []
    return [
        Section(
            title="Two-level architecture",
            pages=rate_study_pages,
            summary=f"{RATE_STUDY_SCENARIO}: tracking error against the estimator rate at a "
            f"{RATE_STUDY_SERVO_RATE:g} Hz servo",
        )
    ]
