"""`opspace report` serially and on the engine: the wall-time ratio, in one process, one run each.

Runs the whole report twice into temporary folders: serially (every scenario simulated in this
process when a page needs it) and with a Dask LocalCluster of `--workers` processes (default: one
per core), which simulates every run at once before the pages are drawn (in this process). The
parallel time includes starting and stopping the cluster. The machine is shared and noisy: the
ratio is what to read, and only against runs of the same script on the same machine.

Usage:
    python benchmarks/bench_report_parallel.py [--workers N] [--out FILE.json] [--set KEY=VALUE ...]
        [--scenario NAME ...] [--robustness-draws N]
"""

import argparse
import json
import os
import pathlib
import platform
import tempfile
import time

from opspace.diagrams.sweep import engine
from opspace.reports.report import build_report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    parser.add_argument("--out", type=pathlib.Path, default=None, help="write the timings as JSON")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--scenario", dest="scenarios", action="append", default=None, help="(default: all)")
    parser.add_argument("--robustness-draws", type=int, default=20, help="model-error draws per scenario")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-report-") as folder:
        folder = pathlib.Path(folder)
        start = time.perf_counter()
        options = dict(overrides=args.overrides, scenarios=args.scenarios, robustness_draws=args.robustness_draws)
        build_report(out_dir=folder / "serial", **options)
        serial = time.perf_counter() - start
        start = time.perf_counter()
        with engine(workers=args.workers) as client:
            workers = len(client.nthreads())
            build_report(out_dir=folder / "parallel", client=client, **options)
        parallel = time.perf_counter() - start
    result = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "workers": workers,
        "serial_s": serial,
        "parallel_s": parallel,
        "serial_over_parallel": serial / parallel,
        "overrides": args.overrides,
        "scenarios": args.scenarios or "all",
        "robustness_draws": args.robustness_draws,
    }
    print(f"opspace report, {result['machine']}, {workers} workers")
    print(f"  serial    {serial:7.1f} s")
    print(f"  parallel  {parallel:7.1f} s  (cluster start and stop included)")
    print(f"  ratio serial / parallel: {serial / parallel:.2f}")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
