"""The time domain: cart excitations, linear (Newmark, adaptive) and full nonlinear
simulation in O(n) per step (point masses, rigid-body links, spherical chains in 3D), and
the 2D-FFT dispersion of simulated fields."""

__all__: list[str] = []
