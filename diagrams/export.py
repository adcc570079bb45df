"""`opspace export`: a run's log.npz as labelled columns."""

from __future__ import annotations

import csv
import os
import pathlib
import tempfile

import numpy as np

from opspace.diagrams.log_columns import table


def load_log(run_dir: pathlib.Path) -> dict:
    """The arrays of `RUN_DIR/log.npz` (a folder `opspace run` wrote)."""
    path = pathlib.Path(run_dir) / "log.npz"
    if not path.is_file():
        raise ValueError(f"RUN_DIR={str(run_dir)!r} has no log.npz")
    with np.load(path, allow_pickle=False) as data:
        return {key: data[key] for key in data.files}


def export_csv(run_dir: pathlib.Path, out: pathlib.Path | None = None) -> pathlib.Path:
    """Writes the log of `run_dir` as one CSV (default `RUN_DIR/log.csv`), completely or not at all.

    One row per sample, one column per logged value, headed `array[label] (unit)`
    (`q[shoulder_pan_joint] (rad)`, `force_measured[tool_tip.f_z] (N)`); floats are written
    with the shortest repr that reads back to the same double.
    """
    headers, blocks = table(load_log(run_dir))
    text = [block.astype(str) for block in blocks]  # numpy's shortest round-trip repr
    rows = np.concatenate(text, axis=1) if text else np.zeros((0, 0), dtype=str)
    out = pathlib.Path(out) if out is not None else pathlib.Path(run_dir) / "log.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    handle, staging = tempfile.mkstemp(prefix=f".{out.name}.", dir=out.parent)
    try:
        with os.fdopen(handle, "w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow(headers)
            writer.writerows(rows.tolist())
        os.replace(staging, out)
    except BaseException:
        pathlib.Path(staging).unlink(missing_ok=True)
        raise
    return out
