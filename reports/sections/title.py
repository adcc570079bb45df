"""The report's title page: what was run, where, on what."""

from __future__ import annotations

import importlib.metadata
import os
import pathlib
import platform
import subprocess

import numpy as np
from matplotlib.figure import Figure

from opspace.reports.context import ReportContext, Section
from opspace.reports.pages import BODY_SIZE, PAGE_SIZE, SMALL_SIZE, add_text_block, line_width, wrap

REPORT_TITLE = "opspace — operational-space control in Drake"
PAPER = (
    'O. Khatib, "Dynamic control of multi-structure robot systems at the manipulation object level", '
    "Current Advances in Mechanical Design & Production, Fourth Cairo University MDP Conference, 1988."
)


def _distribution_version(name: str, module_name: str | None = None) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        pass
    try:
        module = __import__(module_name or name)
    except ImportError:
        return "not installed"
    return str(getattr(module, "__version__", "unknown"))


def versions() -> dict[str, str]:
    """Versions of opspace and what it runs on."""
    import matplotlib

    result = {
        "opspace": _distribution_version("opspace"),
        "drake": _distribution_version("drake", "pydrake"),
        "numpy": np.__version__,
    }
    try:
        import osqp
    except ImportError:
        pass
    else:
        result["osqp"] = str(getattr(osqp, "__version__", None) or _distribution_version("osqp"))
    result["matplotlib"] = matplotlib.__version__
    result["Python"] = platform.python_version()
    return result


def git_commit(root: pathlib.Path | None = None) -> str:
    """`git rev-parse --short HEAD` of the checkout holding opspace (+dirty), or "unknown"."""
    root = (root or pathlib.Path(__file__).resolve().parents[2]).resolve()

    def git(*args) -> str:
        completed = subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10, check=True
        )
        return completed.stdout.strip()

    try:
        if pathlib.Path(git("rev-parse", "--show-toplevel")).resolve() != root:
            return "unknown"  # installed inside some other repository, not an opspace checkout
        commit = git("rev-parse", "--short", "HEAD")
        dirty = bool(git("status", "--porcelain"))
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return commit + ("+dirty" if dirty else "")


def machine() -> str:
    return f"{platform.platform()} ({platform.machine()}, {os.cpu_count()} CPUs)"


def title_page(context: ReportContext, sections: list[Section], *, date: str) -> Figure:
    figure = Figure(figsize=PAGE_SIZE)
    figure.text(0.5, 0.82, REPORT_TITLE, fontsize=24, fontweight="bold", ha="center")
    figure.text(
        0.5,
        0.77,
        "Khatib's operational-space formulation: unified motion and force control, two-level architecture",
        fontsize=12,
        ha="center",
        color="0.3",
    )
    for i, line in enumerate(wrap(PAPER, line_width(SMALL_SIZE, span=0.8))):
        figure.text(0.5, 0.735 - 0.02 * i, line, fontsize=SMALL_SIZE, ha="center", color="0.4")
    lines = [f"date: {date}", f"git commit: {git_commit()}", f"machine: {machine()}"]
    lines.append("versions: " + ", ".join(f"{name} {version}" for name, version in versions().items()))
    if context.overrides:
        lines.append("overrides on every run: " + ", ".join(context.overrides))
    lines.append(f"outputs: {context.out_dir}")
    top = add_text_block(figure, lines, top=0.66, left=0.12)
    # The sections in two columns (titles only), so that the list fits however many there are.
    entries = [f"{i}.  {section.title}" for i, section in enumerate(sections, start=1)]
    half = (len(entries) + 1) // 2
    figure.text(0.12, top - 0.04, "Sections", fontsize=BODY_SIZE, fontweight="bold", va="top")
    for column, chunk in enumerate((entries[:half], entries[half:])):
        add_text_block(figure, chunk, top=top - 0.075, left=0.12 + 0.40 * column, fontsize=SMALL_SIZE)
    return figure
