"""numba, imported on first use with a cache directory that can be written (internal).

The compiled kernels are cached on disk (``cache=True``) next to their source, or in the
user's cache directory. An install whose directory and home are both read-only would make
every kernel fail with numba's "cannot cache function"; there the cache moves to a fresh
temporary directory, with one warning.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from functools import cache
from pathlib import Path
from types import ModuleType

__all__ = ["load_numba", "threads"]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError:
        return False
    return True


def _user_cache_dir() -> Path:
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg) if xdg else Path.home() / ".cache"


@cache
def load_numba() -> ModuleType:
    """The :mod:`numba` module, after making sure that its disk cache can be written."""
    if "NUMBA_CACHE_DIR" not in os.environ:
        here = Path(__file__).resolve().parent.parent
        if not (_writable(here / "spectrum" / "__pycache__") or _writable(_user_cache_dir())):
            tmp = tempfile.mkdtemp(prefix="pendula-numba-")
            os.environ["NUMBA_CACHE_DIR"] = tmp
            warnings.warn(
                "pendula: neither the install directory nor the home directory can be "
                f"written; compiled kernels are cached in {tmp} for this process only "
                "(set NUMBA_CACHE_DIR to a writable folder to keep them)",
                RuntimeWarning,
                stacklevel=2,
            )
    import numba

    return numba


def threads() -> int:
    """Number of threads numba's parallel kernels use."""
    return int(load_numba().get_num_threads())
