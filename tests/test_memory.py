"""The O(n) analyses of the longest chain pendula accepts stay within the memory limit.

Measured in a fresh interpreter (peak resident memory, ``ru_maxrss``) at a tenth of
``MAX_LINKS`` and scaled, since they are linear in n; the limit is
:data:`pendula.core.units.MEMORY_LIMIT_BYTES`."""

from __future__ import annotations

import subprocess
import sys

import pytest

from pendula.core.units import MEMORY_LIMIT_BYTES
from pendula.model.chain import MAX_LINKS

SCRIPT = """
import resource, sys
from pendula import Chain, finite_gaps
c = Chain.periodic({n}, masses=[1.0, 0.25], payload=1000.0)
c.sturm_count(1.0)
c.modes(k=2)
c.frequency_response([1.0, 2.0], unit="Omega", output="acceleration")
finite_gaps(c)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


@pytest.mark.slow
def test_peak_memory_at_max_links_is_within_the_limit():
    n = MAX_LINKS // 10
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT.format(n=n)], capture_output=True, text=True, check=True
    )
    peak = int(out.stdout.split()[-1])
    assert peak * (MAX_LINKS / n) < MEMORY_LIMIT_BYTES, peak
