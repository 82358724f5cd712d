"""The result of a time-domain simulation (see :func:`pendula.simulate`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.results import Result

__all__ = ["Simulation"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class Simulation(Result):
    """A simulated motion on the time grid ``t`` (time first, one column per link)."""

    t: Array
    angles: Array
    angular_velocities: Array
    cart_position: Array
    cart_velocity: Array
    cart_acceleration: Array
    lengths: Array
    point_masses: Array
    g: float
    nonlinear: bool
    method: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def offsets(self) -> Array:
        """Horizontal offset of each mass behind the cart, m (``sum l sin phi``)."""
        s = np.sin(self.angles) if self.nonlinear else self.angles
        return np.cumsum(s * self.lengths, axis=1)

    @property
    def positions(self) -> Array:
        """Absolute horizontal position of each mass, m."""
        return self.cart_position[:, None] - self.offsets

    @property
    def heights(self) -> Array:
        """Vertical position of each mass (0 at the cart, negative below), m."""
        c = np.cos(self.angles) if self.nonlinear else np.ones_like(self.angles)
        return -np.cumsum(c * self.lengths, axis=1)

    @property
    def horizontal_velocities(self) -> Array:
        """Absolute horizontal velocity of each mass, m/s."""
        c = np.cos(self.angles) if self.nonlinear else 1.0
        return self.cart_velocity[:, None] - np.cumsum(
            c * self.angular_velocities * self.lengths, axis=1
        )

    @property
    def accelerations(self) -> Array:
        """Absolute horizontal acceleration of each mass, m/s^2 (differentiated in time)."""
        return np.gradient(self.horizontal_velocities, self.t, axis=0)

    @property
    def energy(self) -> Array:
        """Kinetic plus gravitational energy of the masses, J (constant for a nonlinear
        run with the cart at rest and no damping; decreasing with joint dampers or drag)."""
        phi, dphi, ell = self.angles, self.angular_velocities, self.lengths
        vx = self.cart_velocity[:, None] - np.cumsum(ell * dphi * np.cos(phi), axis=1)
        vy = np.cumsum(ell * dphi * np.sin(phi), axis=1)
        y = -np.cumsum(ell * np.cos(phi), axis=1)
        m = self.point_masses
        return np.asarray(np.sum(m * (0.5 * (vx**2 + vy**2) + self.g * y), axis=1))

    def energy_drift(self) -> float:
        """``max |E(t) - E(0)| / |E(0) - E_rest|`` (relative to the initial excess energy)."""
        e = self.energy
        rest = -self.g * float(np.sum(self.point_masses * np.cumsum(self.lengths)))
        return float(np.max(np.abs(e - e[0])) / max(abs(e[0] - rest), 1e-300))

    def constraint_error(self) -> float:
        """Largest relative error of the rod lengths recomputed from the Cartesian positions
        of the masses (nonlinear runs). The angle coordinates satisfy the constraints by
        construction, so this stays at round-off; it checks the reconstruction."""
        if not self.nonlinear:
            return 0.0
        x = np.concatenate((self.cart_position[:, None], self.positions), axis=1)
        y = np.concatenate((np.zeros((self.t.size, 1)), self.heights), axis=1)
        lengths = np.hypot(np.diff(x, axis=1), np.diff(y, axis=1))
        return float(np.max(np.abs(lengths / self.lengths - 1)))

    def __repr__(self) -> str:
        kind = "nonlinear" if self.nonlinear else "linear"
        return (
            f"Simulation({kind}, {self.method}, {self.t.size} samples to t={self.t[-1]:.4g} s, "
            f"{self.angles.shape[1]} links)"
        )

    def _repr_html_(self) -> str:
        """The run and its largest swings as a compact HTML table, with the payload's offset
        against time (notebooks)."""
        from ..core.html import simulation_html

        return simulation_html(self)

    def to_xarray(self) -> Any:
        import xarray as xr

        dims = ("time", "mass")
        return xr.Dataset(
            {
                "angle": (dims, self.angles, {"units": "rad"}),
                "angular_velocity": (dims, self.angular_velocities, {"units": "rad/s"}),
                "offset": (dims, self.offsets, {"units": "m"}),
                "position": (dims, self.positions, {"units": "m"}),
                "cart_position": ("time", self.cart_position, {"units": "m"}),
                "cart_acceleration": ("time", self.cart_acceleration, {"units": "m/s^2"}),
            },
            coords={
                "time": ("time", self.t, {"units": "s"}),
                "mass": np.arange(1, self.angles.shape[1] + 1),
            },
            attrs={"nonlinear": int(self.nonlinear), "method": self.method},
        )

    def plot(
        self,
        ax: Any = None,
        *,
        masses: Any = "payload",
        output: str = "displacement",
        quantity: str | None = None,
        **kw: Any,
    ) -> Any:
        """Time histories of ``output`` ("displacement", "angle", "offset", "position",
        "acceleration") of ``masses``, the cart's beside in the same unit (see
        :func:`pendula.plotting.history.plot_simulation`; ``quantity`` is the former name
        of ``output``)."""
        from ..plotting.history import plot_simulation

        return plot_simulation(self, ax=ax, masses=masses, output=output, quantity=quantity, **kw)

    def snapshots(self, times: ArrayLike, ax: Any = None, scale: float = 1.0) -> Any:
        """The deflected chain at the given times."""
        from ..plotting.time import plot_snapshots

        return plot_snapshots(self, times, ax=ax, scale=scale)

    def animate(
        self,
        path: str,
        fps: int = 25,
        scale: float | str | None = "auto",
        every: int | None = None,
        t_max: float | None = None,
    ) -> Any:
        """Write an animated GIF (or MP4 when ffmpeg is available) of the motion; by default
        in real time, the displacements exaggerated so that the largest is a tenth of the
        chain's length (``scale=1``: true scale; see :func:`pendula.plotting.time.animate`)."""
        from ..plotting.time import animate

        return animate(self, path, fps=fps, scale=scale, every=every, t_max=t_max)
