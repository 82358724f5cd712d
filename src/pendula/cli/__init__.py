"""The ``pendula`` command line: a thin layer over the public API.

Every error on bad input is one line on stderr and exit code 2.
"""

from __future__ import annotations

from .app import app, main

__all__ = ["app", "main"]
