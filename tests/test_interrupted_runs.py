"""A run's outputs are complete or absent, whatever happens: real `opspace run` processes get real
signals (SIGINT, SIGTERM, SIGKILL) at seeded random moments, including while they write; after
each, the output folder is the complete previous run or the complete new one, and the next run
leaves no staging folders behind."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from opspace.diagrams import outputs
from opspace.diagrams.outputs import RUN_FILES, clean_leftovers, publish_run

# Widens the write window (three pauses of this many seconds between the files) so that a signal
# sent at a random moment of it lands between two files.
WRITE_DELAY = 0.15


def start_run(out: pathlib.Path, duration: float) -> subprocess.Popen:
    env = dict(os.environ, **{outputs.WRITE_DELAY_ENV: str(WRITE_DELAY)})
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "opspace.diagrams.cli",
            "run",
            "puma_free_motion",
            "--quiet",
            "--set",
            f"duration={duration}",
            "--out",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def read_run(out: pathlib.Path) -> float:
    """Checks that `out` holds one complete run whose three files agree; returns its duration."""
    assert {p.name for p in out.iterdir()} == {*RUN_FILES, "replay.html"}
    from opspace.diagrams.scenario import load_scenario

    scenario = load_scenario(str(out / "scenario.yaml"))
    metrics = json.loads((out / "metrics.json").read_text())
    with np.load(out / "log.npz") as log:
        time_, error = log["time"], log["p_desired"] - log["p_measured"]
    # The same run: the duration recorded three ways, and a metric recomputed from the log
    # (puma_free_motion controls all six directions, so the position error is the plain norm);
    # 1e-12 relative: the same float64 numbers, summed in the same order.
    assert metrics["duration"] == scenario.duration
    assert time_[-1] == pytest.approx(scenario.duration, abs=scenario.logging.period)
    np.testing.assert_allclose(metrics["position_error_max"], np.linalg.norm(error, axis=1).max(), rtol=1e-12)
    return scenario.duration


def leftovers(out: pathlib.Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(f"{out.name}.") or ".staging" in p.name)


def wait_for_staging(process, out: pathlib.Path, timeout: float = 120.0) -> bool:
    """Polls until the process has begun writing its staging folder (or has ended)."""
    staging = out.parent / f"{out.name}.staging-{process.pid}"
    start = time.monotonic()
    while time.monotonic() - start < timeout:
        if staging.exists():
            return True
        if process.poll() is not None:
            return False
        time.sleep(0.005)
    return False


@pytest.mark.slow
def test_signals_at_random_moments_leave_the_old_run_or_the_new_one(tmp_path):
    rng = np.random.default_rng(20261216)
    out = tmp_path / "runs" / "puma"
    durations = iter(np.round(0.05 + 0.002 * np.arange(1, 40), 3))
    first = next(durations)
    process = start_run(out, first)
    assert process.wait(timeout=300) == 0, process.stderr.read()
    current = read_run(out)
    # (signal, when): "write" is a random moment within the write window, "early" a random moment
    # while pydrake imports, "any" a random moment of the whole run.
    trials = [
        (signal.SIGKILL, "write"),
        (signal.SIGTERM, "write"),
        (signal.SIGINT, "write"),
        (signal.SIGINT, "early"),
        (signal.SIGTERM, "any"),
        (signal.SIGKILL, "any"),
    ]
    for signum, when in trials:
        duration = next(durations)
        process = start_run(out, duration)
        if when == "write":
            wait_for_staging(process, out)
            time.sleep(rng.uniform(0.0, 3 * WRITE_DELAY))
        elif when == "early":
            time.sleep(rng.uniform(0.3, 1.5))
        else:
            time.sleep(rng.uniform(0.6, 4.0))
        process.send_signal(signum)
        code = process.wait(timeout=120)
        stderr = process.stderr.read()
        finished = code == 0  # the signal came after the run had ended
        if signum == signal.SIGKILL:
            assert code in (0, -signal.SIGKILL)
        else:
            assert code in (0, {signal.SIGINT: 130, signal.SIGTERM: 143}[signum]), stderr
            assert "Traceback" not in stderr
            if not finished:
                assert stderr.strip().splitlines() == ["opspace: interrupted"], stderr
            assert leftovers(out) == []  # it cleaned up after itself
        found = read_run(out)
        assert found in (current, duration), (found, current, duration)  # old or new, never a mix
        assert found == duration or not finished
        current = found
    # The next run removes what killed runs left and publishes completely.
    duration = next(durations)
    process = start_run(out, duration)
    assert process.wait(timeout=300) == 0, process.stderr.read()
    assert read_run(out) == duration
    assert leftovers(out) == []


def dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def write_files(tag: str):
    def write(folder: pathlib.Path) -> None:
        for name in RUN_FILES:
            (folder / name).write_text(tag)

    return write


def contents(folder: pathlib.Path) -> set[str]:
    return {(folder / name).read_text() for name in RUN_FILES}


def test_leftovers_of_dead_runs_are_removed_or_put_back(tmp_path):
    out = tmp_path / "run"
    pid = dead_pid()
    # Killed between renaming the old run aside and putting the complete new one in place: the
    # new one (complete: the old was set aside only after it was) is put in place.
    (tmp_path / f"run.old-{pid}").mkdir()
    write_files("old")(tmp_path / f"run.old-{pid}")
    (tmp_path / f"run.staging-{pid}").mkdir()
    write_files("new")(tmp_path / f"run.staging-{pid}")
    clean_leftovers(out)
    assert contents(out) == {"new"} and sorted(os.listdir(tmp_path)) == ["run"]
    # A half-written staging folder of a dead run is removed; a live process's is kept.
    (tmp_path / f"run.staging-{pid}").mkdir()
    (tmp_path / f"run.staging-{os.getppid()}").mkdir()
    clean_leftovers(out)
    assert sorted(os.listdir(tmp_path)) == ["run", f"run.staging-{os.getppid()}"]
    assert contents(out) == {"new"}


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two_renames"])
def test_publish_replaces_the_whole_folder_or_nothing(tmp_path, monkeypatch, exchange):
    if not exchange:
        monkeypatch.setattr(outputs, "_exchange", lambda a, b: False)
    out = tmp_path / "run"
    publish_run(out, write_files("first"))
    publish_run(out, write_files("second"))
    assert contents(out) == {"second"} and sorted(os.listdir(tmp_path)) == ["run"]

    def fails_halfway(folder):
        (folder / "scenario.yaml").write_text("third")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        publish_run(out, fails_halfway)
    assert contents(out) == {"second"} and sorted(os.listdir(tmp_path)) == ["run"]
