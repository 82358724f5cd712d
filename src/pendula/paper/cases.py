"""The paper's parameter sets (m = l = 1, g = 9.81 unless stated)."""

from __future__ import annotations

from dataclasses import dataclass

from .. import Chain

__all__ = ["PaperCase", "CASE_I", "CASE_II", "CASE_III", "EXPERIMENT_MU", "EXPERIMENT_RHO"]


@dataclass(frozen=True)
class PaperCase:
    """One of the paper's chains: ``n`` links, ratios ``mu``, ``kappa``, payload ``rho``."""

    label: str
    n: int
    mu: float = 1.0
    kappa: float = 1.0
    rho: float = 1e3
    n_dispersion: int = 41
    field_points: tuple[float, ...] = ()
    omega_max: float = 3.6

    def chain(self, rho: float | None = None, n: int | None = None) -> Chain:
        c = Chain.from_ratios(
            n or self.n, mu=self.mu, kappa=self.kappa, rho=self.rho if rho is None else rho
        )
        return c.with_(name=self.label)

    @property
    def ratio(self) -> float:
        return self.mu if self.mu != 1.0 else self.kappa


CASE_I = PaperCase("case I (uniform)", 10, n_dispersion=31, omega_max=2.5)
CASE_II = PaperCase("case II (mu = 0.25)", 15, mu=0.25, field_points=(0.6, 1.25, 2.2, 3.0))
CASE_III = PaperCase("case III (kappa = 0.2)", 15, kappa=0.2, field_points=(0.6, 1.25, 2.4, 3.3))

#: The experiment (Section 4): 19 masses, mass ratio 1/3.46, payload ratio 16.6.
EXPERIMENT_MU = 1 / 3.46
EXPERIMENT_RHO = 16.6
