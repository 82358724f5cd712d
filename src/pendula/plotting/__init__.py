"""Plotting (matplotlib is imported here only, when a plot is asked for)."""

__all__: list[str] = []
