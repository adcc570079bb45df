"""A run's output folder, published whole: complete or absent, whatever happens.

`publish_run(out, write)` has `write(staging)` fill `<out>.staging-<pid>` beside `out`, then puts
it in place with one rename: an atomic exchange with the previous run where the kernel offers it
(Linux `renameat2(RENAME_EXCHANGE)`), so `out` is at every instant either the complete previous
run or the complete new one; elsewhere the previous run is renamed aside (`<out>.old-<pid>`) for
the instant between two renames. The previous run is removed only once the new one is in place.

A run killed while it writes (SIGKILL) leaves `<out>.staging-<pid>` or `<out>.old-<pid>` behind;
`clean_leftovers(out)`, which every publish calls first, removes those of processes that are no
longer alive (restoring a run that was renamed aside).
"""

from __future__ import annotations

import ctypes
import errno
import os
import pathlib
import re
import shutil
import tempfile

RUN_FILES = ("scenario.yaml", "log.npz", "metrics.json")

# Test-only: seconds to sleep between writing the files, to widen the window a signal can hit.
WRITE_DELAY_ENV = "OPSPACE_TEST_WRITE_DELAY"

_LEFTOVER = re.compile(r"^(?P<name>.+)\.(?P<kind>staging|old)-(?P<pid>\d+)$")


# What else a previous run's folder may hold, replaced with it: its replay, `opspace export`'s CSV
# and `opspace report RUN_DIR`'s PDF of that run (and their partial files), and the staging
# folders of older versions of opspace.
_REPLACED_WITH_A_RUN = ("replay.html", "log.csv", "opspace_runs_report.pdf")
_REPLACED_PREFIXES = (".staging-", ".opspace_runs_report.pdf.", ".log.csv.")


def _is_previous_run(folder: pathlib.Path) -> bool:
    """An empty folder, or one holding what a run (and the report drawn from it) put there."""
    return all(
        p.name in RUN_FILES or p.name in _REPLACED_WITH_A_RUN or p.name.startswith(_REPLACED_PREFIXES)
        for p in folder.iterdir()
    )


def check_output_folder(out, *, setting: str = "--out") -> None:
    """Checks, before any work, that a run can be published at `out`; creates nothing.

    Raises:
        ValueError: `out` is not a folder, holds other files than a previous run's, or its parent
            (the nearest existing one) is not a writable folder.
    """
    out = pathlib.Path(out)
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise ValueError(f"{setting} {str(out)!r} is not a folder")
        try:
            if not _is_previous_run(out):
                others = sorted(p.name for p in out.iterdir() if p.name not in RUN_FILES + _REPLACED_WITH_A_RUN)
                raise ValueError(
                    f"{setting} {str(out)!r} holds files that are not a run's ({', '.join(others[:3])}"
                    f"{', ...' if len(others) > 3 else ''}): give a new folder or a previous run's"
                )
        except OSError as error:
            raise ValueError(f"{setting} {str(out)!r} cannot be read: {error.strerror}") from None
    parent = out.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{setting} {str(out)!r}: {str(parent)!r} is not a folder")
    try:  # the only reliable test of writability (read-only mounts, ACLs, root)
        probe = tempfile.mkdtemp(prefix=".opspace-probe-", dir=parent)
        os.rmdir(probe)
    except OSError as error:
        raise ValueError(f"{setting} {str(out)!r}: cannot write in {str(parent)!r} ({error.strerror})") from None


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_leftovers(out) -> list[pathlib.Path]:
    """Removes `<out>.staging-<pid>` and `<out>.old-<pid>` of dead processes; returns what it removed.

    A `<out>.old-<pid>` exists only once its `<out>.staging-<pid>` was complete: when `out` is
    missing (killed between the two renames), that complete staging folder is put in place, else
    the old run is restored.
    """
    out = pathlib.Path(out)
    parent = out.parent
    if not parent.is_dir():
        return []
    leftovers = {}
    for path in parent.iterdir():
        match = _LEFTOVER.match(path.name)
        if match and match["name"] == out.name and int(match["pid"]) != os.getpid():
            if not _pid_alive(int(match["pid"])):
                leftovers.setdefault(int(match["pid"]), {})[match["kind"]] = path
    removed = []
    for kinds in leftovers.values():
        if "old" in kinds and not out.exists():
            os.rename(kinds.pop("staging", None) or kinds.pop("old"), out)
        for path in kinds.values():
            shutil.rmtree(path, ignore_errors=True)
            removed.append(path)
    return removed


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: pathlib.Path, b: pathlib.Path) -> bool:
    """Atomically swaps two paths (Linux renameat2); False where the system cannot."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(code, os.strerror(code), str(b))


def write_delay() -> float:
    """The test-only pause between files (OPSPACE_TEST_WRITE_DELAY, s), 0 normally."""
    try:
        return max(float(os.environ.get(WRITE_DELAY_ENV, "0")), 0.0)
    except ValueError:
        return 0.0


def publish_run(out, write) -> None:
    """Calls `write(staging)` to fill a new folder, then puts it at `out` in one step.

    Any exception (an interrupt included) before the new folder is in place leaves `out` as it
    was and removes the staging folder.
    """
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    clean_leftovers(out)
    staging = out.parent / f"{out.name}.staging-{os.getpid()}"
    old = out.parent / f"{out.name}.old-{os.getpid()}"
    shutil.rmtree(staging, ignore_errors=True)  # this process's own, of an earlier failed publish
    try:
        staging.mkdir()
        write(staging)
        if not out.exists():
            os.rename(staging, out)
        elif _exchange(staging, out):
            shutil.rmtree(staging)  # now the previous run
        else:
            os.rename(out, old)
            try:
                os.rename(staging, out)
            except BaseException:
                os.rename(old, out)
                raise
            shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
