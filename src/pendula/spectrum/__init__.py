"""Natural frequencies and mode shapes of a chain: the factored-form eigenvalue solver
(every eigenvalue to full relative accuracy), mode shapes by twisted factorisation, Sturm
counts (modes below a frequency, O(n)) and :class:`~pendula.Modes`."""

__all__: list[str] = []
