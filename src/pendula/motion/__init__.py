"""Moving the cart: command (input) shapers built from a chain's modes, shaped and
time-optimal moves without residual sway, and their residual-vibration analyses."""

__all__: list[str] = []
