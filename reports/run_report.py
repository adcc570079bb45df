"""`opspace report RUN_DIR...`: a PDF of runs a user made, their own robots included.

Every page is drawn from the three files a run folder holds, `scenario.yaml`, `log.npz` and
`metrics.json` (`reports.runs.read_run`), with the same page functions as the built-in report's
scenario sections (`reports.sections.scenario.run_pages`): overview and block diagram, tracking
(the desired against the actual path), joint positions, joint torques, metrics. What needs the
controller's model (limits, the singularity bound, the block diagram) is derived from the saved
scenario; where the robots' files named there can no longer be loaded, the pages say so and draw
the rest from the log, which names the joints and their units itself.
"""

from __future__ import annotations

import os
import pathlib
import secrets
from collections.abc import Sequence

from matplotlib.backends.backend_pdf import PdfPages

from opspace.reports.pages import stamp_footer
from opspace.reports.runs import read_run
from opspace.reports.sections.scenario import run_pages

RUN_REPORT_FILE = "opspace_runs_report.pdf"


def build_run_report(*, run_dirs: Sequence[pathlib.Path], out_dir: pathlib.Path) -> pathlib.Path:
    """Writes `out_dir/opspace_runs_report.pdf` from the run folders; returns its path.

    Every folder is read (and checked) before a page is drawn; the PDF is written beside its
    final name and renamed over it only once complete.

    Raises:
        ValueError: a folder that is not a complete run (naming it and the missing file).
    """
    if not run_dirs:
        raise ValueError("report: give at least one run folder")
    runs = [read_run(pathlib.Path(folder)) for folder in run_dirs]
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / RUN_REPORT_FILE
    temporary = out_dir / f".{RUN_REPORT_FILE}.{os.getpid()}-{secrets.token_hex(4)}.partial"
    page_number = 0
    try:
        with PdfPages(temporary, metadata={"Title": "opspace: runs"}) as pdf:
            for number, run in enumerate(runs, start=1):
                for figure in run_pages(run, number, report_dir=out_dir):
                    page_number += 1
                    stamp_footer(figure, left=f"opspace runs · {run.label}", page_number=page_number)
                    pdf.savefig(figure)
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)
    return target
