"""The O(n) analyses of the longest chain pendula accepts stay within the memory limit.

Measured in a fresh interpreter at a tenth of ``MAX_LINKS`` and scaled (the analyses are
O(n)): the analyses first run once at that size (compiling or loading every kernel; their
arrays are returned to the system when freed), the peak resident size is then reset
(Linux's ``/proc/self/clear_refs``), and the growth of the peak over the resident size
before the second run is what the analyses take. The limit is
:data:`pendula.core.units.MEMORY_LIMIT_BYTES`."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pendula.core.units import MEMORY_LIMIT_BYTES
from pendula.model.chain import MAX_LINKS

SCRIPT = """
from pendula import Chain, finite_gaps

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) * 1024

def run(n):
    c = Chain.periodic(n, masses=[1.0, 0.25], payload=1000.0)
    c.sturm_count(1.0)
    c.modes(k=2)
    c.frequency_response([1.0, 2.0], unit="Omega", output="acceleration")
    finite_gaps(c)

run({n})  # compile or load every kernel first, at the size measured
base = status("VmRSS:")
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")  # reset the peak (VmHWM) to the current resident size
run({n})
print(base, status("VmHWM:"))
"""


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/clear_refs").exists(), reason="needs Linux's /proc")
def test_peak_memory_at_max_links_is_within_the_limit():
    n = MAX_LINKS // 10

    def growth() -> tuple[int, int]:
        out = subprocess.run(
            [sys.executable, "-c", SCRIPT.format(n=n)], capture_output=True, text=True, check=True
        )
        base, peak = (int(x) for x in out.stdout.split())
        return peak - base, base

    grown, base = growth()
    per_link = grown / n
    assert 16 < per_link < 1000, per_link  # at least the chain's own two arrays
    assert base + per_link * MAX_LINKS < MEMORY_LIMIT_BYTES, (base, grown, per_link)
