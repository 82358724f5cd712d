"""Bad inputs of the time domain (issue 11): each is refused with an exception naming the
parameter, before any work, never a NaN result, a hang or a numpy traceback."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pendula import Chain, Damping, ParameterError
from pendula.core.errors import TooLargeError
from pendula.time import excitations as ex

T = np.linspace(0, 1, 11)

# (keyword arguments of simulate, the parameter the message must name)
BAD_SIMULATE: list[tuple[dict[str, Any], str]] = [
    ({"t": [0.0]}, "t must be"),
    ({"t": []}, "t must be"),
    ({"t": [0.0, np.nan, 2.0]}, r"t\[1\]"),
    ({"t": [0.0, np.inf]}, r"t\[1\]"),
    ({"t": "abc"}, "t must be"),
    ({"t": [0.0, 1.0, 1.5]}, "t must be uniformly"),
    ({"t": [1.0, 0.0]}, "t must be uniformly"),
    ({"method": "dop853", "rtol": np.nan}, "rtol"),
    ({"method": "dop853", "atol": np.nan}, "atol"),
    ({"nonlinear": True, "rtol": np.nan}, "rtol"),
    ({"nonlinear": True, "atol": np.nan}, "atol"),
    ({"method": "dop853", "rtol": -1e-6}, "rtol"),
    ({"method": "dop853", "rtol": 1e-20}, "rtol"),
    ({"method": "dop853", "rtol": np.inf}, "rtol"),
    ({"method": "dop853", "atol": 0.0}, "atol"),
    ({"method": "dop853", "atol": "small"}, "atol"),
    ({"rtol": None}, "rtol"),
    ({"phase_error": 0.0}, "phase_error"),
    ({"phase_error": np.nan}, "phase_error"),
    ({"phase_error": 2.0}, "phase_error"),
    ({"substeps": 0}, "substeps"),
    ({"substeps": 2.5}, "substeps"),
    ({"substeps": "many"}, "substeps"),
    ({"method": "euler"}, "method"),
    ({"method": 3}, "method"),
    ({"method": "newmark", "nonlinear": True}, "method"),
    ({"method": "rk4"}, "method"),
    ({"nonlinear": "yes"}, "nonlinear"),
    ({"phi0": np.nan}, "phi0"),
    ({"phi0": "tilted"}, "phi0"),
    ({"phi0": [0.1, 0.2]}, "phi0"),
    ({"phi0": [[0.1, 0.2, 0.3]]}, "phi0"),
    ({"dphi0": np.inf}, "dphi0"),
    ({"damping": Damping.modal(0.1)}, "damping"),
    ({"damping": Damping(drag=[0.1, 0.2])}, "drag"),
    ({"damping": Damping(joints=[0.1, 0.2])}, "joints"),
    ({"damping": Damping(alpha=0.1), "nonlinear": True}, "damping"),
    ({"damping": "heavy"}, "damping"),
    ({"excitation": 3.0}, "excitation"),
    ({"progress": 5}, "progress"),
]


@pytest.mark.parametrize(("kwargs", "name"), BAD_SIMULATE, ids=[str(k) for k, _ in BAD_SIMULATE])
def test_simulate_refuses(kwargs: dict[str, Any], name: str) -> None:
    chain = Chain.uniform(3, payload=1.0)
    kw = {"t": T, **kwargs}
    t = kw.pop("t")
    with pytest.raises(ParameterError, match=name) as info:
        chain.simulate(t, **kw)
    assert "\n" not in str(info.value)


# (constructor, arguments, the parameter the message must name)
BAD_EXCITATIONS: list[tuple[Any, dict[str, Any], str]] = [
    (ex.Harmonic, {"frequency": np.nan}, "frequency"),
    (ex.Harmonic, {"frequency": 0.0}, "frequency"),
    (ex.Harmonic, {"frequency": 1.0, "amplitude": np.nan}, "amplitude"),
    (ex.Harmonic, {"frequency": 1.0, "amplitude": np.inf}, "amplitude"),
    (ex.Harmonic, {"frequency": 1.0, "phase": np.inf}, "phase"),
    (ex.Harmonic, {"frequency": 1.0, "phase": "east"}, "phase"),
    (ex.Harmonic, {"frequency": True}, "frequency"),
    (ex.ToneBurst, {"f0": -1.0}, "f0"),
    (ex.ToneBurst, {"f0": 1.0, "cycles": 0}, "cycles"),
    (ex.ToneBurst, {"f0": 1.0, "amplitude": np.nan}, "amplitude"),
    (ex.ToneBurst, {"f0": 1.0, "t0": np.nan}, "t0"),
    (ex.ToneBurst, {"f0": 1.0, "t0": np.inf}, "t0"),
    (ex.Sweep, {"f_start": np.nan, "f_end": 2.0, "duration": 1.0}, "f_start"),
    (ex.Sweep, {"f_start": 1.0, "f_end": np.inf, "duration": 1.0}, "f_end"),
    (ex.Sweep, {"f_start": 1.0, "f_end": 2.0, "duration": 0.0}, "duration"),
    (ex.Sweep, {"f_start": 1.0, "f_end": 2.0, "duration": 1.0, "amplitude": np.inf}, "amplitude"),
    (ex.Sweep, {"f_start": 1.0, "f_end": 2.0, "duration": 1.0, "kind": "cubic"}, "kind"),
    (ex.Pulse, {"f_peak": 0.0}, "f_peak"),
    (ex.Pulse, {"f_peak": 1.0, "amplitude": np.nan}, "amplitude"),
    (ex.Pulse, {"f_peak": 1.0, "t0": np.inf}, "t0"),
    (ex.PointToPoint, {"distance": np.nan, "v_max": 1.0, "a_max": 1.0}, "distance"),
    (ex.PointToPoint, {"distance": 1.0, "v_max": 0.0, "a_max": 1.0}, "v_max"),
    (ex.PointToPoint, {"distance": 1.0, "v_max": 1.0, "a_max": np.inf}, "a_max"),
    (ex.PointToPoint, {"distance": 1.0, "v_max": 1.0, "a_max": 1.0, "t0": np.nan}, "t0"),
    (ex.Sampled, {"t": [0, 1, 2, np.nan], "values": [0, 1, 2, 3]}, r"t\[3\]"),
    (ex.Sampled, {"t": [0, 1, 2, 3], "values": [0, np.nan, 2, 3]}, r"values\[1\]"),
    (ex.Sampled, {"t": [0, 1, 2], "values": [0, 1, 2]}, "t, values"),
    (ex.Sampled, {"t": [0, 1, 2, 3], "values": [0, 1, 2, 3], "kind": "jerk"}, "kind"),
]


@pytest.mark.parametrize(
    ("make", "kwargs", "name"),
    BAD_EXCITATIONS,
    ids=[f"{m.__name__}{k}" for m, k, _ in BAD_EXCITATIONS],
)
def test_excitation_parameters_refused(make: Any, kwargs: dict[str, Any], name: str) -> None:
    with pytest.raises(ParameterError, match=name) as info:
        make(**kwargs)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("level", [0.0, 1.0, np.nan, "high"])
def test_max_frequency_level_refused(level: Any) -> None:
    with pytest.raises(ParameterError, match="level"):
        ex.Pulse(f_peak=1.0).max_frequency(level)


@pytest.mark.parametrize(
    ("rows", "line"),
    [
        ("t,x\n0,0\n1,1\nnan,2\n3,3\n4,4\n", "line 4"),
        ("t,x\n0,0\n1,nan\n2,2\n3,3\n4,4\n", "line 3"),
        ("t,x\n0,0\n1,1\n2,\n3,3\n4,4\n", "line 4"),
        ("t,x\n0,0\n1,1\n2,two\n3,3\n4,4\n", "line 4"),
        ("0,0\n1,1\n2,2\n3,inf\n4,4\n", "line 4"),
    ],
)
def test_csv_with_bad_rows_is_refused(tmp_path, rows: str, line: str) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "cart.csv"
    p.write_text(rows)
    with pytest.raises(ParameterError, match=line):
        ex.Sampled.from_csv(p)


def test_csv_header_comments_and_latin1(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "cart.csv"
    p.write_text("# cart\nt,x\n\n0,0\n1,1\n2,4\n3,9\n")
    s = ex.Sampled.from_csv(p)
    assert s.t.tolist() == [0, 1, 2, 3]
    p.write_bytes("t,x é\n0,0\n".encode("latin-1"))
    with pytest.raises(ParameterError, match="path"):
        ex.Sampled.from_csv(p)


def test_memory_guards(monkeypatch: pytest.MonkeyPatch) -> None:
    big = Chain.uniform(10**6, mass=1.0, length=1.0)
    with pytest.raises(TooLargeError, match="GiB.*fewer samples"):
        big.simulate(np.linspace(0, 1, 1001))
    from pendula.core import units

    # n = 5 with 1e8 samples needs ~22 GiB: the same check at 1/1e4 of the size and limit
    monkeypatch.setattr(units, "MEMORY_LIMIT_BYTES", units.MEMORY_LIMIT_BYTES // 10**4)
    with pytest.raises(TooLargeError, match=r"simulate \(10000 samples x 5 links\)"):
        Chain.uniform(5).simulate(np.linspace(0, 1, 10**4), method="dop853")
    with pytest.raises(TooLargeError, match="rk4"):
        Chain.uniform(5).simulate(T, nonlinear=True, method="rk4", substeps=10**6)


def test_dispersion_memory_guard() -> None:
    from pendula import dispersion

    with pytest.raises(TooLargeError, match=r"nbeta=1000000000.*GiB.*fewer wavenumbers"):
        dispersion(Chain.from_ratios(20, mu=0.25, rho=1e3), nbeta=1e9)


def test_large_spin_rk4_stops_with_the_remedy() -> None:
    chain = Chain.uniform(3, mass=1.0, length=1.0)
    t = np.linspace(0, 10, 1001)
    with pytest.raises(ParameterError, match=r'substeps.*\(>= \d+\), or method="dop853"'):
        chain.simulate(t, nonlinear=True, method="rk4", dphi0=200.0)
    sim = chain.simulate(t, nonlinear=True, method="rk4", dphi0=200.0, substeps=10)
    assert np.isfinite(sim.angles).all()
    assert sim.energy_drift() < 1e-6


def test_rk4_stops_when_the_motion_speeds_up() -> None:
    """At rest the step passes; a violent cart move spins the chain up mid-run."""
    chain = Chain.uniform(2, mass=1.0, length=0.5)
    w_top = float(chain.modes().omega[-1])
    t = np.arange(201) * (2.0 / w_top)  # h w_top = 2 < 2.5 at rest
    kick = ex.ToneBurst(f0=w_top / (2 * np.pi), cycles=2, amplitude=20.0, t0=2.0)
    with pytest.raises(ParameterError, match=r"at t=[1-9].*rad/s"):
        chain.simulate(t, kick, nonlinear=True, method="rk4")


def test_grid_of_one_point_refused_by_every_method() -> None:
    for kw in ({}, {"method": "dop853"}, {"nonlinear": True, "method": "rk4"}):
        with pytest.raises(ParameterError, match="at least 2"):
            Chain.uniform(2).simulate([0.0], **kw)
