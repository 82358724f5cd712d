"""An install whose directory and home cannot be written still computes (issue 11).

As root every folder is writable, so the check that finds none is replaced in a fresh
interpreter; the kernels must then compile into a temporary cache, with one warning."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import warnings
import pendula.core._numba as nbload

nbload._writable = lambda folder: False
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import os
    os.environ.pop("NUMBA_CACHE_DIR", None)
    from pendula import Chain
    omega = Chain.uniform(3, payload=1.0).modes().omega
print(len(caught), "cached in" in str(caught[0].message), os.environ["NUMBA_CACHE_DIR"])
print(omega.size)
"""


def test_read_only_install_falls_back_to_a_temporary_cache(tmp_path):
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, env=env, check=True
    )
    first, second = out.stdout.split("\n")[:2]
    count, named, folder = first.split()
    assert (count, named) == ("1", "True")
    assert "pendula-numba-" in folder
    assert second == "3"
