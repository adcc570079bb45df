"""Singularities and contact loss: where the singularity bound acts over random configurations
(reports/singularity_study.py computes the table), and the force loop's speed guard."""

from __future__ import annotations

from collections.abc import Iterable

from matplotlib.figure import Figure

from opspace.reports.context import ReportContext, Section
from opspace.reports.pages import table_page, wrap
from opspace.reports.singularity_study import (
    CONTACT_LOSS_COLUMNS,
    CONTACT_LOSS_WIDTHS,
    SINGULARITY_TABLE_COLUMNS,
    SINGULARITY_TABLE_WIDTHS,
    available_arms,
    contact_loss_rows,
    load_studies,
    save_studies,
    singularity_study,
    singularity_table_rows,
)

SINGULARITY_TITLE = "Singularities and contact loss"
SINGULARITY_DIR = "singularity"
SINGULARITY_SAMPLES = 2000
# (label, scenario, overrides) of the contact-loss table; each needs its scenario in the report.
CONTACT_LOSS_RUNS = (
    ("puma_surface_force", "puma_surface_force", ()),
    (
        "table 5 cm lower",
        "puma_surface_force",
        ("duration=1.0", "directives[1].add_weld.X_PC.translation=[0.6,-0.15,0.35]"),
    ),
    (
        "table removed, 40 N",
        "puma_surface_force",
        ("duration=0.9", "directives=[]", "forces[0].setpoints[1].wrench=[0,0,0,0,0,-40.0]"),
    ),
    ("puma_surface_drop", "puma_surface_drop", ()),
    ("puma_surface_drop, no guard", "puma_surface_drop", ("servo.force_speed_limit=.inf",)),
)


def contact_loss_runs(context: ReportContext) -> list[tuple[str, dict, float]]:
    """(label, metrics, force_speed_limit) of the contact-loss runs whose scenario the report
    covers (the singularity and robustness sections share them through the run cache)."""
    rows = []
    for label, name, overrides in CONTACT_LOSS_RUNS:
        if name not in context.scenario_names:
            continue
        subdir = f"{SINGULARITY_DIR}/{label.replace(' ', '_').replace(',', '')}" if overrides else None
        run = context.run(name, overrides, subdir=subdir, label=label)
        rows.append((label, run.metrics, run.scenario.servo.force_speed_limit))
    return rows


def singularity_pages(context: ReportContext, number: int) -> Iterable[Figure]:
    folder = context.out_dir / SINGULARITY_DIR
    context.say(f"singularity study: {SINGULARITY_SAMPLES} configurations per arm -> {folder}")
    arms = available_arms()
    save_studies(
        {
            name: singularity_study(robot=robot, frame=frame, samples=SINGULARITY_SAMPLES, seed=0)
            for name, (robot, frame) in arms.items()
        },
        folder,
    )
    yield table_page(
        f"{number}  The singularity bound over random configurations",
        SINGULARITY_TABLE_COLUMNS,
        singularity_table_rows(load_studies(folder)),
        subtitle=f"{folder}/singularity_<k>.npz",
        column_widths=SINGULARITY_TABLE_WIDTHS,
        intro=wrap(
            "The estimator scales the rotational rows of J by the arm's characteristic length L (the length of "
            "its kinematic chain to the operational point), so that Λ_s⁻¹ = D J A⁻¹ Jᵀ D is in 1/kg in every "
            "direction, and bounds Λ_s's eigenvalues (effective masses) by M_max = moving mass / 0.02². Λ is "
            "exact wherever no effective mass exceeds M_max; within that neighbourhood of a singularity it is "
            "clipped, continuously. Configurations are uniform within the joint limits (±π where a joint has "
            "none); 'old bound': where an eigenvalue of the unscaled Λ (kg and kg·m² mixed) exceeded 500, the "
            "former bound. Changes "
            "are relative, in the scaled single-unit norm, over the configurations where the bound acts: there "
            "the exact Λ has an effective mass far above M_max, which the bound removes, so the change is large "
            "by design, and confined to those few configurations. 'eff. mass': the median, over those "
            "configurations, of the largest effective mass of the exact Λ_s."
        ),
    )
    names = context.scenario_names
    if "puma_surface_drop" not in names:
        return
    rows = contact_loss_runs(context)
    yield table_page(
        f"{number}  Contact lost under force control",
        CONTACT_LOSS_COLUMNS,
        contact_loss_rows(rows),
        column_widths=CONTACT_LOSS_WIDTHS,
        subtitle=f"{context.out_dir}/<scenario>/metrics.json, {context.out_dir / SINGULARITY_DIR}/<variant>/",
        intro=wrap(
            "The force loop of puma_surface_force (10 N along z) when the surface is not where it expects it: the"
            " table 5 cm lower, the table removed with a 40 N set-point, and puma_surface_drop, where the tip "
            "slides over the edge of its table onto one 5 cm lower. Where contact is lost (measured force below "
            "half the set-point) and the force loop would drive the tip faster than servo.force_speed_limit, the "
            "force-controlled translation is velocity controlled at that limit (status bit 3, 'contact lost'), so"
            " the tip follows the missing surface at no more than the limit and meets it with an impact bounded "
            "by that speed. 'no guard': the limit set to infinity, as before the guard existed."
        ),
    )


def singularity_sections(context: ReportContext) -> list[Section]:
    if not context.singularity_study:
        return []
    return [
        Section(
            title=SINGULARITY_TITLE,
            pages=singularity_pages,
            summary="where the singularity bound acts on random configurations; the force loop's speed guard",
        )
    ]
