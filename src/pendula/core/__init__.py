"""The lowest layer: errors, units and frequency conversions, argument validation, atomic
file writing, the result base class and numba's loader. Imports nothing else of pendula."""

__all__: list[str] = []
