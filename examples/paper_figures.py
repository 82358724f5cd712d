"""The paper's figures: Figures 3c and 2b, and Table 1
=====================================================

Al Ba'ba'a, Callanan & Nouh (2019) show, for a chain whose masses alternate m and mu m
(case II, n = 15, mu = 0.25, rho = 1e3), the end-to-end frequency response of the actual
chain beside its equivalent lattice, with the band gap from sqrt(2) to sqrt(2 / mu) omega0
(Figure 3c), and list the equivalent lattices of their three cases (Table 1). The recipes in
``pendula.paper`` build each figure from the public API and set every quantitative
statement of the paper beside pendula's value; ``pendula reproduce`` runs all of them.
Here three of them run, the figures on the quick grid (600 frequencies).

Run: python examples/paper_figures.py [output folder]
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from pendula.paper.cases import CASE_I, CASE_II  # noqa: E402
from pendula.paper.figures import frf_panel  # noqa: E402
from pendula.paper.figures_experiment import table1_panel  # noqa: E402
from pendula.paper.reproduce import QUICK  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)


def show(rows: list) -> None:  # type: ignore[type-arg]
    """Print each of the paper's statements beside pendula's value and the verdict."""
    for r in rows:
        value = f"{r.computed:.6g}" if isinstance(r.computed, float) else r.computed
        print(f"[{r.status}] {r.statement}: paper {r.paper}, pendula {value}")


# %%
# Figure 3c: case II, actual and equivalent chains, and their poles
# -------------------------------------------------------------------
# The shaded band is the equivalent lattice's gap; the rows compare each of the paper's
# statements about the figure with pendula's value.
fig3c = frf_panel(CASE_II, "fig3c", points=QUICK["frf_points"])
show(fig3c.rows)
fig3c.figure.savefig(out / "fig3c.png", dpi=100)

# %%
# Figure 2b: the uniform chain (case I) has no gap
# --------------------------------------------------
# Its poles lie near 2 sin(theta_i / 2), theta_i = (i - 1) pi / n, those of a monatomic
# free-free lattice.
fig2b = frf_panel(CASE_I, "fig2b", rho=1e3, points=QUICK["frf_points"])
show(fig2b.rows)
fig2b.figure.savefig(out / "fig2b.png", dpi=100)

# %%
# Table 1: the equivalent lattices of the three cases, read off the code
# ------------------------------------------------------------------------
table1 = table1_panel()
print(table1.text)
show(table1.rows)
print(f"wrote {out / 'fig3c.png'} and {out / 'fig2b.png'}")
