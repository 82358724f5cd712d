"""Moving the cart: command (input) shapers built from a chain's modes, shaped and
time-optimal moves without residual sway, and their residual-vibration analyses."""

from .chain_shapers import PayloadSensitivity, mode_poles, payload_sensitivity
from .move import MoveResult, compare_moves, plan_moves
from .optimal import minimum_time_move
from .residual import Participation, ResidualSway, participation, residual_sway
from .shaped import PiecewiseAcceleration, ShapedExcitation, acceleration_transform
from .shapers import Shaper

__all__ = [
    "Shaper",
    "ShapedExcitation",
    "PiecewiseAcceleration",
    "acceleration_transform",
    "Participation",
    "participation",
    "ResidualSway",
    "residual_sway",
    "PayloadSensitivity",
    "payload_sensitivity",
    "mode_poles",
    "minimum_time_move",
    "MoveResult",
    "compare_moves",
    "plan_moves",
]
