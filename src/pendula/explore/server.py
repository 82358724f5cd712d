"""Serving the explorer on this machine: one page per browser session, at 127.0.0.1."""

from __future__ import annotations

import os
import socket
import sys
from collections.abc import Callable
from typing import Any

from ..core.errors import ParameterError
from ..core.extras import require_extra
from ..model.chain import Chain

__all__ = ["free_port", "make_server", "serve", "warm_up"]


def free_port(address: str = "127.0.0.1") -> int:
    """A TCP port that is free on ``address`` now.

    >>> 1024 <= free_port() <= 65535
    True
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((address, 0))
        return int(s.getsockname()[1])


def warm_up() -> None:
    """Compile the compiled kernels once (numba) and cache the default page's views, so
    that every new page is quick."""
    from .compute import cached_views
    from .motion import deflection
    from .state import Settings

    v, _ = cached_views(Settings())  # and the default page's views, for every session
    deflection(v.chain, 2.0)


def make_server(
    chain: Chain | None = None,
    port: int = 0,
    address: str = "127.0.0.1",
    scale: float | str = "auto",
) -> tuple[Any, str]:
    """A Bokeh server (not started) showing the explorer at ``/``, and its address;
    ``scale`` is the tone-burst animation's exaggeration ("auto" or a number, 1 = true)."""
    require_extra("explore", "pendula explore")
    import panel as pn

    from .app import Explorer

    port = free_port(address) if port == 0 else port

    def page() -> Any:
        return Explorer(chain, scale=scale).servable()

    try:
        server = pn.serve(
            {"/": page},
            port=port,
            address=address,
            websocket_origin=[f"{address}:{port}", f"localhost:{port}"],
            show=False,
            start=False,
            title="pendula explorer",
            threaded=False,
        )
    except OSError as exc:  # the port is taken (or not ours to bind)
        raise ParameterError(
            "--port", f"a free port on {address} (0 picks one): {exc.strerror}", port
        ) from None
    return server, f"http://{address}:{port}/"


def serve(
    chain: Chain | None = None,
    port: int = 0,
    show: bool = True,
    address: str = "127.0.0.1",
    announce: Callable[[str], None] = print,
    scale: float | str = "auto",
) -> None:
    """Serve the explorer until interrupted (Ctrl-C); ``announce`` gets the page's address
    once the server listens; ``show`` opens it in the default browser; ``scale`` is the
    tone-burst animation's exaggeration ("auto": the largest displacement a tenth of the
    chain's length; 1 = true scale).

    The compiled kernels run on one thread (``NUMBA_NUM_THREADS=1`` unless set): a redraw
    is many small O(n) calls, for which starting parallel threads costs more than it
    gains, and much more on a busy machine (measured on 2 shared cores, n = 1000: 140 ms on
    one thread, 2-6 s on two).
    """
    require_extra("explore", "pendula explore")  # before the warm-up's work
    if "numba" not in sys.modules:
        os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    warm_up()
    server, url = make_server(chain, port, address, scale)
    server.start()
    announce(url)
    if show:
        server.io_loop.add_callback(server.show, "/")
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
