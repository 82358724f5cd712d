"""CLI commands for the frequency-domain and lattice analyses (filled in by later work)."""

from __future__ import annotations

__all__: list[str] = []
