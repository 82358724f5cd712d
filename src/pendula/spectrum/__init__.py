"""Natural frequencies and mode shapes of a chain: the factored-form eigenvalue solver,
Sturm counts (modes below a frequency, O(n)) and :class:`~pendula.Modes`."""

__all__: list[str] = []
