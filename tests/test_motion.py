"""Command shapers against their closed forms, an impulse-response integration and the
exact transforms of the cart motions."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.integrate import IntegrationWarning, quad, solve_ivp

from pendula.core.errors import ParameterError
from pendula.motion import PiecewiseAcceleration, Shaper, acceleration_transform
from pendula.time.excitations import PointToPoint, Sampled

ZETAS = [0.0, 0.02, 0.1, 0.3]


def _k(z: float) -> float:
    return float(np.exp(-z * np.pi / np.sqrt(1 - z * z)))


@pytest.mark.parametrize("zeta", ZETAS)
@pytest.mark.parametrize("omega", [0.7, 3.0])
def test_zv_closed_form(omega: float, zeta: float) -> None:
    s = Shaper.zv(omega, zeta)
    k = _k(zeta)
    wd = omega * np.sqrt(1 - zeta**2)
    np.testing.assert_allclose(s.times, [0.0, np.pi / wd], rtol=1e-14)
    np.testing.assert_allclose(s.amplitudes, [1 / (1 + k), k / (1 + k)], rtol=1e-14)
    assert s.duration == pytest.approx(np.pi / wd)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-15)
    assert s.residual_vibration(omega, zeta) < 1e-14


@pytest.mark.parametrize("zeta", ZETAS)
def test_zvd_closed_form(zeta: float) -> None:
    omega = 2.3
    s = Shaper.zvd(omega, zeta)
    k = _k(zeta)
    wd = omega * np.sqrt(1 - zeta**2)
    np.testing.assert_allclose(s.times, [0.0, np.pi / wd, 2 * np.pi / wd], rtol=1e-14)
    np.testing.assert_allclose(s.amplitudes, np.array([1, 2 * k, k * k]) / (1 + k) ** 2, rtol=1e-14)
    assert s.residual_vibration(omega, zeta) < 1e-14
    # zero slope too: V is flat to second order at the design frequency
    h = 1e-4 * omega
    assert s.residual_vibration(omega + h, zeta) < 1e-6


def test_undamped_sensitivity_curves() -> None:
    """The textbook curves: V_ZV = |cos(pi r / 2)|, V_ZVD = cos^2(pi r / 2), r = w / w0."""
    w0 = 1.7
    r = np.linspace(0.0, 3.0, 601)
    np.testing.assert_allclose(
        Shaper.zv(w0).residual_vibration(r * w0), np.abs(np.cos(np.pi * r / 2)), atol=1e-14
    )
    np.testing.assert_allclose(
        Shaper.zvd(w0).residual_vibration(r * w0), np.cos(np.pi * r / 2) ** 2, atol=1e-14
    )
    x, vv = Shaper.zv(w0).sensitivity(span=0.5, num=11)
    np.testing.assert_allclose(vv, np.abs(np.cos(np.pi * x / 2)), atol=1e-14)


def _impulse_amplitude(times: np.ndarray, amps: np.ndarray, w: float, z: float) -> float:
    """Residual amplitude of a damped oscillator hit by the impulses (velocity jumps),
    integrated numerically, over that of one unit impulse given at the last impulse's
    time (Singer & Seering's normalisation: ``V = exp(-zeta w t_N) sqrt(C^2 + S^2)``)."""
    wd = w * np.sqrt(1 - z * z)
    y = np.zeros(2)
    t_prev = 0.0
    for ti, ai in zip(times, amps, strict=True):
        if ti > t_prev:
            sol = solve_ivp(
                lambda _t, s: [s[1], -2 * z * w * s[1] - w * w * s[0]],
                (t_prev, ti),
                y,
                rtol=1e-12,
                atol=1e-14,
            )
            y = sol.y[:, -1]
        y = y + np.array([0.0, ai])
        t_prev = ti
    # free vibration from t_N: q = e^{-z w (t - t_N)} (c1 cos + c2 sin)(wd (t - t_N))
    c1 = y[0]
    c2 = (y[1] + z * w * y[0]) / wd
    amp = np.hypot(c1, c2)
    ref = 1 / wd  # a unit impulse at t_N
    return float(amp / ref)


@pytest.mark.parametrize("kind", ["zv", "zvd", "ei", "ei2"])
@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_residual_vibration_against_integration(kind: str, zeta: float) -> None:
    s = Shaper.single(kind, 2.0, zeta)
    for w in (1.3, 2.0, 2.9):
        expected = _impulse_amplitude(s.times, s.amplitudes, w, zeta)
        assert s.residual_vibration(w, zeta) == pytest.approx(expected, rel=1e-7, abs=1e-9)


def test_ei_undamped_closed_form() -> None:
    s = Shaper.ei(2.0, 0.0, tolerance=0.05)
    np.testing.assert_allclose(s.times, [0, np.pi / 2, np.pi], rtol=1e-14)
    np.testing.assert_allclose(s.amplitudes, [1.05 / 4, 0.95 / 2, 1.05 / 4], rtol=1e-14)
    assert s.residual_vibration(2.0) == pytest.approx(0.05, abs=1e-14)


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.15])
@pytest.mark.parametrize("tol", [0.03, 0.05, 0.1])
def test_ei_conditions(zeta: float, tol: float) -> None:
    """EI: V = tol at the design frequency, a local maximum there, zeros on both sides."""
    w = 2.0
    s = Shaper.ei(w, zeta, tolerance=tol)
    assert s.residual_vibration(w, zeta) == pytest.approx(tol, abs=1e-8)
    assert np.all(s.residual_vibration(w * np.array([0.99, 1.01]), zeta) < tol)
    low = np.linspace(0.6, 1.0, 40001) * w
    high = np.linspace(1.0, 1.4, 40001) * w
    assert s.residual_vibration(low, zeta).min() < 1e-4
    assert s.residual_vibration(high, zeta).min() < 1e-4
    # wider than ZVD at the tolerance level
    r = np.linspace(0.5, 1.5, 20001) * w
    ei_band = np.ptp(r[s.residual_vibration(r, zeta) <= tol])
    zvd_band = np.ptp(r[Shaper.zvd(w, zeta).residual_vibration(r, zeta) <= tol])
    assert ei_band > 1.2 * zvd_band


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_two_hump_ei(zeta: float) -> None:
    w, tol = 2.0, 0.05
    s = Shaper.ei(w, zeta, tolerance=tol, humps=2)
    assert s.residual_vibration(w, zeta) < 1e-8
    r = np.linspace(0.6, 1.4, 80001) * w
    vv = s.residual_vibration(r, zeta)
    peaks = np.flatnonzero((vv[1:-1] > vv[:-2]) & (vv[1:-1] > vv[2:])) + 1
    assert peaks.size == 2 and r[peaks[0]] < w < r[peaks[1]]  # one hump on each side
    np.testing.assert_allclose(vv[peaks], tol, atol=1e-6)


def test_convolution_cancels_both_modes() -> None:
    s = Shaper.zv(1.0) * Shaper.zvd(5.0, 0.02)
    assert s.amplitudes.sum() == pytest.approx(1.0)
    assert s.times.size == 6
    assert s.residual_vibration(1.0) < 1e-14
    assert s.residual_vibration(5.0, 0.02) < 1e-14
    assert s.duration == pytest.approx(np.pi + 2 * np.pi / (5 * np.sqrt(1 - 0.02**2)))


def test_residual_vibration_vectorised() -> None:
    s = Shaper.zvd(2.0)
    w = np.linspace(0.1, 5, 12).reshape(3, 4)
    out = s.residual_vibration(w)
    assert out.shape == (3, 4)
    np.testing.assert_allclose(out.ravel(), [float(s.residual_vibration(x)) for x in w.ravel()])


@pytest.mark.parametrize(
    "call",
    [
        lambda: Shaper.zv(-1.0),
        lambda: Shaper.zv(0.0),
        lambda: Shaper.zv(1.0, 1.0),
        lambda: Shaper.zv(1.0, -0.1),
        lambda: Shaper.zv(float("nan")),
        lambda: Shaper.ei(1.0, tolerance=0.7),
        lambda: Shaper.ei(1.0, humps=3),
        lambda: Shaper.single("zz", 1.0),
        lambda: Shaper([0.0, 1.0], [0.5, 0.6]),
        lambda: Shaper.zv(1.0).residual_vibration([-1.0]),
        lambda: Shaper.zv(1.0).apply("move"),  # type: ignore[arg-type]
    ],
)
def test_bad_inputs(call) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError):
        call()


# ---------------------------------------------------------------------- shaped motions
def _quad_transform(exc, p: complex, t_end: float) -> complex:  # type: ignore[no-untyped-def]
    def f(t: float, part: int) -> float:
        val = exc.acceleration(np.array([t]))[0] * np.exp(-p * t)
        return float(val.real if part == 0 else val.imag)

    # quad's default 1.5e-8 per panel made the reference the larger error (7.9e-8 on the
    # shaped move's 12 acceleration steps); at these tolerances it warns of round-off where a
    # step falls inside a panel, and the comparison below measures what it reaches
    brk = np.linspace(0, t_end, 400)
    kw = {"limit": 200, "epsabs": 1e-14, "epsrel": 1e-13}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        pairs = list(zip(brk[:-1], brk[1:], strict=True))
        re = sum(quad(f, a, b, args=(0,), **kw)[0] for a, b in pairs)
        im = sum(quad(f, a, b, args=(1,), **kw)[0] for a, b in pairs)
    return complex(re, im)


def _moves() -> dict[str, object]:
    rng = np.random.default_rng(3)
    ts = np.linspace(0, 4, 81)
    pos = np.cumsum(np.abs(rng.normal(size=ts.size))) * 0.01
    return {
        "p2p": PointToPoint(2.0, 0.5, 0.5, t0=0.3),
        "triangular": PointToPoint(0.1, 0.5, 0.5),
        "shaped": Shaper.zvd(1.5).apply(PointToPoint(1.0, 0.4, 0.8)),
        "piecewise": PiecewiseAcceleration([0.5, 0.2, -0.3, -0.4], 3.0),
        "sampled_pos": Sampled(ts, pos),
        "sampled_acc": Sampled(ts, np.sin(ts) * 0.2, kind="acceleration"),
    }


@pytest.mark.parametrize("name", list(_moves()))
def test_acceleration_transform_against_quadrature(name: str) -> None:
    exc = _moves()[name]
    from pendula.motion.shaped import support

    end = support(exc)[1]  # type: ignore[arg-type]
    for p in (1.3j, 0.1 + 2.0j, -0.05 + 0.7j):
        expected = _quad_transform(exc, p, end + 0.5)
        got = complex(acceleration_transform(exc, p))  # type: ignore[arg-type]
        # measured <= 8.2e-10 (triangular: the quadrature's own error, the closed form agrees
        # with 40 digits to 1e-16), 8.2e-13 for the others: 1e-8 is a 12x margin
        assert abs(got - expected) < 1e-8 * max(1.0, abs(expected)), (p, got, expected)


def test_shaped_move_kinematics() -> None:
    base = PointToPoint(2.0, 0.5, 0.5)
    s = Shaper.zvd(1.2) * Shaper.zv(7.0)
    mv = s.apply(base)
    t = np.linspace(0, mv.duration + 1, 3001)
    x, vel, a = mv.position(t), mv.velocity(t), mv.acceleration(t)
    assert x[-1] == pytest.approx(2.0)
    assert vel[-1] == 0 and a[-1] == 0
    assert np.abs(vel).max() <= 0.5 + 1e-12 and np.abs(a).max() <= 0.5 + 1e-12
    # the sum of delayed copies, directly
    direct = sum(ai * base.position(t - ti) for ti, ai in zip(s.times, s.amplitudes, strict=True))
    np.testing.assert_allclose(x, direct, atol=1e-14)
    assert mv.duration == pytest.approx(base.duration + s.duration)
    assert mv.max_frequency() == base.max_frequency()


def test_piecewise_acceleration_kinematics() -> None:
    mv = PiecewiseAcceleration([1.0, 0.0, -1.0], 3.0)
    assert mv.distance == pytest.approx(2.0)
    t = np.array([-1.0, 0.5, 1.0, 2.5, 3.0, 5.0])
    np.testing.assert_allclose(mv.position(t), [0, 0.125, 0.5, 1.875, 2.0, 2.0])
    np.testing.assert_allclose(mv.velocity(t), [0, 0.5, 1.0, 0.5, 0.0, 0.0])
    np.testing.assert_allclose(mv.acceleration(t), [0, 1, 0, -1, 0, 0])


def test_shaper_plot_and_export() -> None:
    import matplotlib.pyplot as plt

    from pendula import Chain

    c = Chain.from_ratios(8, mu=0.25, rho=100.0)
    s = Shaper.for_chain(c, "zvd", modes=[0, 1])
    fig = s.plot(chain=c)
    assert len(fig.axes[0].child_axes) == 1  # the impulses, inset
    plt.close(fig)
    ds = s.to_xarray()
    np.testing.assert_allclose(ds["amplitude"].values, s.amplitudes)
    assert ds["amplitude"].sum() == pytest.approx(1.0)
    assert "zvd" in repr(s)


@pytest.mark.parametrize(
    ("omegas", "zetas", "d"),
    [([2.0], 0.0, 0), ([2.0], 0.1, 1), ([1.59, 9.96], 0.0, 0), ([1.0, 1.3], [0.05, 0.02], 1)],
)
def test_simultaneous_shaper(omegas: list[float], zetas, d: int) -> None:  # type: ignore[no-untyped-def]
    s = Shaper.simultaneous(omegas, zetas, derivatives=d)
    zz = np.broadcast_to(np.asarray(zetas, dtype=float), (len(omegas),))
    conv = Shaper.zvd(omegas[0], zz[0], d) if d else Shaper.zv(omegas[0], zz[0])
    for w, z in zip(omegas[1:], zz[1:], strict=True):
        conv = conv * (Shaper.zvd(w, z, d) if d else Shaper.zv(w, z))
    for w, z in zip(omegas, zz, strict=True):
        assert s.residual_vibration(w, z) < 1e-9
        if d:  # zero slope: second-order flat
            assert s.residual_vibration(w * 1.001, z) < 1e-5
    assert np.all(s.amplitudes > 0) and s.amplitudes.sum() == pytest.approx(1.0)
    assert s.duration <= conv.duration * (1 + 2e-3)
    if len(omegas) == 1:  # one mode: the ZV / ZVD closed-form duration (d + 1) pi / omega_d
        wd = omegas[0] * np.sqrt(1 - zz[0] ** 2)
        assert s.duration == pytest.approx((d + 1) * np.pi / wd, rel=2e-3)
