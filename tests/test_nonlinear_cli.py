"""``pendula nonlinear``: the responses, the isolation limit and the gap edges it writes."""

from __future__ import annotations

import numpy as np
import pytest

import pendula


def test_cli_nonlinear_writes_the_responses_and_refuses_bad_amplitudes(tmp_path):
    import json

    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    chain_file = tmp_path / "p.toml"
    chain_file.write_text("[pattern]\nn = 1\nmasses = [1.0]\nlengths = [1.0]\n")
    png, nc = tmp_path / "nl.png", tmp_path / "nl.nc"
    args = ["nonlinear", str(chain_file), "--from", "0.45", "--to", "0.52", "--unit", "hz",
            "--points", "8", "--drag", "0.1", "--harmonics", "5", "--png", str(png),
            "--data", str(nc)]  # fmt: skip
    res = CliRunner().invoke(app, [*args, "--amplitudes", "1mm,3cm", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    small, large = out["amplitudes"]
    assert small["amplitude_m"] == 1e-3 and large["amplitude_m"] == 0.03
    assert small["folds"] == [] and len(large["folds"]) == 2 and large["unstable_points"] > 0
    assert png.stat().st_size > 0 and nc.stat().st_size > 0
    bad = CliRunner().invoke(app, [*args, "--amplitudes", "1xx", "--force"])
    assert bad.exit_code == 2 and "--amplitudes" in bad.output


def test_cli_threshold_db_reports_the_isolation_limit(tmp_path):  # type: ignore[no-untyped-def]
    """--threshold-db runs isolation_limit over --from..--to: a 1 m pendulum below its
    resonance stays under 20 dB up to a cart amplitude of about 9.5 cm (the API's example,
    checked there against the bracket), so the CLI's limit lies in that bracket too and
    the failing amplitude above it."""
    import json

    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    chain_file = tmp_path / "p.toml"
    chain_file.write_text("[pattern]\nn = 1\nmasses = [1.0]\nlengths = [1.0]\n")
    args = ["nonlinear", str(chain_file), "--from", "2.0", "--to", "2.88", "--unit", "rad/s",
            "--points", "20", "--drag", "0.1", "--harmonics", "3", "--amplitudes", "1cm",
            "--threshold-db", "20", "--png", str(tmp_path / "nl.png"),
            "--data", str(tmp_path / "nl.nc"), "--json"]  # fmt: skip
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    lim = json.loads(res.output)["isolation_limit"]
    assert lim["threshold_db"] == 20 and lim["failed"]
    assert 0.05 < lim["limit_m"] < lim["failure_m"] < 0.2
    assert 2.0 <= lim["failure_at"] <= 2.88
    assert lim["failure_cause"] in ("level", "fold") and lim["stability"] is False
    k = args.index("--threshold-db")
    bad = CliRunner().invoke(app, [*args[:k], *args[k + 2 :], "--stability", "--force"])
    assert bad.exit_code == 2 and "--stability" in bad.output and "threshold" in bad.output


def test_cli_edges_writes_the_gap_edges_against_amplitude(tmp_path):  # type: ignore[no-untyped-def]
    """--edges writes the backbones of the two modes on either side of the band gap: they
    start at the linear modes bracketing the gap (mode numbers and frequencies from the
    linear spectrum, independent of the balance) and both edges move down with amplitude
    (the softening of docs/nonlinear.md); a range outside every gap is one line."""
    import json

    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    chain_file = tmp_path / "c.toml"
    chain_file.write_text("[ratios]\nn = 7\nmu = 0.25\nrho = 100.0\n")
    chain = pendula.load_chain(chain_file)
    lo, hi = chain.band_gaps().Omega[0]
    w = np.sort(chain.modes().omega) / chain.omega0
    below = int(np.count_nonzero(w < 0.5 * (lo + hi)))
    out = [str(tmp_path / name) for name in ("nl.png", "nl.nc", "edges.png")]
    common = ["nonlinear", str(chain_file), "--unit", "Omega", "--points", "4", "--harmonics",
              "3", "--amplitudes", "1mm", "--png", out[0], "--data", out[1], "--edges",
              out[2]]  # fmt: skip
    res = CliRunner().invoke(app, [*common, "--from", f"{lo * 1.05}", "--to", f"{hi * 0.95}",
                                   "--edge-angle", "0.002", "--json"])  # fmt: skip
    assert res.exit_code == 0, res.output
    e = json.loads(res.output)["gap_edges"]
    assert (e["lower_mode"], e["upper_mode"]) == (below, below + 1)
    # at 1e-4 rad the shift is c A^2, |c| at most ~5e3 Omega per rad^2 (case II's at a
    # ten times heavier payload, docs/nonlinear.md): under 4e-5 of the edge
    assert e["lower"][0] == pytest.approx(w[below - 1], rel=1e-4)
    assert e["upper"][0] == pytest.approx(w[below], rel=1e-4)
    assert e["lower"][-1] < e["lower"][0] and e["upper"][-1] < e["upper"][0]
    assert (tmp_path / "edges.png").stat().st_size > 0
    res = CliRunner().invoke(app, [*common, "--from", f"{0.2 * lo}", "--to", f"{0.5 * lo}",
                                   "--force"])  # fmt: skip
    assert res.exit_code != 0 and "--edges" in res.output and "Traceback" not in res.output
