"""Notebook views (``_repr_html_``): well-formed HTML, the objects' numbers, escaped text."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from html.parser import HTMLParser

import numpy as np
import pytest

from pendula import Chain, ToneBurst
from pendula.core import html as H

VOID = {"br", "hr", "img", "meta", "link", "input", "col", "rect", "line", "polyline", "path"}
NAME = '<script>alert("x")</script> & co'


class Parsed(HTMLParser):
    """Tables as lists of rows of cell texts; SVG elements; a check that tags nest."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.tables: list[list[list[str]]] = []
        self.cell: list[str] | None = None
        self.svg: list[tuple[str, dict[str, str | None]]] = []
        self.text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self.cell = []
        if "svg" in self.stack or tag == "svg":
            self.svg.append((tag, dict(attrs)))
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if "svg" in self.stack:
            self.svg.append((tag, dict(attrs)))

    def handle_endtag(self, tag: str) -> None:
        if tag in VOID:
            return
        assert self.stack and self.stack[-1] == tag, (self.stack, tag)
        self.stack.pop()
        if tag in ("td", "th") and self.cell is not None:
            self.tables[-1][-1].append("".join(self.cell).strip())
            self.cell = None

    def handle_data(self, data: str) -> None:
        self.text.append(data)
        if self.cell is not None:
            self.cell.append(data)

    def pairs(self) -> dict[str, str]:
        """``label -> value`` of every two-column row."""
        return {r[0]: r[1] for t in self.tables for r in t if len(r) == 2}

    def table_with(self, header: str) -> list[list[str]]:
        return next(t for t in self.tables if t and header in t[0])


def parse(text: str) -> Parsed:
    p = Parsed()
    p.feed(text)
    p.close()
    assert p.stack == [], p.stack
    return p


def close(cell: str, value: float, rel: float | None = None) -> bool:
    """The cell shows ``value``: by default to the 6 significant digits the tables print
    (like with like: the value rounded the same way, not a tolerance spanning the rounding);
    with ``rel``, a value the test recomputes its own way."""
    if rel is None:
        return cell == f"{float(value):.6g}"
    return bool(np.isclose(float(cell), value, rtol=rel, atol=0.0))


CHAINS = {
    "case II": lambda: Chain.from_ratios(15, mu=0.25, rho=1e3),
    "named": lambda: Chain([2.0, 0.5, 3.0], [0.4, 0.1, 0.25], payload=7.5, g=9.7, name=NAME),
    "long": lambda: Chain.periodic(300, masses=[1.0, 0.3], lengths=[0.2, 0.1], payload=50.0),
}


@pytest.fixture(params=list(CHAINS))
def chain(request: pytest.FixtureRequest) -> Chain:
    return CHAINS[request.param]()


def test_chain(chain: Chain) -> None:
    p = parse(chain._repr_html_())
    kv = p.pairs()
    m, ell = np.asarray(chain.masses), np.asarray(chain.lengths)
    assert int(kv["links n"]) == m.size
    assert close(kv["payload (kg)"], chain.payload)
    assert close(kv["total mass (kg)"], float(np.sum(m)) + chain.payload)
    assert close(kv["total length (m)"], float(np.sum(ell)))
    assert close(kv["g (m/s^2)"], chain.g)
    rho = chain.payload / m[0]
    assert close(kv["rho = payload / m1"], rho)
    assert close(kv["omega0 (rad/s)"], float(np.sqrt(rho * chain.g / ell[0])))
    links = p.table_with("link")
    shown = [r for r in links[1:] if len(r) == 3]
    assert len(shown) == min(m.size, H.HEAD_ROWS + H.TAIL_ROWS) or m.size <= 11
    for r in shown:
        i = int(r[0]) - 1
        assert close(r[1], m[i]) and close(r[2], ell[i])
    assert int(shown[-1][0]) == m.size  # the last link is always shown
    if m.size > 11:
        assert any(f"{m.size - H.HEAD_ROWS - H.TAIL_ROWS} more rows" in c for r in links for c in r)


def test_text_is_escaped() -> None:
    chain = CHAINS["named"]()
    text = chain._repr_html_()
    assert "<script>" not in text and "&lt;script&gt;" in text
    assert parse(text).pairs()["name"] == NAME  # the parsed text is the name as given
    frf = chain.frequency_response(np.linspace(0.5, 20, 50))
    assert frf.label == NAME  # the chain's name, carried into the result
    text = frf._repr_html_()
    assert "<script>" not in text and parse(text).pairs()["label"] == NAME
    assert H.table([("a<", "b&")], caption='"c"') == (
        '<table class="pendula"><caption>&quot;c&quot;</caption><tbody>'
        "<tr><th>a&lt;</th><td>b&amp;</td></tr></tbody></table>"
    )


def test_modes(chain: Chain) -> None:
    modes = chain.modes()
    p = parse(modes._repr_html_())
    rows = [r for r in p.table_with("omega (rad/s)")[1:] if len(r) == 4]
    for r in rows:
        k = int(r[0]) - 1
        w = modes.omega[k]
        assert close(r[1], w)
        assert close(r[2], w / (2 * np.pi))
        assert close(r[3], w / chain.omega0)
    assert int(rows[-1][0]) == chain.n and int(p.pairs()["modes"]) == chain.n
    ticks = [a for tag, a in p.svg if tag == "line"]
    assert len(ticks) == chain.n  # one tick per mode on the pole chart


def test_modes_subset_numbered_in_the_whole_spectrum() -> None:
    chain = CHAINS["case II"]()
    modes = chain.modes(k=3)
    rows = [r for r in parse(modes._repr_html_()).table_with("mode")[1:] if len(r) == 4]
    assert [int(r[0]) for r in rows] == [1, 2, 3]


@pytest.mark.parametrize("masses", ["payload", "all"])
def test_frequency_response(masses: str) -> None:
    chain = CHAINS["case II"]()
    om = np.linspace(0.05, 3.5, 3000)
    frf = chain.frequency_response(om, unit="Omega", output="acceleration", masses=masses)
    p = parse(frf._repr_html_())
    kv = p.pairs()
    assert int(kv["frequencies"]) == om.size
    assert close(kv["from (Omega)"], om[0]) and close(kv["to (Omega)"], om[-1])
    # the acceleration output is the ratio of the accelerations, for either input
    assert kv["per cart"] == "either (a ratio of accelerations)"
    assert kv["output"].startswith("acceleration")
    db = 20 * np.log10(np.abs(frf.response))
    levels = [r for r in p.table_with("max dB")[1:] if len(r) == 4]
    for r in levels:
        j = list(frf.masses).index(int(r[0]))
        assert close(r[1], db[:, j].min()) and close(r[2], db[:, j].max())
        assert close(r[3], om[np.argmax(db[:, j])])
    # the gap (held in rad/s) shown in the response's unit, and shaded on the curve
    gap_rows = p.table_with("gap from (Omega)")[1:]
    want = [(lo / chain.omega0, hi / chain.omega0) for lo, hi in chain.band_gaps()]
    got = [c for r in gap_rows for c in r]
    assert got == [f"{x:.6g}" for g in want for x in g]
    shaded = [a for tag, a in p.svg if tag == "rect" and a.get("fill") == "#ddd"]
    assert len(shaded) == len(want)
    (line,) = [a for tag, a in p.svg if tag == "polyline"]
    assert len(str(line["points"]).split()) <= H.SVG_POINTS


def test_frequency_response_with_infinite_and_zero_levels() -> None:
    """At an exact resonance the response is infinite, at a zero 0: the table shows the
    finite extremes and the curve stays drawable."""
    chain = Chain.from_ratios(4, mu=0.5, rho=10.0)
    frf = chain.frequency_response(np.linspace(1, 400, 50))
    resp = frf.response.copy()
    resp[10, 0], resp[20, 0] = np.inf, 0.0
    frf = dataclasses.replace(frf, response=resp)
    p = parse(frf._repr_html_())
    (line,) = [a for tag, a in p.svg if tag == "polyline"]
    assert "nan" not in str(line["points"]) and "inf" not in str(line["points"])
    (row,) = [r for r in p.table_with("max dB")[1:] if len(r) == 4]
    finite = 20 * np.log10(np.abs(np.delete(resp[:, 0], [10, 20])))
    assert close(row[1], finite.min()) and close(row[2], finite.max())


def test_band_gaps() -> None:
    chain = Chain.periodic(60, masses=[1.0, 0.4, 0.15], lengths=[0.3, 0.2, 0.1], payload=500.0)
    gaps = chain.band_gaps()
    assert len(gaps) >= 2
    rows = parse(gaps._repr_html_()).table_with("from (rad/s)")[1:]
    assert len(rows) == len(gaps)
    for r, (lo, hi) in zip(rows, gaps, strict=True):
        want = [lo, hi, lo / 2 / np.pi, hi / 2 / np.pi, lo / gaps.omega0, hi / gaps.omega0]
        assert all(close(c, x) for c, x in zip(r[:6], want, strict=True))
        assert close(r[6], hi / lo)


@pytest.mark.parametrize("nonlinear", [False, True])
def test_simulation(nonlinear: bool) -> None:
    chain = Chain.uniform(5, mass=0.2, length=0.3, payload=2.0)
    t = np.linspace(0, 3, 1501)
    sim = chain.simulate(t, ToneBurst(f0=1.0, cycles=2, amplitude=0.05), nonlinear=nonlinear)
    p = parse(sim._repr_html_())
    kv = p.pairs()
    assert kv["model"] == ("nonlinear" if nonlinear else "linear")
    assert int(kv["samples"]) == t.size and int(kv["links"]) == 5
    assert close(kv["t end (s)"], 3.0)
    assert close(kv["max |angle| (rad)"], float(np.abs(sim.angles).max()))
    # the payload's offset behind the cart, summed here from the angles
    s = np.sin(sim.angles) if nonlinear else sim.angles
    u = (s * 0.3).sum(axis=1)
    assert close(kv["max |payload offset| (m)"], float(np.abs(u).max()), rel=1e-5)
    x = sim.cart_position - u
    assert close(kv["payload travel (m)"], float(x.max() - x.min()), rel=1e-5)
    assert close(kv["cart travel (m)"], float(sim.cart_position.max() - sim.cart_position.min()))


def test_envelope_keeps_the_extremes() -> None:
    x = np.linspace(0, 1, 100_001)
    y = np.sin(40 * x)
    y[12_345] = 9.0
    y[77_777] = -7.0
    ex, ey = H._envelope(x, y)
    assert ex.size <= H.SVG_POINTS and np.all(np.diff(ex) >= 0)
    assert ey.max() == 9.0 and ey.min() == -7.0


def test_views_do_not_import_matplotlib() -> None:
    code = (
        "import sys, numpy as np, pendula\n"
        "c = pendula.Chain.from_ratios(9, mu=0.5, rho=100.0)\n"
        "objs = [c, c.modes(), c.band_gaps(), c.frequency_response(np.linspace(1, 90, 40)),\n"
        "        c.simulate(np.linspace(0, 1, 101), phi0=0.01)]\n"
        "assert all(o._repr_html_().startswith('<div') for o in objs)\n"
        "assert 'matplotlib' not in sys.modules\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
