"""The O(n) analyses of the longest chain pendula accepts stay within the memory limit.

Measured in fresh interpreters (peak resident memory, ``ru_maxrss``) at a twentieth and a
tenth of ``MAX_LINKS`` and extrapolated linearly (the analyses are O(n); the interpreter,
numpy, scipy and numba add a constant); the limit is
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
    def peak(n: int) -> int:
        out = subprocess.run(
            [sys.executable, "-c", SCRIPT.format(n=n)], capture_output=True, text=True, check=True
        )
        return int(out.stdout.split()[-1])

    n1, n2 = MAX_LINKS // 20, MAX_LINKS // 10
    p1, p2 = peak(n1), peak(n2)
    per_link = (p2 - p1) / (n2 - n1)
    assert 8 < per_link < 1000, per_link  # a linear, plausible growth (bytes per link)
    assert p2 + per_link * (MAX_LINKS - n2) < MEMORY_LIMIT_BYTES, (p1, p2, per_link)
