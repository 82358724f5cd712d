"""The locks agree with each other and with pyproject.toml (requirements/README.md)."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PIN = re.compile(r"^([A-Za-z0-9_.\-]+)==([^ \\]+)", re.MULTILINE)


def _pins(name: str) -> dict[str, str]:
    text = (ROOT / "requirements" / name).read_text()
    return {m[1].lower().replace("_", "-"): m[2] for m in PIN.finditer(text)}


@pytest.mark.parametrize("name", ["test.txt", "run.txt"])
def test_every_pin_has_hashes_and_no_local_path(name: str) -> None:
    text = (ROOT / "requirements" / name).read_text()
    blocks = [b for b in re.split(r"\n(?=\S)", text) if PIN.match(b)]
    assert blocks, f"{name} pins nothing"
    assert all("--hash=sha256:" in b for b in blocks)
    assert "file://" not in text and "pendula @" not in text


def test_the_main_job_lock_is_part_of_the_test_lock() -> None:
    run, test = _pins("run.txt"), _pins("test.txt")
    assert {k: test.get(k) for k in run} == run


def test_the_linters_are_pinned_alike_in_pyproject_and_the_lock() -> None:
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    pinned = dict(r.split("==") for r in extras["test"] if "==" in r)
    assert {"ruff", "mypy"} <= set(pinned)
    test = _pins("test.txt")
    assert {k: test[k] for k in pinned} == pinned
