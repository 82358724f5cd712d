"""Every benchmark runs (``--smoke``: tiny sizes, the same code paths), so none can rot
unnoticed when an interface it uses changes (issue 20). Their figures are not checked: the
documentation's (docs/) come from full runs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "benchmarks"

#: Benchmarks whose ``--smoke`` is still to come (skipped until the file mentions it).
PENDING = {"bench_design.py": "bench_design.py --smoke arrives with issue 21"}


#: Measurement scripts beside the benchmarks, with a ``--smoke`` of their own (the modules
#: mujoco_chain.py and pinocchio_chain.py are the rigid benchmark's builders, not scripts).
SCRIPTS = ["isolation_limits.py"]


@pytest.mark.slow
@pytest.mark.parametrize("script", sorted(p.name for p in BENCHMARKS.glob("bench_*.py")) + SCRIPTS)
def test_benchmark_smoke(script: str) -> None:
    path = BENCHMARKS / script
    if script in PENDING and "--smoke" not in path.read_text():
        pytest.skip(PENDING[script])
    proc = subprocess.run(
        [sys.executable, str(path), "--smoke"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
        env=dict(os.environ),
    )
    assert proc.returncode == 0, (
        f"{script} --smoke exited {proc.returncode}\n--- stdout\n{proc.stdout[-2000:]}"
        f"\n--- stderr\n{proc.stderr[-4000:]}"
    )
    assert proc.stdout.strip(), f"{script} --smoke printed nothing\n{proc.stderr[-2000:]}"
