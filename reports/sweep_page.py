"""The report page of a sweep, `sweep_report.pdf`: distributions of its metrics and its worst cases.

Drawn from the sweep's saved results only (sweep.yaml and sweep.csv), so it can be redrawn from
any sweep folder: `python -m reports.sweep_page DIR`.
"""

from __future__ import annotations

import math
import os
import pathlib
import secrets
import sys

import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from opspace.diagrams.sweep import SWEEP_RESOLVED, SWEEP_TABLE, load_resolved_sweep, read_sweep_table
from opspace.reports.pages import (
    BODY_BOTTOM,
    BODY_TOP,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    SMALL_SIZE,
    add_table,
    add_text_block,
    figure_page,
    new_page,
    stamp_footer,
    wrap,
)

SWEEP_REPORT_FILE = "sweep_report.pdf"
# The metrics whose distributions are drawn, in this order, where the runs have them.
DISTRIBUTION_METRICS = (
    "position_error_max",
    "position_error_rms",
    "rotation_error_max",
    "force_error_rms",
    "torque_ratio_max",
    "joint_limit_margin_min",
    "dextrous_joint_margin_min",
    "force_error_max_after_settling",
    "dextrous_center_deviation_max",
    "effort_limited_fraction",
)
MAX_DISTRIBUTIONS = 6  # panels on the distributions page
MAX_FAILURE_ROWS = 18  # failed variations listed on their page


def worst_is_lowest(metric: str) -> bool:
    """Margins are worst at their smallest; errors, ratios and fractions at their largest."""
    return "margin" in metric


def varying_overrides(overrides: list[str], common: list[str]) -> list[str]:
    """The overrides of a variation beyond the spec's `overrides` for every variation."""
    return overrides[len(common) :] if overrides[: len(common)] == common else overrides


def worst_cases(rows: list[dict], metrics: list[str]) -> list[tuple[str, dict, float]]:
    """(metric, row, value) of the worst finished variation for each metric with a finite value."""
    found = []
    for metric in metrics:
        candidates = [(row[metric], row) for row in rows if row["status"] == "done" and math.isfinite(row[metric])]
        if not candidates:
            continue
        pick = min if worst_is_lowest(metric) else max
        value, row = pick(candidates, key=lambda item: item[0])
        found.append((metric, row, value))
    return found


def _display(metric: str):
    from opspace.reports.report import METRIC_UNITS

    if metric in METRIC_UNITS:
        _, scale, unit, meaning = METRIC_UNITS[metric]
        return scale, unit, meaning
    return 1.0, "", metric


def sweep_pages(out_dir: pathlib.Path) -> list[Figure]:
    """The pages of a sweep folder's report: distributions, worst cases, failures (if any)."""
    resolved = load_resolved_sweep(out_dir / SWEEP_RESOLVED)
    rows = read_sweep_table(out_dir / SWEEP_TABLE)
    spec = resolved.spec
    done = [row for row in rows if row["status"] == "done"]
    failed = [row for row in rows if row["status"] != "done"]
    available = [
        metric
        for metric in DISTRIBUTION_METRICS
        if metric in (rows[0] if rows else {}) and any(math.isfinite(row[metric]) for row in done)
    ]
    title = f"Sweep {spec.name}"
    pages = []

    # Page 1: what was swept and the distributions.
    # Metrics that vary first: a metric equal in every run has no distribution to show.
    varying = [m for m in available if len({row[m] for row in done if math.isfinite(row[m])}) > 1]
    shown = (varying + [m for m in available if m not in varying])[:MAX_DISTRIBUTIONS]
    ncols = 3 if len(shown) > 4 else max(1, min(2, len(shown)))
    nrows = max(1, math.ceil(len(shown) / ncols))
    figure, axes = figure_page(
        title,
        nrows=nrows,
        ncols=ncols,
        subtitle=f"{len(rows)} variations: {len(done)} done, {len(failed)} failed",
        top=BODY_TOP - 0.12,
        hspace=0.55,
    )
    lines = wrap(spec.description, fontsize=SMALL_SIZE) if spec.description else []
    lines.append("base: " + ", ".join(pathlib.Path(s).name for s in spec.scenarios))
    varied = [axis.key or "; ".join(s.split("=", 1)[0] for s in axis.settings[0]) for axis in spec.grid]
    if spec.draws is not None:
        varied += [
            f"{p.key} ({p.distribution} ±{p.spread:g}{' rel.' if p.relative else ''})" for p in spec.draws.parameters
        ]
        lines.append(f"{spec.draws.count} draws per grid point, seed {spec.draws.seed}")
    lines.append("varied: " + (", ".join(varied) if varied else "nothing"))
    add_text_block(figure, lines, top=BODY_TOP, fontsize=SMALL_SIZE)
    for index, ax in enumerate(axes.flat):
        if index >= len(shown):
            ax.set_axis_off()
            continue
        metric = shown[index]
        scale, unit, meaning = _display(metric)
        values = np.array([row[metric] for row in done if math.isfinite(row[metric])]) * scale
        bins = int(np.clip(len(values) // 3, 5, 20))
        ax.hist(values, bins=bins, color="C0", alpha=0.75)
        ax.plot(values, np.zeros_like(values), "|", color="k", markersize=10)
        worst = values.min() if worst_is_lowest(metric) else values.max()
        ax.axvline(worst, color="C3", linestyle="--", linewidth=1.0, label=f"worst {worst:.4g} {unit}")
        ax.set_title(f"{metric} ({unit})" if unit else metric, fontsize=SMALL_SIZE + 1)
        ax.set_xlabel(meaning, fontsize=SMALL_SIZE)
        ax.set_ylabel("variations", fontsize=SMALL_SIZE)
        ax.tick_params(labelsize=SMALL_SIZE)
        ax.ticklabel_format(axis="x", useOffset=False)
        ax.locator_params(axis="x", nbins=4)
        ax.legend(fontsize=SMALL_SIZE, loc="upper right")
    if not shown:
        figure.text(0.5, 0.5, "no finished variation", ha="center", fontsize=14, color="0.4")
    pages.append(figure)

    # Page 2: the worst case of every metric, with its settings.
    figure = new_page(f"{title}: worst cases", subtitle="the finished variation with the worst value of each metric")
    cases = worst_cases(done, available)
    table_rows = []
    for metric, row, value in cases:
        scale, unit, _ = _display(metric)
        settings = "; ".join(varying_overrides(row["overrides"], spec.overrides)) or "(base)"
        table_rows.append([metric, f"{value * scale:.4g} {unit}".strip(), row["id"], settings[:110]])
    height = min(BODY_TOP - BODY_BOTTOM - 0.1, 0.05 * (len(table_rows) + 1))
    add_table(
        figure,
        ["metric", "worst", "variation", "its settings (beyond the common overrides)"],
        table_rows,
        rect=(MARGIN_LEFT, BODY_TOP - height, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[2.2, 1.2, 0.9, 7.5],
        fontsize=SMALL_SIZE,
        monospace_columns=(2, 3),
    )
    notes = ["common overrides: " + ("; ".join(spec.overrides) or "none"), f"every row of {SWEEP_TABLE}: {out_dir}"]
    add_text_block(figure, notes, top=BODY_TOP - height - 0.04, fontsize=SMALL_SIZE)
    pages.append(figure)

    # Page 3: the failures, each with its one-line error.
    if failed:
        figure = new_page(f"{title}: failed variations", subtitle=f"{len(failed)} failed; the others were kept")
        listed = failed[:MAX_FAILURE_ROWS]
        failure_rows = [[row["id"], row["error"][:150]] for row in listed]
        height = min(BODY_TOP - BODY_BOTTOM - 0.1, 0.04 * (len(failure_rows) + 1))
        add_table(
            figure,
            ["variation", "error"],
            failure_rows,
            rect=(MARGIN_LEFT, BODY_TOP - height, MARGIN_RIGHT - MARGIN_LEFT, height),
            column_widths=[1.0, 11.0],
            fontsize=SMALL_SIZE,
            monospace_columns=(0,),
        )
        if len(failed) > len(listed):
            add_text_block(figure, [f"and {len(failed) - len(listed)} more (sweep.csv)"], top=BODY_TOP - height - 0.03)
        pages.append(figure)
    return pages


def write_sweep_report(out_dir: str | os.PathLike) -> pathlib.Path:
    """Writes `out_dir/sweep_report.pdf` from its sweep.yaml and sweep.csv; returns its path."""
    out_dir = pathlib.Path(out_dir)
    pages = sweep_pages(out_dir)
    name = load_resolved_sweep(out_dir / SWEEP_RESOLVED).spec.name
    target = out_dir / SWEEP_REPORT_FILE
    temporary = out_dir / f".{SWEEP_REPORT_FILE}.{os.getpid()}-{secrets.token_hex(4)}.partial"
    try:
        with PdfPages(temporary, metadata={"Title": f"Sweep {name}", "Author": "opspace"}) as pdf:
            for number, page in enumerate(pages, start=1):
                stamp_footer(page, left=f"opspace sweep · {name}", page_number=number)
                pdf.savefig(page)
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    return target


if __name__ == "__main__":
    print(f"wrote {write_sweep_report(sys.argv[1])}")
