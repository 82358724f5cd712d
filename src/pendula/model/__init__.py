"""The model layer: the validated, immutable :class:`~pendula.Chain`, its exact linear model
(tridiagonal ``M^-1``, beaded string), damping models and chain files."""

__all__: list[str] = []
