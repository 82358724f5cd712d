"""Shared fixtures: the paper's chains and random chains."""

from __future__ import annotations

import os
import sys
from pathlib import Path

if "PYTEST_XDIST_WORKER" in os.environ:
    # Under pytest-xdist each worker is one of the machine's cores: the compiled kernels and
    # BLAS run on one thread there (the same code paths; two workers of two threads each on
    # two cores spend their time waiting for each other). Set before numba is imported.
    for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(_var, "1")

import numpy as np
import pytest

from pendula import Chain


@pytest.fixture(autouse=True)
def _close_figures():  # type: ignore[no-untyped-def]
    """Every test starts without open figures (matplotlib warns past 20, and warnings are
    errors here)."""
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20191119)


@pytest.fixture
def case1() -> Chain:
    return Chain.from_ratios(10, rho=1e3)


@pytest.fixture
def case2() -> Chain:
    return Chain.from_ratios(15, mu=0.25, rho=1e3)


@pytest.fixture
def case3() -> Chain:
    return Chain.from_ratios(15, kappa=0.2, rho=1e3)


@pytest.fixture
def experiment() -> Chain:
    return Chain.from_ratios(19, mu=1 / 3.46, rho=16.6)


def random_chain(rng: np.random.Generator, n: int, payload: float | None = None) -> Chain:
    """A chain with random masses, lengths and payload (all different)."""
    masses = rng.uniform(0.3, 2.0, n)
    lengths = rng.uniform(0.2, 1.5, n)
    pay = rng.uniform(0.5, 5.0) if payload is None else payload
    return Chain(masses, lengths, payload=pay, g=9.81)


@pytest.fixture
def make_random_chain(rng: np.random.Generator):  # type: ignore[no-untyped-def]
    def make(n: int, payload: float | None = None) -> Chain:
        return random_chain(rng, n, payload)

    return make


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


# ---------------------------------------------------------------------- bad files (the tables of
# tests/test_bad_inputs*.py)
BAD_FILES: dict[str, bytes] = {
    "binary.toml": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",
    "latin1.toml": "name = 'café'\n[ratios]\nn = 3\n".encode("latin-1"),
    "nul.toml": b"[ratios]\nn = 3\n\x00\n",
    "deep.json": b"[" * 100_000,
    "deep.toml": b"a = " + b"[" * 10_000,
    "n_true.toml": b"[ratios]\nn = true\n",
    "n_float.toml": b"[ratios]\nn = 3.0\n",
    "mu_text.toml": b'[ratios]\nn = 3\nmu = "0.25"\n',
    "mass_text.toml": b'[pattern]\nn = 3\nmasses = [1.0, "2"]\n',
    "length_bool.toml": b"masses = [1.0, 2.0]\nlengths = [1.0, true]\n",
    "name_number.toml": b"name = 5\n[ratios]\nn = 2\n",
    "missing_n.toml": b"[ratios]\nmu = 2.0\n",
    "ratios_value.toml": b"ratios = 3\n",
    "nan_mass.toml": b"masses = [1.0, nan]\nlengths = 1.0\n",
    "inf_g.toml": b"g = inf\n[ratios]\nn = 2\n",
    "unknown.toml": b"colour = 'red'\n[ratios]\nn = 2\n",
    "two_forms.toml": b"masses = [1.0]\nlengths = 1.0\n[ratios]\nn = 2\n",
    "stray_payload.toml": b"payload = 3.0\n[pattern]\nn = 2\n",
    "duplicate.json": b'{"ratios": {"n": 2}, "ratios": {"n": 3}}',
    "list.json": b"[1, 2, 3]",
    "bad_syntax.toml": b"masses = [1, 2\n",
    "surrogate.json": b'{"name": "\\ud800", "ratios": {"n": 2}}',
}
MEASURED: dict[str, bytes] = {
    "nan_rows.csv": b"t,x\n0,0\n0.1,0.001\n0.2,nan\n0.3,0\n0.4,0\n0.5,0\n",
    "empty_cell.csv": b"t,x\n0,0\n0.1,\n0.2,0\n0.3,0\n0.4,0\n",
    "text_cell.csv": b"t,x\n0,0\n0.1,abc\n0.2,0\n0.3,0\n0.4,0\n",
    "ragged.csv": b"0,0\n0.1,0,7\n0.2,0\n0.3,0\n",
    "latin1.csv": "f,db\n1,caf\xe9\n".encode("latin-1"),
    "inf_db.csv": b"f_hz,db\n1,-3\n2,inf\n3,-4\n",
    "good_motion.csv": b"t,x\n0,0\n0.1,0.001\n0.2,0.002\n0.3,0.001\n0.4,0\n",
    "good_db.csv": b"# measured\nf_hz, dB\n1, -3.5\n\n2, -40\n",
}


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    """Every bad file of the tables, plus a good chain (``chain.toml``) and an input chain
    file whose suffix is a data format (``chain.nc``)."""
    out = {}
    for name, data in {**BAD_FILES, **MEASURED}.items():
        (tmp_path / name).write_bytes(data)
        out[name] = tmp_path / name
    good = (EXAMPLES / "crane.toml").read_bytes()
    for name in ("chain.toml", "chain.nc"):
        (tmp_path / name).write_bytes(good)
        out[name] = tmp_path / name
    (tmp_path / "folder.toml").mkdir()
    (tmp_path / "alias.gif").symlink_to(tmp_path / "s.png")  # one file under two names
    out["folder.toml"] = tmp_path / "folder.toml"
    return out
