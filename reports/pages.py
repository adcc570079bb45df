"""Page layout of the PDF report: every page is a matplotlib Figure of the same size.

A section builds its pages with these helpers and hands back Figures; the writer stamps the
running footer (section and page number) when it saves them. The helpers draw with matplotlib
only (no LaTeX, no mathtext): the report must render wherever matplotlib does.
"""

from __future__ import annotations

import functools
import re
import textwrap

import numpy as np
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties

# A4 landscape, inches: wide enough for time plots and for a block diagram drawn left to right.
PAGE_SIZE = (11.69, 8.27)
# Page regions in figure coordinates (0..1): the title band at the top, the footer band below.
MARGIN_LEFT = 0.06
MARGIN_RIGHT = 0.96
TITLE_Y = 0.94
BODY_TOP = 0.87
BODY_BOTTOM = 0.07
FOOTER_Y = 0.025

TITLE_SIZE = 16
BODY_SIZE = 10
SMALL_SIZE = 8


def new_page(title: str, *, subtitle: str = "") -> Figure:
    """An empty page with its title (and an optional grey subtitle line) at the top."""
    figure = Figure(figsize=PAGE_SIZE)
    figure.text(MARGIN_LEFT, TITLE_Y, title, fontsize=TITLE_SIZE, fontweight="bold", va="baseline")
    if subtitle:
        figure.text(MARGIN_LEFT, TITLE_Y - 0.035, subtitle, fontsize=BODY_SIZE, color="0.35", va="baseline")
    return figure


def line_width(fontsize: float = BODY_SIZE, *, span: float = MARGIN_RIGHT - MARGIN_LEFT) -> int:
    """How many characters of body text fit across `span` (figure fraction) at `fontsize` points."""
    average_character = 0.53 * fontsize  # points; DejaVu Sans, mixed prose
    return int(span * PAGE_SIZE[0] * 72.0 / average_character)


def wrap(text: str, width: int | None = None, *, fontsize: float = BODY_SIZE, indent: str = "") -> list[str]:
    """Lines of `text` wrapped to `width` characters (default: the page's width at `fontsize`).

    Newlines start new paragraphs; blank lines are kept; `indent` starts each continuation line.
    """
    width = width or line_width(fontsize)
    lines = []
    for paragraph in text.split("\n"):
        lines.extend(textwrap.wrap(paragraph, width, subsequent_indent=indent) or [""])
    return lines


def add_text_block(
    figure: Figure,
    lines: list[str],
    *,
    top: float = BODY_TOP,
    left: float = MARGIN_LEFT,
    fontsize: float = BODY_SIZE,
    family: str = "sans-serif",
    line_spacing: float = 1.45,
) -> float:
    """Writes `lines` downward from `top`; returns the figure y just below the last line."""
    step = fontsize * line_spacing / 72.0 / figure.get_figheight()
    y = top
    for line in lines:
        if line:
            figure.text(left, y, line, fontsize=fontsize, family=family, va="top")
        y -= step
    return y


def text_page(title: str, lines: list[str], *, subtitle: str = "", fontsize: float = BODY_SIZE) -> Figure:
    """A page of text lines (wrap long paragraphs with `wrap` first)."""
    figure = new_page(title, subtitle=subtitle)
    add_text_block(figure, lines, fontsize=fontsize)
    return figure


TABLE_MIN_FONT_SIZE = 5.0  # points: a table shrinks to this at most to fit its cells
TABLE_LINE_SPACING = 1.3  # line height / font size inside a cell
TABLE_CELL_PAD = 0.005  # figure fraction of horizontal padding on each side of a cell's text
TEXT_MEASURE_DPI = 100.0
TEXT_WIDTH_MARGIN = 1.04  # hinting at other resolutions, rounding
_TEXT_MEASURE = None


@functools.lru_cache(maxsize=65536)
def text_width(text: str, *, fontsize: float, family: str = "sans-serif", weight: str = "normal") -> float:
    """The width of one line of `text` in points, as matplotlib lays it out, with a margin: Agg's
    metrics at 100 dpi (matplotlib's default), whose hinting makes text up to about 2 % wider than
    its size in points; the PDF backend uses the same fonts unhinted. Cached: tables measure the
    same prefixes again while they wrap."""
    global _TEXT_MEASURE
    if _TEXT_MEASURE is None:
        from matplotlib.backends.backend_agg import RendererAgg

        _TEXT_MEASURE = RendererAgg(10, 10, TEXT_MEASURE_DPI)
    properties = FontProperties(family=family, size=fontsize, weight=weight)
    pixels = _TEXT_MEASURE.get_text_width_height_descent(text, properties, ismath=False)[0]
    return TEXT_WIDTH_MARGIN * pixels * 72.0 / TEXT_MEASURE_DPI


def fit_lines(text: str, width: float, **font) -> list[str]:
    """`text` broken into lines no wider than `width` points: at spaces, else after `_`, `/`, `,`
    or `-`, else between characters. A line that fits is kept whole."""
    lines = []
    for paragraph in text.split("\n"):
        current = ""
        for piece in re.findall(r"[^\s_/,-]*[_/,-]*\s*", paragraph):
            if not piece:
                continue
            if text_width((current + piece).rstrip(), **font) <= width:
                current += piece
                continue
            if current:
                lines.append(current.rstrip())
                current = ""
            while text_width(piece.rstrip(), **font) > width and len(piece.rstrip()) > 1:
                cut = len(piece)
                while cut > 1 and text_width(piece[:cut], **font) > width:
                    cut -= 1
                lines.append(piece[:cut])
                piece = piece[cut:]
            current = piece
        lines.append(current.rstrip())
    return lines


def table_cells(columns, rows, available, *, fontsize: float, monospace_columns=(), unbroken: bool = True):
    """(cells, lines per row) of a table whose column c leaves `available[c]` points for text,
    header first: prose wrapped to its column; None where a header or monospace cell, which stay
    unbroken (unless not `unbroken`), is too wide."""
    cells, counts = [], []
    for r, row in enumerate([list(columns), *rows]):
        wrapped = []
        for c, text in enumerate(row):
            text = str(text)
            if r == 0:
                font = {"fontsize": fontsize, "weight": "bold"}
            else:
                font = {"fontsize": fontsize, "family": "monospace" if c in monospace_columns else "sans-serif"}
            if (r == 0 or c in monospace_columns) and unbroken:
                if any(text_width(line, **font) > available[c] for line in text.split("\n")):
                    return None
                wrapped.append(text)
            else:
                wrapped.append("\n".join(fit_lines(text, available[c], **font)))
        cells.append(wrapped)
        counts.append(max(cell.count("\n") + 1 for cell in wrapped))
    return cells, counts


def table_points(counts: list[int], fontsize: float) -> float:
    """The height, in points, that rows of `counts` lines need at `fontsize`."""
    return sum(counts) * fontsize * TABLE_LINE_SPACING + len(counts) * 0.5 * fontsize


def add_table(
    figure: Figure,
    columns: list[str],
    rows: list[list[str]],
    *,
    rect: tuple[float, float, float, float],
    column_widths: list[float] | None = None,
    fontsize: float = BODY_SIZE,
    monospace_columns: tuple[int, ...] = (),
):
    """Draws a table of strings into `rect` (left, bottom, width, height in figure coordinates).

    The header row is bold on grey. Body cells of `monospace_columns` (identifiers, exact
    numbers) are set in a monospace font, as code is: no ligatures, digits aligned. Nothing is
    clipped: the font shrinks (down to TABLE_MIN_FONT_SIZE) until every header and monospace cell
    fits its column unbroken and the lines of every row fit `rect`; other cells wrap within
    their column (at spaces, else after `_` or `/`), and each row is as tall as its most lines.
    Returns the matplotlib Table; it draws its cells row by row, a wrapped cell as one Text of
    several lines.
    """
    axes = figure.add_axes(rect)
    axes.set_axis_off()
    if column_widths is None:
        column_widths = [1.0 / len(columns)] * len(columns)
    total = float(sum(column_widths))
    widths = [w / total for w in column_widths]
    body = [list(row) for row in rows] or [[""] * len(columns)]
    width_points = rect[2] * figure.get_figwidth() * 72.0
    height_points = rect[3] * figure.get_figheight() * 72.0
    pad_points = TABLE_CELL_PAD * figure.get_figwidth() * 72.0
    available = [w * width_points - 2 * pad_points - 1.0 for w in widths]  # 1 pt for rounding

    def layout(size: float):
        """The cells' lines at `size` points, or None where a cell or the rows do not fit."""
        fitted = table_cells(columns, body, available, fontsize=size, monospace_columns=monospace_columns)
        if fitted is None or table_points(fitted[1], size) > height_points:
            return None
        return fitted

    size = float(fontsize)
    fitted = layout(size)
    while fitted is None and size > TABLE_MIN_FONT_SIZE:
        size = max(size - 0.25, TABLE_MIN_FONT_SIZE)
        fitted = layout(size)
    if fitted is None:  # as good as it gets: the smallest font, every cell wrapped to its column
        fitted = table_cells(
            columns, body, available, fontsize=size, monospace_columns=monospace_columns, unbroken=False
        )
    cells, counts = fitted
    table = axes.table(
        cellText=cells[1:],
        colLabels=cells[0],
        colWidths=widths,
        loc="upper center",
        cellLoc="left",
        colLoc="left",
    )
    table.auto_set_font_size(False)
    table.set_fontsize(size)
    unit = 1.0 / sum(counts)  # the rows fill `rect`, each in proportion to its lines
    for (row, column), cell in table.get_celld().items():
        cell.set_height(unit * counts[row])
        cell.PAD = TABLE_CELL_PAD * figure.get_figwidth() / (widths[column] * rect[2] * figure.get_figwidth())
        cell.get_text().set_linespacing(TABLE_LINE_SPACING * 0.85)
        if row == 0:
            cell.set_facecolor("0.88")
            cell.get_text().set_fontweight("bold")
        elif column in monospace_columns:
            cell.get_text().set_family("monospace")
    return table


def table_height(columns, rows, column_widths=None, monospace_columns=(), *, fontsize: float = BODY_SIZE) -> float:
    """The figure height a table across the page needs at `fontsize`, its prose wrapped."""
    widths = column_widths or [1.0] * len(columns)
    span = (MARGIN_RIGHT - MARGIN_LEFT) * PAGE_SIZE[0] * 72.0
    pad = 2 * TABLE_CELL_PAD * PAGE_SIZE[0] * 72.0 + 1.0
    available = [w / sum(widths) * span - pad for w in widths]
    fitted = table_cells(columns, rows, available, fontsize=fontsize, monospace_columns=monospace_columns)
    counts = fitted[1] if fitted is not None else [1] * (len(rows) + 1)
    return 1.15 * table_points(counts, fontsize) / 72.0 / PAGE_SIZE[1]


def table_page(
    title: str,
    columns: list[str],
    rows: list[list[str]],
    *,
    subtitle: str = "",
    intro: list[str] | None = None,
    notes: list[str] | None = None,
    column_widths: list[float] | None = None,
    monospace_columns: tuple[int, ...] = (),
) -> Figure:
    """A page holding one table, with optional text above (`intro`) and below (`notes`)."""
    figure = new_page(title, subtitle=subtitle)
    top = add_text_block(figure, intro or [])
    height = min(top - BODY_BOTTOM - 0.12, table_height(columns, rows, column_widths, monospace_columns))
    bottom = top - height - 0.01
    add_table(
        figure,
        columns,
        rows,
        rect=(MARGIN_LEFT, bottom, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=column_widths,
        monospace_columns=monospace_columns,
    )
    if notes:
        add_text_block(figure, notes, top=bottom - 0.03, fontsize=SMALL_SIZE)
    return figure


def figure_page(
    title: str,
    *,
    nrows: int = 1,
    ncols: int = 1,
    subtitle: str = "",
    top: float = BODY_TOP,
    sharex: bool = False,
    hspace: float = 0.45,
    wspace: float = 0.25,
) -> tuple[Figure, np.ndarray]:
    """A page with an nrows × ncols grid of axes below the title; returns (figure, axes array)."""
    figure = new_page(title, subtitle=subtitle)
    grid = figure.add_gridspec(
        nrows,
        ncols,
        left=MARGIN_LEFT + 0.02,
        right=MARGIN_RIGHT,
        top=top,
        bottom=BODY_BOTTOM + 0.03,
        hspace=hspace,
        wspace=wspace,
    )
    axes = grid.subplots(sharex=sharex, squeeze=False)
    return figure, axes


def add_image(figure: Figure, image: np.ndarray, *, rect: tuple[float, float, float, float]):
    """Shows a raster image (e.g. a rendered Graphviz drawing) in `rect`, aspect preserved.

    In a PDF the image is embedded at its own resolution (`interpolation="none"`: matplotlib's
    vector backends then do not resample it to the figure's dpi), so that a wide drawing scaled
    down to the page keeps its small print (port names) sharp under the reader's zoom.
    """
    axes = figure.add_axes(rect)
    axes.imshow(image, interpolation="none")
    axes.set_axis_off()
    return axes


def stamp_footer(figure: Figure, *, left: str, page_number: int) -> None:
    """The running footer: the report and section on the left, the page number on the right."""
    figure.text(MARGIN_LEFT, FOOTER_Y, left, fontsize=SMALL_SIZE, color="0.45")
    figure.text(MARGIN_RIGHT, FOOTER_Y, f"page {page_number}", fontsize=SMALL_SIZE, color="0.45", ha="right")
