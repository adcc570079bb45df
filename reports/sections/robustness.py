"""Robustness: model errors, unknown payloads and sensor noise (reports/robustness_study.py)."""

from __future__ import annotations

from opspace.reports import robustness_study
from opspace.reports.context import ReportContext, Section


def robustness_sections(context: ReportContext) -> list[Section]:
    if not context.robustness_study or not robustness_study.applies(context):
        return []
    return [
        Section(
            title="Robustness",
            pages=robustness_study.robustness_pages,
            summary="seeded ±20 % model errors, unknown payloads with and without integral action, sensor noise",
        )
    ]
