"""The result of a 3D simulation of a spherical chain (see :func:`pendula.simulate_spherical`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.results import Result
from .bodies import RigidBodies, body_constants

__all__ = ["SphericalSimulation", "directions"]

Array = NDArray[np.float64]


def directions(alpha: Array, beta: Array) -> Array:
    """Unit vectors along the links (z up), ``(..., 3)``:
    ``(-sin a cos b, -sin b, -cos a cos b)``."""
    cb = np.cos(beta)
    return np.stack((-np.sin(alpha) * cb, -np.sin(beta), -np.cos(alpha) * cb), axis=-1)


def direction_rates(alpha: Array, beta: Array, da: Array, db: Array) -> Array:
    """``e'`` of each link, ``(..., 3)``: ``cos b a' t_a + b' t_b``."""
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    p = cb * da
    return np.stack((-p * ca + db * sa * sb, -db * cb, p * sa + db * ca * sb), axis=-1)


@dataclass(frozen=True, repr=False)
class SphericalSimulation(Result):
    """A simulated 3D motion (time first). ``alpha[k, i]``, ``beta[k, i]``: the Cardan angles
    of link ``i + 1`` at ``t[k]`` (``beta = 0``: swinging in the x-z plane with
    ``phi = alpha``; ``alpha = 0``: in the y-z plane with ``phi = beta``); the cart's
    position, velocity and acceleration are ``(samples, 2)`` (x, y)."""

    t: Array
    alpha: Array
    beta: Array
    alpha_rates: Array
    beta_rates: Array
    cart_position: Array
    cart_velocity: Array
    cart_acceleration: Array
    lengths: Array
    point_masses: Array
    bodies: RigidBodies
    g: float
    method: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def directions(self) -> Array:
        """Unit vector along each link, ``(samples, n, 3)``."""
        return directions(self.alpha, self.beta)

    def _cart3(self, a: Array) -> Array:
        return np.concatenate((a, np.zeros((a.shape[0], 1))), axis=1)[:, None, :]

    @property
    def positions(self) -> Array:
        """Position of every bob in 3D (z up, 0 at the cart's level), m, ``(samples, n, 3)``."""
        steps = self.lengths[None, :, None] * self.directions
        return np.asarray(self._cart3(self.cart_position) + np.cumsum(steps, axis=1))

    @property
    def joint_positions(self) -> Array:
        """The cart and every bob, ``(samples, n + 1, 3)``."""
        return np.concatenate((self._cart3(self.cart_position), self.positions), axis=1)

    @property
    def velocities(self) -> Array:
        """Velocity of every bob, m/s, ``(samples, n, 3)``."""
        rates = direction_rates(self.alpha, self.beta, self.alpha_rates, self.beta_rates)
        return np.asarray(
            self._cart3(self.cart_velocity) + np.cumsum(self.lengths[None, :, None] * rates, 1)
        )

    @property
    def energy(self) -> Array:
        """Kinetic plus gravitational energy of the bodies, J (constant with the cart at rest
        and no damping)."""
        mu, ms, inertia = body_constants(self.bodies, self.point_masses, self.lengths)
        rates = direction_rates(self.alpha, self.beta, self.alpha_rates, self.beta_rates)
        e = self.directions
        steps = self.lengths[None, :, None] * rates
        vj = self._cart3(self.cart_velocity) + np.cumsum(steps, axis=1) - steps
        zj = np.cumsum(self.lengths * e[..., 2], axis=1) - self.lengths * e[..., 2]
        kin = (
            0.5 * mu * np.sum(vj**2, axis=-1)
            + ms * np.sum(vj * rates, axis=-1)
            + 0.5 * inertia * np.sum(rates**2, axis=-1)
        )
        pot = self.g * (mu * zj + ms * e[..., 2])
        return np.asarray(np.sum(kin + pot, axis=1))

    def energy_drift(self) -> float:
        """``max |E(t) - E(0)| / |E(0) - E_rest|``."""
        mu, ms, _ = body_constants(self.bodies, self.point_masses, self.lengths)
        zj = -np.concatenate(([0.0], np.cumsum(self.lengths)[:-1]))
        rest = self.g * float(np.sum(mu * zj - ms))
        e = self.energy
        return float(np.max(np.abs(e - e[0])) / max(abs(e[0] - rest), 1e-300))

    def constraint_error(self) -> float:
        """Largest relative error of the link lengths recomputed from the 3D positions."""
        p = self.joint_positions
        lengths = np.linalg.norm(np.diff(p, axis=1), axis=-1)
        return float(np.max(np.abs(lengths / self.lengths - 1)))

    def __repr__(self) -> str:
        return (
            f"SphericalSimulation({self.method}, {self.t.size} samples to "
            f"t={self.t[-1]:.4g} s, {self.lengths.size} links)"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        dims = ("time", "mass")
        p = self.positions
        return xr.Dataset(
            {
                "alpha": (dims, self.alpha, {"units": "rad"}),
                "beta": (dims, self.beta, {"units": "rad"}),
                "alpha_rate": (dims, self.alpha_rates, {"units": "rad/s"}),
                "beta_rate": (dims, self.beta_rates, {"units": "rad/s"}),
                "position": (("time", "mass", "axis"), p, {"units": "m"}),
                "cart_position": (("time", "cart_axis"), self.cart_position, {"units": "m"}),
                "cart_acceleration": (
                    ("time", "cart_axis"),
                    self.cart_acceleration,
                    {"units": "m/s^2"},
                ),
                "energy": ("time", self.energy, {"units": "J"}),
            },
            coords={
                "time": ("time", self.t, {"units": "s"}),
                "mass": np.arange(1, self.lengths.size + 1),
                "axis": ["x", "y", "z"],
                "cart_axis": ["x", "y"],
            },
            attrs={"method": self.method, "model": "spherical"},
        )

    def plot(self, ax: Any = None, *, masses: Any = "payload", view: str = "top") -> Any:
        """``view="top"``: the bobs' paths seen from above (x, y); ``"time"``: their x and y
        offsets from the cart over time; ``"3d"``: the paths in 3D."""
        from ..plotting.spatial import plot_spherical

        return plot_spherical(self, ax=ax, masses=masses, view=view)

    def animate(
        self, path: str, fps: int = 25, every: int | None = None, max_frames: int = 300
    ) -> Any:
        """Write a 3D animation (GIF through Pillow, MP4 with ffmpeg) atomically."""
        from ..plotting.spatial import animate_spherical

        return animate_spherical(self, path, fps=fps, every=every, max_frames=max_frames)
