"""Moves of the cart compared: move time, residual sway (exact modal sum, linear and
nonlinear simulation) and the peak swing during each move."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..time._excitation import Excitation
from ..time.excitations import PointToPoint
from .optimal import check_steps, minimum_time_move
from .residual import residual_sway
from .shaped import support
from .shapers import Shaper

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain
    from ..model.damping import Damping

__all__ = ["MoveResult", "compare_moves", "plan_moves"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class MoveResult(Result):
    """Several moves of one chain's cart, compared.

    Attributes
    ----------
    names : tuple of str
        The moves ("unshaped", "zv", ..., "optimal").
    durations : ndarray, shape (moves,)
        End of each move's acceleration, s.
    residual : ndarray, shape (moves, n)
        Peak residual offset of every mass after the move, m (exact modal sum).
    residual_simulated : ndarray, shape (moves,)
        Peak residual payload offset in the linear simulation, m.
    residual_nonlinear : ndarray, shape (moves,) or None
        The same in the nonlinear simulation (None if not run).
    peak_swing : ndarray, shape (moves,)
        Largest payload offset during the move (linear simulation), m.
    t : ndarray
        Times of the trajectories, s.
    position, velocity, acceleration, sway : ndarray, shape (moves, len(t))
        Cart trajectories and the payload's offset (linear simulation).
    excitations : dict
        The moves themselves (``Excitation`` objects, to simulate or animate again).
    """

    names: tuple[str, ...]
    durations: Array
    residual: Array
    residual_simulated: Array
    residual_nonlinear: Array | None
    peak_swing: Array
    t: Array
    position: Array
    velocity: Array
    acceleration: Array
    sway: Array
    sway_nonlinear: Array | None = None
    info: dict[str, Any] = field(default_factory=dict)
    excitations: dict[str, Excitation] = field(default_factory=dict, compare=False)

    @property
    def payload_residual(self) -> Array:
        """Peak residual payload offset of each move, m (modal sum)."""
        return np.asarray(self.residual[:, -1], dtype=float)

    def percent(self, of: str = "modal") -> Array:
        """Residual payload sway of each move as a percentage of the first move's
        (``of``: "modal", "linear" or "nonlinear")."""
        r = {
            "modal": self.payload_residual,
            "linear": self.residual_simulated,
            "nonlinear": self.residual_nonlinear,
        }.get(of)
        if r is None:
            raise ParameterError("of", "'modal', 'linear' or 'nonlinear' (if simulated)", of)
        return np.asarray(100 * r / r[0], dtype=float)

    def rows(self) -> list[dict[str, Any]]:
        """One dict per move (for tables and JSON)."""
        out = []
        for i, name in enumerate(self.names):
            row = {
                "move": name,
                "duration_s": float(self.durations[i]),
                "penalty_s": float(self.durations[i] - self.durations[0]),
                "residual_payload_m": float(self.payload_residual[i]),
                "residual_percent": float(self.percent()[i]),
                "residual_linear_sim_m": float(self.residual_simulated[i]),
                "peak_swing_m": float(self.peak_swing[i]),
            }
            if self.residual_nonlinear is not None:
                row["residual_nonlinear_m"] = float(self.residual_nonlinear[i])
                row["residual_nonlinear_percent"] = float(self.percent("nonlinear")[i])
            out.append(row)
        return out

    def __repr__(self) -> str:
        parts = ", ".join(
            f"{n}: {d:.3g} s {p:.3g} %"
            for n, d, p in zip(self.names, self.durations, self.percent(), strict=True)
        )
        return f"MoveResult({parts})"

    def to_xarray(self) -> Any:
        import xarray as xr

        data: dict[str, Any] = {
            "duration": ("move", self.durations, {"units": "s"}),
            "residual": (("move", "mass"), self.residual, {"units": "m"}),
            "residual_simulated": ("move", self.residual_simulated, {"units": "m"}),
            "peak_swing": ("move", self.peak_swing, {"units": "m"}),
            "position": (("move", "time"), self.position, {"units": "m"}),
            "velocity": (("move", "time"), self.velocity, {"units": "m/s"}),
            "acceleration": (("move", "time"), self.acceleration, {"units": "m/s^2"}),
            "sway": (("move", "time"), self.sway, {"units": "m"}),
        }
        if self.residual_nonlinear is not None:
            data["residual_nonlinear"] = ("move", self.residual_nonlinear, {"units": "m"})
        if self.sway_nonlinear is not None:
            data["sway_nonlinear"] = (("move", "time"), self.sway_nonlinear, {"units": "m"})
        coords = {
            "move": list(self.names),
            "time": ("time", self.t, {"units": "s"}),
            "mass": np.arange(1, self.residual.shape[1] + 1),
        }
        return xr.Dataset(data, coords=coords)

    def plot(self, ax: Any = None) -> Any:
        """Trajectories (position, velocity, acceleration) and the payload sway of each
        move. Returns the figure."""
        from ..plotting.motion import plot_moves

        return plot_moves(self, ax=ax)


def compare_moves(
    chain: Chain,
    moves: dict[str, Excitation],
    nonlinear: bool = False,
    damping: Damping | None = None,
    samples: int = 2001,
    settle: float | None = None,
) -> MoveResult:
    """Simulate each of ``moves`` (finite moves; the first is the reference, usually the
    unshaped one) on a common grid until ``settle`` s (default two lowest periods) after
    the longest ends; residual sway from the exact modal sum (undamped: with ``damping``
    it is an upper bound) and from the simulations (which use ``damping``). The modal sum
    is exact; its peak is sought on 4000 points over the window. The linear simulation is
    :func:`pendula.simulate`'s Newmark scheme, which takes the cart's acceleration as its
    mean over each inner step (a jump between steps, as in the shaped and minimum-time
    moves, is then an exact impulse), so its sway is within ``phase_error`` (1e-3) of its
    peak during the move (simulate's bound; measured against the modal sum on the same
    samples: 1e-8 to 3e-6 of the unshaped residual, undamped). Its residual is the
    largest ``|u|`` on the output grid ``t`` after the move: below the modal sum's by up to
    the sampling loss ``1 - cos(omega dt / 2)`` of a mode's amplitude (``dt`` the grid's
    spacing)."""
    if not moves:
        raise ParameterError("moves", "at least one named move")
    names = tuple(moves)
    ends = np.array([support(m)[1] for m in moves.values()])
    md = chain.modes(k=min(chain.n, 200), shapes=True)
    period = 2 * np.pi / float(md.omega[0])
    win = 2 * period if settle is None else v.positive_scalar("settle", settle)
    t = np.linspace(0.0, float(ends.max()) + win, v.positive_int("samples", samples, minimum=10))
    nm = len(names)
    residual = np.empty((nm, chain.n))
    res_sim, res_nl, peak = np.empty(nm), np.empty(nm), np.empty(nm)
    pos, vel, acc, sway = (np.empty((nm, t.size)) for _ in range(4))
    sway_nl = np.empty((nm, t.size))
    for i, (_, mv) in enumerate(moves.items()):
        residual[i] = residual_sway(chain, mv, "all", modes=md, window=win).peak
        x, xd, xdd = mv._pva(t)
        pos[i], vel[i], acc[i] = x, xd, xdd
        sim = chain.simulate(t, mv, damping=damping)
        u = sim.offsets[:, -1]
        sway[i] = u
        after = t >= ends[i]
        res_sim[i] = np.abs(u[after]).max()
        peak[i] = np.abs(u[~after]).max() if np.any(~after) else 0.0
        if nonlinear:
            nl = chain.simulate(t, mv, nonlinear=True, damping=damping)
            sway_nl[i] = nl.offsets[:, -1]
            res_nl[i] = np.abs(sway_nl[i][after]).max()
    return MoveResult(
        names=names,
        durations=ends,
        residual=residual,
        residual_simulated=res_sim,
        residual_nonlinear=res_nl if nonlinear else None,
        peak_swing=peak,
        t=t,
        position=pos,
        velocity=vel,
        acceleration=acc,
        sway=sway,
        sway_nonlinear=sway_nl if nonlinear else None,
        info={"modes_rad_s": md.omega[: min(md.omega.size, 10)].tolist(), "window_s": win},
        excitations=dict(moves),
    )


def plan_moves(
    chain: Chain,
    distance: float,
    v_max: float,
    a_max: float,
    shapers: tuple[str, ...] = ("zv", "zvd", "ei"),
    optimal: bool = True,
    modes: Any = None,
    damping: Damping | None = None,
    threshold: float = 0.01,
    nonlinear: bool = False,
    steps: int = 200,
) -> MoveResult:
    """The unshaped trapezoidal move, each of ``shapers`` (designed for ``modes`` by
    :meth:`Shaper.for_chain`; default: each mode with more than ``threshold`` of the
    unshaped move's residual payload sway) applied to it and, if ``optimal``, the minimum-time move
    cancelling the same modes, compared by :func:`compare_moves`."""
    if optimal:
        check_steps(steps)
    base = PointToPoint(distance, v_max, a_max)
    moves: dict[str, Excitation] = {"unshaped": base}
    for kind in shapers:
        s = Shaper.for_chain(
            chain, kind, modes=modes, damping=damping, threshold=threshold, excitation=base
        )
        moves[kind] = s.apply(base)
    if optimal:
        moves["optimal"] = minimum_time_move(
            chain, distance, v_max, a_max, modes, damping, threshold, steps
        )
    return compare_moves(chain, moves, nonlinear=nonlinear, damping=damping)
