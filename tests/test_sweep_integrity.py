"""Sweep stores that prove their integrity (issue 22): every chunk's size and checksum in
its log line, checked by ``sweep verify``, ``open_sweep``, ``sweep plot`` and a resume; one
driver per store; ``--overwrite`` of the store's own entries only; every check before any
write; the memory guard. Each damage case asserts the one-line message, the exit code 2 and
that nothing was written or lost."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pendula.sweep import SweepSpec, SweepStoreError, open_sweep, run_sweep, verify_sweep
from pendula.sweep.store import LOCK_NAME, LOG_NAME, _start_time, read_log

SWEEP_TOML = """\
[base]
ratios = { n = 12, mu = 0.25, rho = 1000.0 }
[vary]
mu = { start = 0.1, stop = 1.0, num = 7 }
rho = { start = 10.0, stop = 1e4, num = 4, log = true }
[metrics]
names = ["gap_upper", "lowest_mode"]
unit = "Omega"
"""


def spec() -> SweepSpec:
    return SweepSpec.from_dict({
        "base": {"ratios": {"n": 12, "mu": 0.25, "rho": 1e3}},
        "vary": {"mu": {"start": 0.1, "stop": 1.0, "num": 7},
                 "rho": {"start": 10.0, "stop": 1e4, "num": 4, "log": True}},
        "metrics": {"names": ["gap_upper", "lowest_mode"], "unit": "Omega"},
    })  # fmt: skip


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An undamaged store: 7 chunks (one mu each, all four rho), two metrics."""
    out = tmp_path_factory.mktemp("ref") / "ref.zarr"
    run_sweep(spec(), out, scheduler="inline", chunk_size=5, log=None)
    return out


@pytest.fixture
def store(tmp_path, reference) -> Path:
    out = tmp_path / "s.zarr"
    shutil.copytree(reference, out)
    return out


@pytest.fixture(scope="module")
def cli():
    from pendula.cli.app import _register, app

    _register()
    runner = CliRunner()

    def invoke(*args: str):
        return runner.invoke(app, [str(a) for a in args])

    return invoke


def snapshot(root: Path) -> dict[str, bytes]:
    """Every file under ``root`` (and beside it: nothing new may appear there)."""
    out = {}
    for dirpath, _, names in os.walk(root.parent):
        for n in names:
            f = Path(dirpath) / n
            out[str(f.relative_to(root.parent))] = f.read_bytes()
    return out


def one_line(output: str) -> str:
    """The one error line (after, for ``sweep run``, the sweep's one-line summary)."""
    lines = [ln for ln in output.strip().splitlines() if ln.strip()]
    if len(lines) == 2 and " chains over " in lines[0]:
        lines = lines[1:]
    assert len(lines) == 1, output
    assert lines[0].startswith("pendula: error: "), output
    return lines[0]


def data_files(root: Path) -> dict[str, bytes]:
    """The store's files but its log (whose lines hold times and run ids)."""
    return {k[len(root.name) + 1 :]: v for k, v in snapshot(root).items()
            if k.startswith(root.name + "/") and not k.endswith(LOG_NAME)}  # fmt: skip


# ---------------------------------------------------------------------- damage
def truncate(s: Path) -> None:
    os.truncate(s / "gap_upper" / "0.0", 24)


def delete(s: Path) -> None:
    (s / "gap_upper" / "1.0").unlink()


def swap(s: Path) -> None:
    a, b = s / "lowest_mode" / "0.0", s / "lowest_mode" / "2.0"
    x, y = a.read_bytes(), b.read_bytes()
    assert x != y
    a.write_bytes(y)
    b.write_bytes(x)


def garble(s: Path) -> None:
    f = s / "lowest_mode" / "3.0"
    data = bytearray(f.read_bytes())
    data[-5:] = b"\xff" * 5
    f.write_bytes(bytes(data))


def garble_metadata(s: Path) -> None:
    f = s / ".zmetadata"
    data = f.read_text()
    f.write_text(data[: len(data) // 2] + "#garbled#" + data[len(data) // 2 + 9 :])


def pickle_codec(s: Path) -> None:
    for f in (s / "gap_upper" / ".zarray", s / ".zmetadata"):
        f.write_text(f.read_text().replace('"blosc"', '"pickle"'))


def tear_log_line(s: Path) -> None:
    f = s / LOG_NAME
    lines = f.read_text().split("\n")
    lines[3] = lines[3][: len(lines[3]) // 2]  # line 4: chunk 2's record, half of it
    f.write_text("\n".join(lines))


DAMAGE = [
    # name, damage, the message's text, a rerun repairs it (else refuses)
    ("truncated chunk", truncate,
     "1 of 7 chunks fail verification: chunk 0 (mu[0], rho[0:4]: gap_upper/0.0 has 24 "
     "bytes, not 48)", True),
    ("deleted chunk", delete, "chunk 1 (mu[1], rho[0:4]: gap_upper/1.0 deleted)", True),
    ("swapped chunks", swap,
     "2 of 7 chunks fail verification: chunk 0 (mu[0], rho[0:4]: lowest_mode/0.0 checksum "
     "differs); 2 (mu[2], rho[0:4]: lowest_mode/2.0 checksum differs)", True),
    ("garbled chunk", garble, "chunk 3 (mu[3], rho[0:4]: lowest_mode/3.0 checksum differs)",
     True),
    ("garbled .zmetadata", garble_metadata,
     ".zmetadata: checksum differs; the store cannot be repaired, run the sweep again with "
     "--overwrite", False),
    ("pickle codec", pickle_codec, ".zmetadata: 1996 bytes, not 1992; gap_upper/.zarray: 308 "
     "bytes, not 307; the store cannot be repaired", False),
    ("torn log line", tear_log_line,
     f"{LOG_NAME} line 4 torn or garbled (what it recorded counts as missing: 1 of 7 chunks "
     "not logged, chunk 2 (mu[2], rho[0:4]))", True),
]  # fmt: skip


@pytest.mark.parametrize(("name", "damage", "message", "repairs"), DAMAGE,
                         ids=[d[0] for d in DAMAGE])  # fmt: skip
def test_a_damaged_store_is_refused_in_one_line(cli, tmp_path, store, name, damage, message,
                                                repairs):  # fmt: skip
    damage(store)
    before = snapshot(store)
    png = tmp_path / "map.png"
    r = cli("sweep", "verify", store)
    assert r.exit_code == 2
    line = one_line(r.output)
    assert f"{store} is damaged" in line and message in line, line
    r = cli("sweep", "plot", store, "--x", "mu", "--y", "rho", "--var", "gap_upper", "--png", png)
    assert r.exit_code == 2
    assert message in one_line(r.output)
    with pytest.raises(SweepStoreError, match="is damaged"):
        open_sweep(store)
    assert not verify_sweep(store).intact
    assert snapshot(store) == before  # nothing written (no figure), nothing lost
    if not repairs:  # a rerun refuses too, and changes nothing
        toml = tmp_path / "s.toml"
        toml.write_text(SWEEP_TOML)
        before = snapshot(store)
        r = cli("sweep", toml, "--out", store, "--chunk-size", "5")
        assert r.exit_code == 2 and message in one_line(r.output)
        assert snapshot(store) == before


@pytest.mark.parametrize(("name", "damage"), [(d[0], d[1]) for d in DAMAGE if d[3]],
                         ids=[d[0] for d in DAMAGE if d[3]])  # fmt: skip
def test_a_resume_recomputes_damaged_chunks_bit_identical(cli, tmp_path, store, reference,
                                                          name, damage):  # fmt: skip
    damage(store)
    toml = tmp_path / "s.toml"
    toml.write_text(SWEEP_TOML)
    r = cli("sweep", toml, "--out", store, "--scheduler", "inline")
    assert r.exit_code == 0, r.output
    bad = {"swapped chunks": 2}.get(name, 1)
    assert f"computed {bad} chunks ({7 - bad} done before)" in r.output
    assert data_files(store) == data_files(reference)  # every byte of data and metadata
    assert verify_sweep(store).complete
    r = cli("sweep", "verify", store)
    assert r.exit_code == 0 and "is intact: all 7 chunks verified" in r.output
    assert not (store / LOCK_NAME).exists()


def test_a_damaged_partial_chunk_is_recomputed(tmp_path):
    ref, out = tmp_path / "ref.zarr", tmp_path / "s.zarr"
    for target in (ref, out):  # blocks of 1 x 3: the second column holds one rho of three
        run_sweep(spec(), target, scheduler="inline", chunk_size=3, log=None)
    (out / "lowest_mode" / "4.1").write_bytes(b"garbage")
    assert set(verify_sweep(out).damaged) == {9}
    r = run_sweep(spec(), out, scheduler="inline", log=None)
    assert (r.computed, r.skipped) == (1, 13)
    assert data_files(out) == data_files(ref)


def test_a_torn_last_line_is_an_unlogged_chunk(cli, tmp_path, store, reference):
    f = store / LOG_NAME
    f.write_bytes(f.read_bytes()[:-40])  # a driver killed while appending the last line
    r = cli("sweep", "verify", store)
    assert r.exit_code == 1 and "is intact but incomplete: 6 of 7 chunks done" in r.output
    assert open_sweep(store).gap_upper.isnull().any()  # no damage: it opens, one chunk NaN
    toml = tmp_path / "s.toml"
    toml.write_text(SWEEP_TOML)
    r = cli("sweep", toml, "--out", store, "--scheduler", "inline")
    assert r.exit_code == 0 and "computed 1 chunks" in r.output, r.output
    assert data_files(store) == data_files(reference)
    assert f.read_bytes().endswith(b"\n") and verify_sweep(store).complete


def test_a_garbled_line_beside_a_whole_log_is_dropped(tmp_path, store, reference):
    f = store / LOG_NAME
    f.write_text(f.read_text() + "#garbage\n")
    assert verify_sweep(store).bad_lines == [9] and not verify_sweep(store).missing
    r = run_sweep(spec(), store, scheduler="inline", log=None)
    assert r.computed == 0 and verify_sweep(store).complete
    assert data_files(store) == data_files(reference) and not (store / LOCK_NAME).exists()


def test_plot_of_an_incomplete_store_says_which_cells_are_missing(cli, tmp_path, store):
    f = store / LOG_NAME
    lines = f.read_text().splitlines(keepends=True)
    f.write_text("".join(lines[:-2]))  # the last two chunks not logged
    png = tmp_path / "p.png"
    r = cli("sweep", "plot", store, "--x", "mu", "--y", "rho", "--var", "gap_upper", "--png", png)
    assert r.exit_code == 0, r.output
    assert "2 missing: chunk 5 (mu[5], rho[0:4]); 6 (mu[6], rho[0:4])" in r.output
    assert png.stat().st_size > 0


def test_an_older_store_without_checksums_still_opens(cli, store):
    f = store / LOG_NAME
    lines = [json.loads(x) for x in f.read_text().splitlines()[1:]]
    f.write_text("".join(json.dumps({k: v for k, v in e.items() if k != "files"}) + "\n"
                         for e in lines))  # fmt: skip
    r = cli("sweep", "verify", store)
    assert r.exit_code == 0, r.output
    assert "intact: all 7 chunks verified (7 chunks of an older pendula" in r.output
    assert open_sweep(store).gap_upper.notnull().any()
    truncate(store)  # what can be checked without checksums still is
    r = cli("sweep", "verify", store)
    assert r.exit_code == 2 and "gap_upper/0.0 truncated or garbled (24 bytes)" in r.output
    pickle_codec(store)  # zarr would refuse it with a traceback
    before = snapshot(store)
    r = cli("sweep", "plot", store, "--x", "mu", "--var", "gap_upper", "--png",
            store.parent / "p.png")  # fmt: skip
    assert r.exit_code == 2
    assert "gap_upper/.zarray: codec 'pickle' is not one a sweep store is made with" in one_line(
        r.output)  # fmt: skip
    assert snapshot(store) == before


def test_verify_of_what_is_not_a_store(cli, tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "thesis.tex").write_text("keep")
    for target in (folder, tmp_path / "absent.zarr"):
        r = cli("sweep", "verify", target)
        assert r.exit_code == 2
        assert f"{target} is not a pendula sweep store" in one_line(r.output)
    assert (folder / "thesis.tex").read_text() == "keep"


# ---------------------------------------------------------------------- one driver
@pytest.fixture
def live_pid():
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    yield proc.pid
    proc.kill()
    proc.wait()


def test_a_second_driver_is_refused(cli, tmp_path, store, reference, live_pid):
    f = store / LOG_NAME
    f.write_text("".join(f.read_text().splitlines(keepends=True)[:-3]))  # 3 chunks to do
    lock = store / LOCK_NAME
    lock.write_text(json.dumps({"pid": live_pid, "host": socket.gethostname(), "run": "x",
                                "start": _start_time(live_pid), "time": 0.0}))  # fmt: skip
    toml = tmp_path / "s.toml"
    toml.write_text(SWEEP_TOML)
    before = snapshot(store)
    for extra in ([], ["--overwrite"]):
        r = cli("sweep", toml, "--out", store, "--scheduler", "inline", *extra)
        assert r.exit_code == 2
        line = one_line(r.output)
        assert f"is in use by another driver (pid {live_pid} on {socket.gethostname()}" in line
        assert f"lock {lock}" in line
        assert snapshot(store) == before
    # a driver on another host: it cannot be told to be gone, so it is refused too
    lock.write_text(json.dumps({"pid": 1, "host": "elsewhere", "run": "y", "time": 0.0}))
    r = cli("sweep", toml, "--out", store, "--scheduler", "inline")
    assert r.exit_code == 2 and "pid 1 on elsewhere" in one_line(r.output)
    # a stale lock (its process gone on this host) is taken over; the run releases it
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    lock.write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(), "run": "z",
                                "time": 0.0}))  # fmt: skip
    r = cli("sweep", toml, "--out", store, "--scheduler", "inline")
    assert r.exit_code == 0 and "computed 3 chunks" in r.output, r.output
    assert not lock.exists() and data_files(store) == data_files(reference)
    chunks = [e["chunk"] for e in read_log(store)]
    assert sorted(chunks) == list(range(7))  # each chunk logged once


def test_the_lock_is_held_while_a_driver_writes(tmp_path):
    seen = []
    out = tmp_path / "l.zarr"

    def progress(done, total):
        if done == 2:
            seen.append(json.loads((out / LOCK_NAME).read_text()))
            with pytest.raises(SweepStoreError, match="in use by another driver"):
                run_sweep(spec(), out, scheduler="inline", log=None)

    import pendula.sweep.store as store_mod

    old = store_mod.COMMIT_EVERY
    store_mod.COMMIT_EVERY = 0.0
    try:
        run_sweep(spec(), out, scheduler="inline", chunk_size=5, progress=progress, log=None)
    finally:
        store_mod.COMMIT_EVERY = old
    assert seen and seen[0]["pid"] == os.getpid() and not (out / LOCK_NAME).exists()


# ---------------------------------------------------------------------- overwrite
def test_overwrite_refuses_a_store_with_foreign_files(cli, tmp_path, store):
    (store / "notes.txt").write_text("mine")
    (store / "gap_upper" / "mine.csv").write_text("1,2")
    other = tmp_path / "o.toml"
    other.write_text(SWEEP_TOML.replace("num = 7", "num = 3"))
    before = snapshot(store)
    r = cli("sweep", other, "--out", store, "--overwrite", "--scheduler", "inline")
    assert r.exit_code == 2
    line = one_line(r.output)
    assert "holds files that are not the sweep store's own (gap_upper/mine.csv, notes.txt)" in line
    assert snapshot(store) == before
    # without them it is replaced, whole (with what a killed write of Zarr leaves)
    (store / "notes.txt").unlink()
    (store / "gap_upper" / "mine.csv").unlink()
    (store / "gap_upper" / f"3.{'ab' * 16}.partial").write_bytes(b"half")
    r = cli("sweep", other, "--out", store, "--overwrite", "--scheduler", "inline")
    assert r.exit_code == 0, r.output
    assert open_sweep(store).sizes == {"mu": 3, "rho": 4}


# ---------------------------------------------------------------------- checks before writes
@pytest.mark.parametrize("scheduler", ["garbage", "tcp://127.0.0.1:9"])
def test_a_bad_scheduler_writes_nothing(cli, tmp_path, store, scheduler):
    import dask
    import distributed  # noqa: F401 - its config is loaded before it is changed here

    toml = tmp_path / "s.toml"
    toml.write_text(SWEEP_TOML)
    out = tmp_path / "new.zarr"
    f = store / LOG_NAME
    f.write_text("".join(f.read_text().splitlines(keepends=True)[:-1]))  # one chunk to do
    before = snapshot(store)
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        for target in (out, store):
            r = cli("sweep", toml, "--out", target, "--scheduler", scheduler, "--no-dashboard")
            assert r.exit_code == 2
            line = one_line(r.output)
            assert "--scheduler must be the address of a running Dask scheduler" in line
    assert not out.exists() and snapshot(store) == {**before}


BIG = [
    ("mu = { start = 0.1, stop = 1.0, num = 1000000 }\n"
     "rho = { start = 1.0, stop = 1e4, num = 1000000 }\n",
     "vary.mu must be fewer values, or a larger chunk size: 1e+12 chains in chunks of 512"),
    ("mu = { start = 0.1, stop = 1.0, num = 300000000 }\n", "vary.mu must be at most 1e+08 values"),
    ("mu = { start = 0.1, stop = 1.0, num = 3e8 }\n", "vary.mu.num must be an integer >= 1"),
    ("mu = { random = 1000000000000, low = 0.1, high = 1.0 }\n",
     "vary.mu must be at most 1e+08 samples"),
    ("mu = { sobol = 1099511627776, low = 0.1, high = 1.0 }\n",
     "vary.mu must be at most 1e+08 samples"),
    ("mu = { start = 0.1, stop = 1.0, num = 10000000 }\n"
     "rho = { start = 1.0, stop = 1e4, num = 1000000 }\n"
     "kappa = { start = 0.5, stop = 1.0, num = 100000 }\n",
     "vary.mu must be fewer values: the axes make 1e+18 chains"),
]  # fmt: skip


@pytest.mark.parametrize(("vary", "message"), BIG, ids=range(len(BIG)))
def test_a_sweep_that_would_not_fit_is_refused_in_one_line(cli, tmp_path, vary, message):
    toml = tmp_path / "big.toml"
    toml.write_text(SWEEP_TOML.split("[vary]")[0] + "[vary]\n" + vary
                    + '[metrics]\nnames = ["gap_upper"]\n')  # fmt: skip
    out = tmp_path / "big.zarr"
    r = cli("sweep", toml, "--out", out, "--scheduler", "inline")
    assert r.exit_code == 2
    assert message in one_line(r.output)
    assert not out.exists()


def test_a_negative_seed_is_refused_in_one_line(cli, tmp_path):
    toml = tmp_path / "seed.toml"
    toml.write_text("seed = -1\n" + SWEEP_TOML)
    r = cli("sweep", toml, "--out", tmp_path / "x.zarr", "--scheduler", "inline")
    assert r.exit_code == 2
    assert "seed must be an integer >= 0 (got -1)" in one_line(r.output)
    assert not (tmp_path / "x.zarr").exists()


def test_a_store_that_would_not_fit_on_its_disk_is_refused(cli, tmp_path, monkeypatch):
    import collections

    import pendula.sweep.run as run_mod

    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(run_mod.shutil, "disk_usage", lambda p: usage(10**6, 10**6 - 100, 100))
    toml = tmp_path / "s.toml"
    toml.write_text(SWEEP_TOML)
    out = tmp_path / "d.zarr"
    r = cli("sweep", toml, "--out", out, "--scheduler", "inline")
    assert r.exit_code == 2
    assert "vary.mu must be fewer values: the store would take about" in one_line(r.output)
    assert not out.exists()


def test_an_empty_folder_as_out_takes_the_store(cli, tmp_path, reference):
    out = tmp_path / "empty"
    out.mkdir()
    toml = tmp_path / "s.toml"
    toml.write_text(SWEEP_TOML)
    r = cli("sweep", toml, "--out", out, "--scheduler", "inline", "--chunk-size", "5")
    assert r.exit_code == 0, r.output
    assert data_files(out) == data_files(reference)


def test_a_chunk_is_logged_only_after_its_files_are_synced(tmp_path, monkeypatch):
    import pendula.sweep.store as store_mod

    events: list[tuple[str, object]] = []
    sync, append = store_mod._sync_tree, store_mod.append_log

    def synced(root, files):
        events.append(("sync", {str(Path(f).relative_to(root)) for f in files}))
        sync(root, files)

    def appended(path, lines):
        events.append(("log", [e["chunk"] for e in lines]))
        append(path, lines)

    monkeypatch.setattr(store_mod, "_sync_tree", synced)
    monkeypatch.setattr(store_mod, "append_log", appended)
    run_sweep(spec(), tmp_path / "f.zarr", scheduler="inline", chunk_size=5, log=None)
    logged = [c for kind, x in events if kind == "log" for c in x]  # type: ignore[union-attr]
    assert sorted(logged) == list(range(7))
    for i, (kind, chunks) in enumerate(events):
        if kind == "log":  # the sync just before covers every file of these chunks
            prev_kind, files = events[i - 1]
            assert prev_kind == "sync"
            for c in chunks:  # type: ignore[union-attr]
                assert {f"gap_upper/{c}.0", f"lowest_mode/{c}.0"} <= files  # type: ignore[operator]
