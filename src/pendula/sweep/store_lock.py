"""One driver per sweep store: the lock file ``pendula-sweep.lock`` (owner's pid, host,
process start time and run; stale when its process is gone on this host)."""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import socket
import time
from pathlib import Path
from typing import Any

from .store_log import LOCK_NAME, SweepStoreError

__all__ = ["StoreInUseError", "Lock", "read_lock", "check_not_locked"]


def _host() -> str:
    return socket.gethostname()


def _start_time(pid: int) -> str | None:
    """The process's start time (Linux: /proc), to tell a reused pid from its owner."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[-1].split()[19]


class StoreInUseError(SweepStoreError):
    """Another driver holds the store's lock."""


class Lock:
    """One driver per store: ``pendula-sweep.lock`` holds the owner's pid, host, process
    start time and run; created whole (a hard link of a complete file), so that a lock is
    never seen half-written. A lock whose process no longer runs on this host is stale."""

    def __init__(self, run: str) -> None:
        self.run = run
        self.path: Path | None = None
        self.info = {"pid": os.getpid(), "host": _host(), "start": _start_time(os.getpid()),
                     "run": run, "time": time.time()}  # fmt: skip

    def write_into(self, folder: Path) -> None:
        target = folder / LOCK_NAME
        tmp = folder / f".{LOCK_NAME}.{os.getpid()}.{secrets.token_hex(4)}"
        tmp.write_text(json.dumps(self.info) + "\n")
        try:
            os.link(tmp, target)
        finally:
            tmp.unlink()
        self.path = target

    def acquire(self, store: Path) -> None:
        """Take the lock of an existing store, or raise :class:`StoreInUseError`."""
        for _ in range(3):
            try:
                self.write_into(store)
                return
            except FileExistsError:
                pass
            owner = read_lock(store)
            if owner is not None and _alive(owner):
                raise StoreInUseError(_in_use(store, owner))
            stale = store / f".{LOCK_NAME}.stale.{os.getpid()}.{secrets.token_hex(4)}"
            with contextlib.suppress(FileNotFoundError):
                os.rename(store / LOCK_NAME, stale)
                stale.unlink()
        raise StoreInUseError(f"{store}: could not take its lock {store / LOCK_NAME}")

    def release(self) -> None:
        if self.path is None:
            return
        owner = read_lock(self.path.parent)
        if owner is not None and owner.get("run") == self.run:
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()
        self.path = None


def read_lock(store: str | Path) -> dict[str, Any] | None:
    """The lock's owner (``pid``, ``host``, ``start``, ``run``, ``time``), None if unlocked
    (an unreadable lock reads as ``{}``: no live owner can be told)."""
    try:
        text = (Path(store) / LOCK_NAME).read_text()
    except FileNotFoundError:
        return None
    except OSError:
        return {}
    try:
        data = json.loads(text)
    except ValueError:
        return {}
    return data if isinstance(data, dict) else {}


def _alive(owner: dict[str, Any]) -> bool:
    """Whether a lock's owner may still run: another host's is assumed alive."""
    pid = owner.get("pid")
    if not isinstance(pid, int):
        return False
    if owner.get("host") != _host():
        return True
    if pid == os.getpid():
        return owner.get("run") is not None  # this process: another run in it holds it
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        pass
    start = owner.get("start")
    return start is None or _start_time(pid) in (None, start)


def _in_use(store: Path, owner: dict[str, Any]) -> str:
    since = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(float(owner.get("time", 0))))
    return (f"{store} is in use by another driver (pid {owner.get('pid')} on "
            f"{owner.get('host')}, since {since}; lock {store / LOCK_NAME}): refusing a "
            "second one; wait for it, or remove the lock if that driver is gone")  # fmt: skip


def check_not_locked(store: Path) -> None:
    """Raise :class:`StoreInUseError` if a live driver holds ``store``'s lock."""
    owner = read_lock(store)
    if owner is not None and _alive(owner):
        raise StoreInUseError(_in_use(store, owner))
