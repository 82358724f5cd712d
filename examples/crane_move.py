"""Moving a crane's load without sway
==================================

A three-link rigging (hook block on the hoist rope,
a spreader, the slings) with a payload of 50 to 200 kg (designed at 100 kg).

An unshaped trapezoidal move of 2 m at 0.5 m/s and 0.5 m/s^2, the same move through ZV,
ZVD and EI shapers designed from the chain's exact modes (every mode with more than 1 % of
the unshaped move's residual payload sway), and the minimum-time move cancelling the same
modes. Prints each move's time and residual payload sway (exact modal sum, linear and
nonlinear simulation), the shapers' residual sway over the payload range and the ZVD
shaper's sensitivity curve, and writes three figures.

Usage: python crane_move.py [OUTPUT_FOLDER]
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

from pendula import Chain  # noqa: E402
from pendula.motion import Shaper, payload_sensitivity, plan_moves  # noqa: E402
from pendula.time.excitations import PointToPoint  # noqa: E402


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    # hook block 10 kg on 2 m of rope, spreader 5 kg 1 m below, slings 1 m to the payload
    chain = Chain(masses=[10.0, 5.0, 5.0], lengths=[2.0, 1.0, 1.0], payload=100.0, name="rigging")
    md = chain.modes()
    print(f"modes: {', '.join(f'{w:.4g}' for w in md.omega)} rad/s")
    res = plan_moves(chain, 2.0, 0.5, 0.5, shapers=("zv", "zvd", "ei"), nonlinear=True)
    print(f"{'move':<10}{'time s':>8}{'penalty s':>11}{'residual m':>12}{'%':>9}{'nonlin %':>10}")
    for r in res.rows():
        print(
            f"{r['move']:<10}{r['duration_s']:>8.3f}{r['penalty_s']:>11.3f}"
            f"{r['residual_payload_m']:>12.3e}{r['residual_percent']:>9.3g}"
            f"{r['residual_nonlinear_percent']:>10.3g}"
        )
    fig = res.plot()
    p1 = out / "crane_move.png"
    fig.savefig(p1, dpi=110)
    print(f"wrote {p1}")

    base = PointToPoint(2.0, 0.5, 0.5)
    payloads = np.linspace(50.0, 200.0, 7)
    import matplotlib.pyplot as plt

    fig2, ax = plt.subplots(figsize=(6, 3.5))
    for kind in ("zv", "zvd", "ei"):
        s = Shaper.for_chain(chain, kind, excitation=base)
        sens = payload_sensitivity(chain, s.apply(base), base, payloads)
        ax.semilogy(payloads, 100 * sens.ratio, marker=".", label=kind)
        worst = 100 * sens.ratio.max()
        print(f"{kind}: residual over 50..200 kg at most {worst:.3g} % of the unshaped move's")
    ax.set_xlabel("payload (kg)")
    ax.set_ylabel("residual sway (% of unshaped)")
    ax.legend()
    p2 = out / "crane_move_payload.png"
    fig2.savefig(p2, dpi=110)
    print(f"wrote {p2}")

    zvd = Shaper.for_chain(chain, "zvd", excitation=base)
    r, vv = zvd.sensitivity(span=0.3, num=7)
    print(
        "ZVD residual vibration at frequency errors -30..30 %: "
        + ", ".join(f"{100 * x:.2g} %" for x in vv)
    )
    p3 = out / "crane_move_shaper.png"
    zvd.plot(chain=chain).savefig(p3, dpi=110)
    print(f"wrote {p3}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
