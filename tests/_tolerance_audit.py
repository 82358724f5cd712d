"""Opt-in tolerance audit: how close does each numeric comparison come to its bound?

Loaded by ``tests/conftest.py`` only when the environment variable ``PENDULA_TOLERANCE_AUDIT``
names an output file (without it this module is not even imported). It wraps

* ``numpy.testing.assert_allclose``, ``numpy.allclose`` and ``numpy.isclose`` (bound
  ``|actual - desired| <= atol + rtol * |desired|``, element by element), and
* ``pytest.approx`` (``ApproxScalar.__eq__``, which every approx of a sequence, mapping or
  array calls once per element; bound ``approx(...).tolerance``),

and records, for each call made directly by a test file or a doctest: the test's node id, the
file:line of the call, the observed error and allowed tolerance at the worst element and their
ratio (observed / allowed; 0 when equal, inf when the bound is 0 and the values differ).

With ``-o enable_assertion_pass_hook=true`` it also records plain ``assert a < b`` comparisons
(``<``, ``<=``, ``>``, ``>=`` between two floats or arithmetic of floats such as
``1e-13 * norm``, from pytest's explanation of the passing assertion; not chained or ``and``
comparisons): ratio ``a / b`` for ``<``, ``b / a`` for ``>`` (1 at the edge of the bound). That
flag changes how pytest rewrites test modules, so run it with a fresh ``PYTHONPYCACHEPREFIX``.

Records are merged per (node id, location, kind), keeping the call count and the worst ratio,
and written as JSON at the end of the session (one file per pytest-xdist worker, suffixed with
the worker's name). The wrappers return what the wrapped function returns and raise what it
raises: measuring never changes an outcome (any error while measuring is swallowed).

For the doctests of ``src/pendula`` (outside the reach of tests/conftest.py), load it as a
plugin: ``PYTHONPATH=src:tests pytest -p _tolerance_audit src/pendula``.

``python tests/_tolerance_audit.py report.json ... [--min 0.1]`` lists the merged records of
one or more reports whose worst ratio exceeds ``--min``, worst first.
"""

from __future__ import annotations

import functools
import inspect
import json
import linecache
import math
import os
import re
import sys
import threading
from pathlib import Path
from typing import Any

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
_SKIP = ("/numpy/", "/_pytest/", "/pluggy/", "_tolerance_audit.py")

_records: dict[tuple[str, str, str], dict[str, Any]] = {}
_state = threading.local()
_current = {"nodeid": "<no test>"}


def _location(depth: int = 2) -> str | None:
    """file:line of the first frame outside numpy, pytest and this module, if it is a test file
    or a doctest (comparisons made by pendula itself are not recorded)."""
    frame = sys._getframe(depth)
    while frame is not None:
        name = frame.f_code.co_filename
        if not any(s in name for s in _SKIP):
            break
        frame = frame.f_back  # type: ignore[assignment]
    if frame is None:
        return None
    name = frame.f_code.co_filename
    if name.startswith("<doctest"):
        return f"{name}:{frame.f_lineno}"
    try:
        path = Path(name).resolve()
    except OSError:
        return None
    if TESTS not in path.parents:
        return None
    return f"{path.relative_to(ROOT)}:{frame.f_lineno}"


def _record(kind: str, where: str, observed: float, allowed: float, result: Any = None) -> None:
    if observed == 0:
        ratio = 0.0
    elif allowed == 0:
        ratio = math.inf
    else:
        ratio = observed / allowed
    key = (_current["nodeid"], where, kind)
    rec = _records.get(key)
    if rec is None:
        rec = _records[key] = {
            "nodeid": key[0],
            "where": where,
            "kind": kind,
            "count": 0,
            "ratio": -1.0,
            "observed": None,
            "allowed": None,
            "results": [],
        }
    rec["count"] += 1
    if not ratio <= rec["ratio"]:  # nan counts as worse
        rec.update(ratio=ratio, observed=observed, allowed=allowed)
    if result is not None and result not in rec["results"]:
        rec["results"].append(result)


def _worst(actual: Any, desired: Any, rtol: Any, atol: Any, equal_nan: bool) -> tuple[float, float]:
    """(error, tolerance) at the element of largest ratio error / tolerance."""
    import numpy as np

    a = np.asarray(actual)
    d = np.asarray(desired)
    if not (np.iscomplexobj(a) or np.iscomplexobj(d)):
        a = a.astype(float)
        d = d.astype(float)
    a, d = np.broadcast_arrays(a, d)
    if a.size == 0:
        return 0.0, 0.0
    with np.errstate(all="ignore"):
        err = np.abs(a - d).astype(float)
        tol = (np.asarray(atol, float) + np.asarray(rtol, float) * np.abs(d)) * np.ones(a.shape)
        same = a == d
        if equal_nan:
            same |= np.isnan(a) & np.isnan(d)
        err = np.where(same, 0.0, np.where(np.isnan(err), np.inf, err))
        ratio = np.where(err == 0, 0.0, np.where(tol == 0, np.inf, err / tol))
    i = int(np.argmax(ratio))
    return float(err.flat[i]), float(tol.flat[i])


def _wrap_close(module: Any, name: str, kind: str) -> None:
    original = getattr(module, name)
    signature = inspect.signature(original)

    @functools.wraps(original)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if getattr(_state, "busy", False):
            return original(*args, **kwargs)
        _state.busy = True
        try:
            measured = None
            try:
                where = _location()
                if where is not None:
                    bound = signature.bind(*args, **kwargs)
                    bound.apply_defaults()
                    p = bound.arguments
                    first, second = list(p)[:2]
                    measured = (
                        where,
                        _worst(p[first], p[second], p["rtol"], p["atol"], bool(p["equal_nan"])),
                    )
            except Exception:
                measured = None
            result: Any = None
            try:
                result = original(*args, **kwargs)  # raises what it raises
                return result
            finally:  # recorded also when assert_allclose fails
                if measured is not None:
                    try:
                        res = None
                        if result is not None and kind == "np.allclose":
                            res = bool(result)
                        elif result is not None and kind == "np.isclose":
                            res = bool(__import__("numpy").all(result))
                        _record(kind, measured[0], *measured[1], result=res)
                    except Exception:
                        pass
        finally:
            _state.busy = False

    setattr(module, name, wrapper)


def _wrap_approx() -> None:
    from _pytest.approx import ApproxScalar

    original = ApproxScalar.__eq__

    @functools.wraps(original)
    def __eq__(self: Any, actual: Any) -> bool:  # noqa: N807
        result = original(self, actual)
        try:
            if (
                not hasattr(actual, "__len__")
                and not hasattr(actual, "shape")
                or (getattr(actual, "shape", None) == ())
            ):
                expected = self.expected
                if isinstance(expected, bool) or isinstance(actual, bool):
                    return result
                if actual == expected:
                    observed = 0.0
                else:
                    observed = float(abs(expected - actual))
                where = _location()
                if where is not None:
                    _record("approx", where, observed, float(self.tolerance), result=None)
        except Exception:
            pass
        return result

    ApproxScalar.__eq__ = __eq__  # type: ignore[method-assign]


def install() -> None:
    import numpy
    import numpy.testing

    if getattr(numpy.testing.assert_allclose, "__wrapped__", None) is not None:
        return  # installed already

    _wrap_close(numpy.testing, "assert_allclose", "assert_allclose")
    _wrap_close(numpy, "allclose", "np.allclose")
    _wrap_close(numpy, "isclose", "np.isclose")
    _wrap_approx()


# ------------------------------------------------------------------------------- pytest hooks
_NUM = r"(?:np\.float\d+\()?([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|inf|nan)\)?"
_COMPARE = re.compile(rf"^{_NUM} (<=|<|>=|>) {_NUM}$")
_EXPR_COMPARE = re.compile(r"^([^<>=]+?) (<=|<|>=|>) ([^<>=]+)$")  # sides: see _arith


def _arith(text: str) -> float:
    """The value of an arithmetic expression of numbers (``(0.05 * 2.2e-16) * 3.0``)."""
    import ast

    text = re.sub(r"np\.float\d+\(([^()]*)\)", r"\1", text)
    node = ast.parse(text.strip(), mode="eval").body

    def ev(n: ast.AST) -> float:
        if isinstance(n, ast.Constant) and isinstance(n.value, int | float):
            return float(n.value)
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, ast.USub | ast.UAdd):
            v = ev(n.operand)
            return -v if isinstance(n.op, ast.USub) else v
        if isinstance(n, ast.BinOp):
            a, b = ev(n.left), ev(n.right)
            ops = {ast.Add: a + b, ast.Sub: a - b, ast.Mult: a * b}
            if type(n.op) in ops:
                return ops[type(n.op)]
            if isinstance(n.op, ast.Div):
                return a / b
        raise ValueError(text)

    return ev(node)


def _offset_form(left: str, op: str, right: str) -> tuple[float, float] | None:
    """(|x - y| on the wrong side, tol) for ``x <= (y + tol)`` or ``x >= (y - tol)``."""
    import ast

    text = re.sub(r"np\.float\d+\(([^()]*)\)", r"\1", right).strip()
    try:
        node = ast.parse(text, mode="eval").body
    except SyntaxError:
        return None
    want = ast.Add if op.startswith("<") else ast.Sub
    if not (isinstance(node, ast.BinOp) and isinstance(node.op, want)):
        return None
    try:
        x, y, tol = _arith(left), _arith(ast.unparse(node.left)), _arith(ast.unparse(node.right))
    except Exception:
        return None
    if not tol > 0:
        return None
    err = x - y if op.startswith("<") else y - x  # positive: towards the bound
    return max(err, 0.0), tol


def pytest_assertion_pass(item: Any, lineno: int, orig: str, expl: str) -> None:
    try:
        line = expl.splitlines()[0].strip()
        m = _COMPARE.match(line) or _EXPR_COMPARE.match(line)
        if m is None:
            return
        left, op, right = m.group(1), m.group(2), m.group(3)
        if not any(c in s for s in (left, right) for c in ".eEn"):  # two integers: a count
            return
        offset = _offset_form(left, op, right)
        if offset is not None:  # x <= y + tol, x >= y - tol: the error x - y against tol
            where = _location()
            if where is not None:
                _record("assert " + op + " offset", where, *offset)
            return
        a, b = _arith(left), _arith(right)
        if op.startswith(">"):
            a, b = b, a
        if a < 0 or b < 0:
            return
        where = _location()  # the frame of the assertion (a test file, not a plugin's)
        if where is not None:
            _record("assert " + op, where, a, b)
    except Exception:
        pass


def pytest_configure(config: Any) -> None:
    install()  # for ``-p _tolerance_audit`` (the doctests of src/, which tests/conftest.py misses)


def pytest_runtest_setup(item: Any) -> None:
    _current["nodeid"] = item.nodeid


def pytest_sessionfinish(session: Any) -> None:
    out = os.environ.get("PENDULA_TOLERANCE_AUDIT")
    if not out:
        return
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if worker:
        out = f"{out}.{worker}"
    rows = []
    for rec in _records.values():
        path, _, line = rec["where"].rpartition(":")
        source = linecache.getline(str(ROOT / path), int(line)).strip() if line.isdigit() else ""
        rows.append({**rec, "source": source})
    rows.sort(key=lambda r: -(r["ratio"] if r["ratio"] == r["ratio"] else math.inf))
    Path(out).write_text(json.dumps(rows, indent=1, default=str) + "\n")


def main(argv: list[str]) -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("reports", nargs="+")
    parser.add_argument("--min", type=float, default=0.1)
    args = parser.parse_args(argv)
    rows = [r for f in args.reports for r in json.loads(Path(f).read_text())]
    print(f"{len(rows)} merged records, {sum(r['count'] for r in rows)} comparisons")
    for r in sorted(rows, key=lambda r: -r["ratio"]):
        if r["ratio"] > args.min:
            print(
                f"{r['ratio']:9.3g}  {r['observed']:.3g} / {r['allowed']:.3g}  {r['kind']}"
                f" {r['results'] or ''}  {r['where']}  {r['nodeid']}\n           {r['source']}"
            )


if __name__ == "__main__":
    main(sys.argv[1:])
