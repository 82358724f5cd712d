"""Design: the chain that isolates a band under constraints (specification, exact gradients,
optimisation), its robustness to part tolerances, and the physics of disorder."""

__all__: list[str] = []
