"""Rigid-body fields of Chain: validation, immutability, equality, files, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, ParameterError
from pendula.core.errors import ChainFileError


def rigid_chain() -> Chain:
    return Chain(
        [1.0, 0.5, 2.0],
        [0.3, 0.2, 0.4],
        payload=5.0,
        link_masses=[0.1, 0.0, 0.3],
        link_centers=[0.5, 0.2, 1.0],
        link_inertias=0.002,
        bob_inertias=[1e-3, 0.0, 4e-3],
    )


def test_defaults_are_point_masses() -> None:
    c = Chain.uniform(4, payload=2.0)
    assert not c.is_rigid
    assert c.link_masses.tolist() == [0.0] * 4 and c.link_centers.tolist() == [0.5] * 4
    assert c.link_centers.strides == (0,)  # no memory per link for the defaults
    assert "link" not in repr(c)
    assert "link_masses" not in c.to_dict()


def test_centres_alone_do_not_make_a_chain_rigid() -> None:
    c = Chain.uniform(2).with_(link_centers=0.1)
    assert not c.is_rigid and c != Chain.uniform(2)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"link_masses": -1.0}, "link_masses"),
        ({"link_masses": [0.1, -0.1]}, "link_masses[1]"),
        ({"link_centers": 1.5}, "link_centers"),
        ({"link_centers": [0.5, -0.01]}, "link_centers[1]"),
        ({"link_inertias": np.inf}, "link_inertias"),
        ({"bob_inertias": [0.0, np.nan]}, "bob_inertias[1]"),
        ({"bob_inertias": [0.0, 1.0, 2.0]}, "bob_inertias"),
        ({"link_masses": "0.1"}, "link_masses"),
        ({"link_masses": True}, "link_masses"),
    ],
)
def test_bad_rigid_fields_name_themselves(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError) as err:
        Chain([1.0, 1.0], 1.0, **kwargs)
    assert err.value.name == name


def test_immutable_and_equality() -> None:
    c = rigid_chain()
    assert c.is_rigid
    with pytest.raises(ValueError):
        c.link_masses[0] = 1.0
    d = rigid_chain()
    assert c == d and hash(c) == hash(d)
    assert c != c.with_(bob_inertias=0.0)
    assert c.with_(payload=1.0).link_centers.tolist() == [0.5, 0.2, 1.0]
    assert not c.with_(link_masses=0.0, link_inertias=0.0, bob_inertias=0.0).is_rigid


def test_periodic_tiles_rigid_patterns() -> None:
    c = Chain.periodic(5, [1.0, 0.2], 0.1, payload=3.0, link_masses=[0.01, 0.02])
    assert c.link_masses.tolist() == [0.01, 0.02, 0.01, 0.02, 0.01]
    with pytest.raises(ParameterError):
        Chain.periodic(3, 1.0, link_mass=0.1)


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_file_round_trip(tmp_path, suffix: str) -> None:  # type: ignore[no-untyped-def]
    c = rigid_chain()
    p = c.save(tmp_path / f"c{suffix}")
    assert Chain.load(p) == c


def test_pattern_and_ratio_files(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "p.toml"
    p.write_text("[pattern]\nn = 4\nmasses = [1.0, 0.5]\nbob_inertias = [1e-3, 2e-3]\n")
    assert Chain.load(p).bob_inertias.tolist() == [1e-3, 2e-3, 1e-3, 2e-3]
    p.write_text("[ratios]\nn = 3\nmu = 0.5\nrho = 10.0\n\nlink_masses = 0.1\n")
    with pytest.raises(ChainFileError):  # a key after [ratios] belongs to the table
        Chain.load(p)
    p.write_text("link_masses = 0.1\n[ratios]\nn = 3\nmu = 0.5\nrho = 10.0\n")
    assert Chain.load(p).link_masses.tolist() == [0.1] * 3
    p.write_text("link_masses = 0.1\n[pattern]\nn = 3\n")
    with pytest.raises(ChainFileError, match="inside"):
        Chain.load(p)
    p.write_text("masses = [1.0]\nlengths = 1.0\nlink_centers = 2.0\n")
    with pytest.raises(ChainFileError, match="link_centers"):
        Chain.load(p)


def test_point_mass_forms_refuse_a_rigid_chain() -> None:
    lin = rigid_chain().linear()
    for attr in ("ldl_factors", "springs", "bead_masses", "minv_diagonal"):
        with pytest.raises(ParameterError, match="link_masses"):
            getattr(lin, attr)
    with pytest.raises(ParameterError, match="link_masses"):
        lin.system_tridiagonal()
