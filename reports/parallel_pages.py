"""The report's sections drawn on the engine's workers, one task per section, and merged in order.

Each worker rebuilds the report's context (the same options, the runs read from the folders
`simulate_planned_runs` filled), draws one section's pages into a PDF of its own with the running
footer's left part, and returns its bytes. This process draws the title page, joins the sections
in order (pypdf) and stamps every page number on top, so the PDF reads as the serial one does.
Used when the workers see this machine's files (a LocalCluster): the runs are read from there.
"""

import dataclasses
import io
import os
import pathlib
import secrets

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from opspace.reports.pages import FOOTER_Y, MARGIN_LEFT, MARGIN_RIGHT, PAGE_SIZE, SMALL_SIZE


@dataclasses.dataclass
class SectionTask:
    """What a worker needs to draw section `index` (number `index + 1`) of a report."""

    options: dict  # ReportContext's fields: out_dir, scenario_names, overrides, the study flags
    simulated: dict  # run key -> folder
    index: int
    footer: str


def shares_file_system(client) -> bool:
    """True for a client of a LocalCluster: its workers read this machine's run folders."""
    from distributed import LocalCluster

    return isinstance(getattr(client, "cluster", None), LocalCluster)


def draw_section(task: SectionTask) -> bytes:
    """On a worker: one section's pages as a PDF, each with the footer's left part."""
    from opspace.reports.report import SECTIONS, ReportContext

    context = ReportContext(**task.options)
    context._simulated.update(task.simulated)
    sections = [section for builder in SECTIONS for section in builder(context)]
    buffer = io.BytesIO()
    with PdfPages(buffer) as pdf:
        for figure in sections[task.index].pages(context, task.index + 1):
            figure.text(MARGIN_LEFT, FOOTER_Y, task.footer, fontsize=SMALL_SIZE, color="0.45")
            pdf.savefig(figure)
    return buffer.getvalue()


def _page_numbers(count: int) -> bytes:
    """`count` transparent pages holding only "page k", where stamp_footer puts it."""
    buffer = io.BytesIO()
    with PdfPages(buffer) as pdf:
        for number in range(1, count + 1):
            figure = Figure(figsize=PAGE_SIZE)
            figure.patch.set_visible(False)
            figure.text(MARGIN_RIGHT, FOOTER_Y, f"page {number}", fontsize=SMALL_SIZE, color="0.45", ha="right")
            pdf.savefig(figure, transparent=True)
    return buffer.getvalue()


def write_report_on_engine(
    context, sections, client, *, title: Figure, title_footer: str, target: pathlib.Path, metadata: dict
) -> int:
    """Draws every section on the client's workers and writes the joined PDF to `target`
    (atomically); returns its page count. A section's error propagates, and no PDF is written."""
    from pypdf import PdfReader, PdfWriter

    # The context's settings (not its caches): the worker's context lists the same sections.
    options = {
        field.name: getattr(context, field.name)
        for field in dataclasses.fields(context)
        if not field.name.startswith("_") and field.name != "progress"
    }
    tasks = [
        SectionTask(
            options=options, simulated=dict(context._simulated), index=i, footer=f"{title_footer} · {i + 1}. {s.title}"
        )
        for i, s in enumerate(sections)
    ]
    context.say(f"drawing {len(tasks)} sections on {len(client.nthreads())} workers")
    futures = client.map(draw_section, tasks, pure=False)
    buffer = io.BytesIO()
    with PdfPages(buffer) as pdf:
        title.text(MARGIN_LEFT, FOOTER_Y, title_footer, fontsize=SMALL_SIZE, color="0.45")
        pdf.savefig(title)
    parts = [buffer.getvalue()]
    for number, (future, section) in enumerate(zip(futures, sections), start=1):
        parts.append(future.result())  # raises the section's error
        context.say(f"section {number}: {section.title} drawn")
    writer = PdfWriter()
    for part in parts:
        for page in PdfReader(io.BytesIO(part)).pages:
            writer.add_page(page)
    numbers = PdfReader(io.BytesIO(_page_numbers(len(writer.pages)))).pages
    for page, number in zip(writer.pages, numbers):
        page.merge_page(number)
    writer.add_metadata({f"/{key}": str(value) for key, value in metadata.items() if key != "CreationDate"})
    temporary = target.with_name(f".{target.name}.{os.getpid()}-{secrets.token_hex(4)}.partial")
    try:
        with open(temporary, "wb") as file:
            writer.write(file)
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    return len(writer.pages)
