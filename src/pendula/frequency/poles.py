"""Poles and zeros of the transfer functions from the cart to any output.

Undamped poles come from the tridiagonal eigenproblem (``+- i omega``). Damped poles and
all zeros come from the state-space form ``x' = A x + B a`` with ``x = (phi, phi')`` and
the cart acceleration ``a`` as input (dense, for chains of up to a few thousand links):
the zeros are the finite eigenvalues of the Rosenbrock pencil. With the cart's
displacement as input every transfer function gains a double zero at ``s = 0``.

Undamped zeros are computed structurally, exactly (see :mod:`pendula.frequency.zeros`):
the end-to-end ``phi_n / x''`` and ``X_n / x`` have no finite zeros; the zeros of
``X_i / x`` are the natural frequencies of the sub-chain below mass ``i`` with mass ``i``
held still; those of ``phi_i`` the free vibrations of the masses ``i..n`` with mass ``i``
free.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.results import Result
from ..core.units import check_memory
from ..model.damping import Damping, as_damping

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["PoleZeroMap", "pole_zero_map", "state_space", "equivalent_poles"]


def _damping_dense(chain: Chain, damping: Damping) -> NDArray[np.float64]:
    """Dense ``M^-1 C`` (small chains), without inverting M."""
    n = chain.n
    C = damping.phi_damping_matrix(chain) if not damping.is_zero else np.zeros((n, n))
    return np.asarray(chain.linear().minv_sparse() @ C)


def state_space(
    chain: Chain,
    output: str = "angle",
    mass: int | None = None,
    damping: Damping | None = None,
    equivalent: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """State-space matrices ``(A, B, C, D)`` from the cart acceleration to ``output`` of
    ``mass`` (1-based; default the last), with state ``(phi, phi')``, then the cart's
    velocity when there is drag or the output is ``"position"``, then the cart's position
    for ``"position"``.

    Outputs: ``"angle"`` (rad), ``"offset"`` (m), ``"acceleration"`` (absolute horizontal
    acceleration of the mass, m/s^2), ``"position"`` (absolute horizontal position, m).
    Drag forces the chain through the cart's velocity: ``M phi'' + C phi' + K phi =
    f x'' + L^T c x'`` (``u = L phi``), and ``M^-1 L^T c = L^-1 (c / m)`` needs no inverse.
    """
    from ..model.rigid import require_point_masses

    require_point_masses(chain, "state_space")
    n = chain.n
    check_memory(8.0 * (2 * n + 2) ** 2 * 4, f"a dense state space of {2 * n} states")
    i = n if mass is None else int(mass)
    if not 1 <= i <= n:
        raise ParameterError("mass", f"a mass number from 1 to {n}", mass)
    if output not in ("angle", "offset", "acceleration", "position"):
        raise ParameterError("output", "one of angle, offset, acceleration, position", output)
    d = as_damping(damping)
    if equivalent and not d.is_zero:
        raise ParameterError("damping", "None for the equivalent (large-payload) system")
    lo, di, up = chain.linear().system_tridiagonal(equivalent=equivalent)
    Ak = np.diag(di) + np.diag(up, 1) + np.diag(lo, -1)
    Bc = _damping_dense(chain, d)
    drag = d.has_drag
    extra = int(drag or output == "position") + int(output == "position")
    N = 2 * n + extra
    A = np.zeros((N, N))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n, :n] = -Ak
    A[n : 2 * n, n : 2 * n] = -Bc
    B = np.zeros((N, 1))
    B[n, 0] = 1.0 / chain.lengths[0]
    gv = np.zeros(n)
    if extra:
        B[2 * n, 0] = 1.0  # v' = a
        if drag:
            y = d.drag_coefficients(n) / chain.linear().bead_masses
            gv = np.diff(y, prepend=0.0) / chain.lengths  # L^-1 (c / m)
            A[n : 2 * n, 2 * n] = gv
        if output == "position":
            A[2 * n + 1, 2 * n] = 1.0  # x' = v
    L = np.where(np.arange(n) < i, chain.lengths, 0.0)  # u_i = L . phi
    C = np.zeros((1, N))
    D = np.zeros((1, 1))
    if output == "angle":
        C[0, i - 1] = 1.0
    elif output == "offset":
        C[0, :n] = L
    elif output == "acceleration":
        # X_i'' = a - L . phi'' = a - L.(-Ak phi - Bc phi' + gv v + e1 a / l1); L.e1/l1 = 1
        C[0, :n] = L @ Ak
        C[0, n : 2 * n] = L @ Bc
        if drag:
            C[0, 2 * n] = -L @ gv
    else:
        C[0, :n] = -L
        C[0, 2 * n + 1] = 1.0
    return A, B, C, D


def _zeros(A: Any, B: Any, C: Any, D: Any) -> NDArray[np.complex128]:
    from scipy.linalg import eigvals

    n = A.shape[0]
    top = np.hstack([A, B])
    bottom = np.hstack([C, D])
    pencil_a = np.vstack([top, bottom])
    pencil_b = np.zeros_like(pencil_a)
    pencil_b[:n, :n] = np.eye(n)
    z = eigvals(pencil_a, pencil_b)
    return np.asarray(z[np.isfinite(z) & (np.abs(z) < 1e12)])


def equivalent_poles(chain: Chain) -> NDArray[np.float64]:
    """Natural frequencies (rad/s, ascending) of the paper's large-payload equivalent
    system, from its symmetric tridiagonal form."""
    from ..spectrum.eigvals import tridiagonal_eigenvalues

    lo, di, up = chain.linear().system_tridiagonal(equivalent=True)
    e = -np.sqrt(lo * up)  # similar symmetric tridiagonal (lo * up > 0)
    w2 = tridiagonal_eigenvalues(di, e)
    return np.sqrt(np.clip(w2, 0.0, None))


@dataclass(frozen=True, repr=False)
class PoleZeroMap(Result):
    """Poles and zeros (complex, rad/s) of a transfer function from the cart's acceleration.

    ``equivalent`` holds the poles of the large-payload equivalent system (or is empty).
    ``zeros_status`` says how far ``zeros`` can be trusted: ``"exact"`` (the sub-chain
    theorems), ``"dense"`` (a dense pencil, verified for small chains only),
    ``"not computed"`` (with the reason).
    """

    poles: NDArray[np.complex128]
    zeros: NDArray[np.complex128]
    equivalent: NDArray[np.complex128]
    omega0: float
    output: str
    mass: int
    zeros_status: str = "exact"

    def __repr__(self) -> str:
        return (
            f"PoleZeroMap({self.poles.size} poles, {self.zeros.size} zeros "
            f"({self.zeros_status}), {self.output} of mass {self.mass})"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        def part(name: str, z: NDArray[np.complex128]) -> dict[str, Any]:
            return {
                f"{name}_real": (f"{name}_index", z.real, {"units": "rad/s"}),
                f"{name}_imag": (f"{name}_index", z.imag, {"units": "rad/s"}),
            }

        data = {**part("pole", self.poles), **part("zero", self.zeros)}
        data.update(part("equivalent_pole", self.equivalent))
        attrs = {"omega0": self.omega0, "output": self.output, "mass": self.mass}
        return xr.Dataset(data, attrs={**attrs, "zeros_status": self.zeros_status})

    def plot(self, ax: Any = None, *, normalised: bool = True) -> Any:
        """The s-plane chart (the paper's pole panels), axes over ``omega0`` by default."""
        from ..plotting._common import axes
        from ..plotting.modes import plot_pole_chart

        fig, ax = axes(ax, figsize=(4, 5))
        scale = self.omega0 if normalised else 1.0
        if self.equivalent.size:
            plot_pole_chart(
                ax, self.equivalent, scale, label="equivalent", marker="o", mfc="none", color="C1"
            )
        plot_pole_chart(ax, self.poles, scale, label="actual", color="C0")
        if self.zeros.size:
            plot_pole_chart(
                ax, self.zeros, scale, label="zeros", marker="s", mfc="none", color="C2"
            )
        ax.set_ylim(bottom=0)
        if normalised:
            ax.set_xlabel(r"Re$(s)/\omega_0$")
            ax.set_ylabel(r"Im$(s)/\omega_0$")
        ax.legend(fontsize="small")
        fig.tight_layout()
        return fig


#: Largest chain whose zeros with joint dampers, ``alpha`` or modal damping are computed (a
#: dense pencil, checked against the characteristic polynomial for such small chains).
MAX_DENSE_ZEROS = 4


def pole_zero_map(
    chain: Chain,
    damping: Damping | dict[str, Any] | None = None,
    output: str = "angle",
    mass: int | None = None,
    with_equivalent: bool = True,
    zeros: bool | None = None,
) -> PoleZeroMap:
    """Poles and zeros of the transfer function from the cart's acceleration to ``output``
    of ``mass`` (default: the last mass, end-to-end).

    Undamped zeros are exact (:mod:`pendula.frequency.zeros`: the sub-chain below the mass
    for ``"position"``/``"acceleration"``, the free sub-string for ``"angle"``, a bordered
    ``n + 1`` pencil polished on the exact response for ``"offset"``). Damped zeros come
    from the bordered quadratic pencil of the beaded string, each checked on the transfer
    function (:func:`pendula.frequency.zeros.damped_zeros`; modal damping: the dense
    Rosenbrock pencil of the state space); with joint dampers they are reliable only for
    small chains (see the tests). Zeros are computed for chains of up to 2000 links unless
    ``zeros=False``. The cart's position and velocity states (``"position"``, drag) add
    poles at ``s = 0`` to the transfer function that ``poles`` does not list.

    Examples
    --------
    >>> from pendula import Chain
    >>> pz = Chain.from_ratios(6, mu=0.5, rho=100.0).transfer_function_poles()
    >>> pz.poles.size, pz.zeros.size      # the end-to-end function has no finite zeros
    (12, 0)
    """
    from ..model.rigid import require_point_masses

    require_point_masses(chain, "pole_zero_map")
    d = as_damping(damping)
    n = chain.n
    m_ = n if mass is None else int(mass)
    if not 1 <= m_ <= n:
        raise ParameterError("mass", f"a mass number from 1 to {n}", mass)
    if output not in ("angle", "offset", "acceleration", "position"):
        raise ParameterError("output", "one of angle, offset, acceleration, position", output)
    want_zeros = (n <= 2000) if zeros is None else zeros
    z = np.zeros(0, dtype=complex)
    status = "exact" if want_zeros else "not computed: zeros=False or more than 2000 links"
    unverified = d.zeta > 0 or d.has_joints or d.alpha > 0
    dense = not d.is_zero and (unverified or output == "offset")
    if want_zeros and unverified and n > MAX_DENSE_ZEROS:
        # no algorithm verified there: a clear refusal, never a list with spurious zeros
        if zeros:
            raise ParameterError(
                "zeros",
                f"False for a chain of more than {MAX_DENSE_ZEROS} links with joint dampers, "
                "alpha or modal damping (such damped zeros are verified only for small "
                "chains)",
                zeros,
            )
        want_zeros = False
        status = (
            f"not computed: damped zeros of this kind are verified only up to "
            f"{MAX_DENSE_ZEROS} links"
        )
    elif want_zeros and dense:
        status = "dense"
    if d.is_zero:
        w = chain.modes().omega
        poles = np.concatenate((1j * w, -1j * w))
        if want_zeros:
            from .zeros import undamped_zeros

            wz = undamped_zeros(chain, output, m_)
            z = np.concatenate((1j * wz, -1j * wz))
    else:
        from scipy.linalg import eigvals

        A, *_ = state_space(chain, damping=d)
        poles = eigvals(A[: 2 * n, : 2 * n])  # the chain's states (not the cart's velocity)
        if want_zeros:
            if d.zeta:
                z = _zeros(*state_space(chain, output, m_, d))
            else:
                from .zeros import damped_zeros

                z = damped_zeros(chain, d, output, m_)
    eq = np.zeros(0, dtype=complex)
    if with_equivalent and chain.payload > 0:
        we = equivalent_poles(chain)
        eq = np.concatenate((1j * we, -1j * we))
    return PoleZeroMap(
        poles=np.asarray(poles, dtype=complex),
        zeros=z,
        equivalent=eq,
        omega0=chain.omega0,
        output=output,
        mass=m_,
        zeros_status=status,
    )
