"""The Chain model: constructors, validation, immutability and files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pendula import Chain, ChainFileError, ParameterError, TooLargeError


def test_constructors_agree() -> None:
    a = Chain.from_ratios(6, mu=0.5, kappa=2.0, rho=10.0, mass=2.0, length=0.5)
    b = Chain.periodic(6, masses=[2.0, 1.0], lengths=[0.5, 1.0], payload=20.0)
    c = Chain([2, 1, 2, 1, 2, 1], [0.5, 1, 0.5, 1, 0.5, 1], payload=20.0)
    assert a == b == c
    assert a.rho == pytest.approx(10.0)
    assert a.omega0 == pytest.approx(math.sqrt(10 * 9.81 / 0.5))


def test_three_link_cell() -> None:
    c = Chain.periodic(7, masses=[1.0, 2.0, 3.0], lengths=[0.1, 0.2, 0.3])
    assert c.masses.tolist() == [1, 2, 3, 1, 2, 3, 1]
    assert c.lengths.tolist() == pytest.approx([0.1, 0.2, 0.3, 0.1, 0.2, 0.3, 0.1])


def test_hanging_masses_and_tensions() -> None:
    c = Chain([1.0, 2.0, 3.0], 1.0, payload=4.0, g=10.0)
    assert c.hanging_masses.tolist() == [10.0, 9.0, 7.0]
    assert c.tensions.tolist() == [100.0, 90.0, 70.0]
    assert c.total_mass == 10.0


def test_immutable() -> None:
    c = Chain.uniform(3)
    with pytest.raises(ValueError):
        c.masses[0] = 5.0
    with pytest.raises(AttributeError):
        c.payload = 3.0  # type: ignore[misc]
    d = c.with_(payload=2.0)
    assert c.payload == 0.0 and d.payload == 2.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"masses": [1.0, -1.0], "lengths": 1.0}, "masses[1]"),
        ({"masses": [1.0, 0.0], "lengths": 1.0}, "masses[1]"),
        ({"masses": [1.0, np.nan], "lengths": 1.0}, "masses[1]"),
        ({"masses": [1.0, np.inf], "lengths": 1.0}, "masses[1]"),
        ({"masses": [1.0, 1.0], "lengths": [1.0, 0.0]}, "lengths[1]"),
        ({"masses": [1.0, 1.0], "lengths": -2.0}, "lengths"),
        ({"masses": [1.0, 1.0], "lengths": [1.0, 1.0, 1.0]}, "lengths"),
        ({"masses": [1.0], "lengths": 1.0, "payload": -1.0}, "payload"),
        ({"masses": [1.0], "lengths": 1.0, "payload": np.nan}, "payload"),
        ({"masses": [1.0], "lengths": 1.0, "g": 0.0}, "g"),
        ({"masses": [], "lengths": 1.0}, "masses"),
        ({"masses": "abc", "lengths": 1.0}, "masses"),
    ],
)
def test_bad_parameters_name_themselves(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError) as info:
        Chain(**kwargs)
    assert str(info.value).startswith(name)
    assert "must be" in str(info.value)


@pytest.mark.parametrize("n", [0, -3, 2.5, "4"])
def test_bad_n(n: object) -> None:
    with pytest.raises(ParameterError, match="^n must be an integer"):
        Chain.uniform(n)  # type: ignore[arg-type]


def test_too_large_chain() -> None:
    with pytest.raises(ParameterError, match="n must be"):
        Chain.uniform(10**9)


def test_dense_mass_matrix_refused_when_huge() -> None:
    with pytest.raises(TooLargeError, match="GiB"):
        Chain.uniform(10**6).linear().mass_matrix()


def test_with_rejects_unknown_keyword() -> None:
    with pytest.raises(ParameterError, match="with_"):
        Chain.uniform(2).with_(mass=3)


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_file_round_trip(tmp_path, make_random_chain, suffix: str) -> None:  # type: ignore[no-untyped-def]
    c = make_random_chain(5).with_(name="my chain")
    path = c.save(tmp_path / f"c{suffix}")
    d = Chain.load(path)
    assert d == c and d.name == "my chain"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("[ratios]\nn = 3\nmuu = 2\n", "unknown key 'ratios.muu'"),
        ("[ratios]\nn = 3\nmu = -2\n", "mu must be"),
        ("masses = [1, 2]\n", "needs 'lengths'"),
        ("masses = [1, 2]\nlengths = 1\n[ratios]\nn = 2\n", "exactly one"),
        ("masses = [1, 2\n", "not valid TOML"),
        ("[pattern]\nn = 0\n", "n must be"),
        ("[pattern]\nn = 3\nmasses = 'x'\n", "pattern.masses"),
        ("masses = [1, 2]\nlengths = [1, 2, 3]\n", "lengths must be"),
        ("colour = 'red'\n[ratios]\nn = 2\n", "unknown key 'colour'"),
    ],
)
def test_bad_chain_files(tmp_path, text: str, match: str) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "c.toml"
    p.write_text(text)
    with pytest.raises(ChainFileError, match=match):
        Chain.load(p)


def test_missing_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ChainFileError, match="not found"):
        Chain.load(tmp_path / "none.toml")


def test_json_pattern_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "c.json"
    p.write_text(json.dumps({"pattern": {"n": 4, "masses": [1, 2], "payload": 3}}))
    assert Chain.load(p) == Chain.periodic(4, [1, 2], 1.0, payload=3)


def test_omega0_without_payload() -> None:
    c = Chain.uniform(3, length=2.0)
    assert c.rho == 0.0
    assert c.omega0 == pytest.approx(math.sqrt(9.81 / 2.0))


def test_files_are_written_atomically_with_normal_permissions(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import os
    import stat

    from pendula.core.atomic import write_with

    c = Chain.uniform(3)
    path = c.save(tmp_path / "c.toml")
    assert stat.S_IMODE(os.stat(path).st_mode) & 0o044  # readable by others (umask allowing)

    def crash(tmp):  # type: ignore[no-untyped-def]
        tmp.write_text("half")
        raise RuntimeError("crash while writing")

    with pytest.raises(RuntimeError):
        write_with(path, crash)
    assert Chain.load(path) == c  # the old file is intact
    assert [p.name for p in tmp_path.iterdir()] == ["c.toml"]  # no leftovers


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda c: c.modes(k=0), "k"),
        (lambda c: c.modes(band=(2.0, 1.0)), "band"),
        (lambda c: c.modes(k=2, band=(0.0, 1.0)), "k and band"),
        (lambda c: c.sturm_count([-1.0]), "frequency"),
        (lambda c: c.sturm_count(1.0, unit="rpm"), "unit"),
        (lambda c: c.simulate([0.0, 0.1, 0.2], phi0=np.nan), "phi0"),
        (lambda c: c.with_(payload=0).band_gaps(), "payload"),
    ],
)
def test_analysis_arguments_are_validated(call, name: str) -> None:  # type: ignore[no-untyped-def]
    chain = Chain.from_ratios(6, mu=0.5, rho=10.0)
    with pytest.raises(ParameterError) as info:
        call(chain)
    assert str(info.value).startswith(name)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"alpha": -1.0}, "alpha"),
        ({"beta": np.inf}, "beta"),
        ({"zeta": 1.5}, "zeta"),
        ({"joints": [-0.1]}, "joints"),
        ({"zeta": 0.1, "alpha": 0.1}, "zeta"),
    ],
)
def test_damping_validation(kwargs: dict, name: str) -> None:
    from pendula import Damping

    with pytest.raises(ParameterError) as info:
        Damping(**kwargs)
    assert str(info.value).startswith(name)


# ---------------------------------------------------------------------- save/load round trips
_positive = st.floats(min_value=1e-300, max_value=1e300, allow_nan=False, allow_infinity=False)


@st.composite
def _chains(draw: st.DrawFn) -> Chain:
    n = draw(st.integers(1, 6))
    masses = draw(st.lists(_positive, min_size=n, max_size=n))
    lengths = draw(st.one_of(_positive, st.lists(_positive, min_size=n, max_size=n)))
    payload = draw(st.one_of(st.just(0.0), _positive))
    g = draw(_positive)
    name = draw(st.text(max_size=40))  # any text: controls, quotes, newlines, emoji, any plane
    return Chain(masses, lengths, payload=payload, g=g, name=name)


@settings(max_examples=150, derandomize=True, deadline=None, database=None)
@given(chain=_chains(), suffix=st.sampled_from([".toml", ".json"]))
def test_save_load_round_trip_for_any_chain_and_name(chain: Chain, suffix: str) -> None:
    import tempfile
    import tomllib

    with tempfile.TemporaryDirectory() as d:
        path = chain.save(Path(d) / f"c{suffix}")
        text = path.read_text(encoding="utf-8")
        if suffix == ".toml":  # valid TOML by the standard library's own parser
            assert tomllib.loads(text).get("name", "") == chain.name
        back = Chain.load(path)
    assert back == chain and back.name == chain.name
    assert back.masses.tolist() == chain.masses.tolist()  # bit for bit


@pytest.mark.parametrize(
    "name",
    [
        "\U0001f600 emoji",  # outside the Basic Multilingual Plane (was written as \ud83d\ude00)
        'quote " and backslash \\ and \\u0041',
        "new\nline\r\ttab\x00nul\x1b[31mescape\x7f",
        "\u2028line separator\ufeffbom",
        "\U0010fffd last plane",
    ],
)
def test_save_load_hard_names(tmp_path, name: str) -> None:  # type: ignore[no-untyped-def]
    c = Chain.uniform(2, payload=1.0).with_(name=name)
    for suffix in (".toml", ".json"):
        assert Chain.load(c.save(tmp_path / f"c{suffix}")).name == name


def test_unpaired_surrogate_name_is_refused_and_nothing_written(tmp_path) -> None:  # type: ignore[no-untyped-def]
    c = Chain.uniform(2).with_(name="half \ud83d of an emoji")
    for suffix in (".toml", ".json"):
        with pytest.raises(ParameterError, match="^name must be text without unpaired"):
            c.save(tmp_path / f"c{suffix}")
    assert list(tmp_path.iterdir()) == []
