"""Shared by the benchmarks: the ``--smoke`` flag and optional baselines.

``--smoke`` runs every code path of a benchmark at tiny sizes (a few seconds, numba's
compilation included) and prints the same lines; ``tests/test_benchmarks.py`` runs each
benchmark that way, so none can break unnoticed. Its figures mean nothing: the numbers in
the documentation (docs/) come from full runs.
"""

from __future__ import annotations

import argparse
import importlib
import os
import time
from types import ModuleType


def arguments(doc: str | None, parser: argparse.ArgumentParser | None = None) -> argparse.Namespace:
    """The command line: ``--smoke`` (and whatever ``parser`` already holds); prints the
    run's date, cores and load first (quote them with the figures)."""
    ap = parser or argparse.ArgumentParser(
        description=(doc or "").split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter
    )
    ap.add_argument(
        "--smoke",
        action="store_true",
        help="tiny sizes: check that every path runs (seconds; the figures mean nothing)",
    )
    args = ap.parse_args()
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    kind = "smoke run: tiny sizes, the figures mean nothing" if args.smoke else "full run"
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, "
          f"load {load} ({kind})")  # fmt: skip
    return args


def optional(module: str, baseline: str, extra: str = "bench") -> ModuleType | None:
    """``module`` imported, or None after a one-line note that ``baseline`` is skipped."""
    try:
        return importlib.import_module(module)
    except ImportError:
        print(f"{baseline}: skipped ({module} is not installed; pip install -e '.[{extra}]')")
        return None


def label(n: int) -> str:
    """``n`` as the benchmarks print it: ``1e6`` for a power of ten from 10^4, else digits."""
    k = len(str(n)) - 1
    return f"1e{k}" if n >= 10**4 and n == 10**k else str(n)
