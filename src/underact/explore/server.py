"""Serve the explorer page with a Bokeh server on this machine."""

from __future__ import annotations

import ipaddress
import socket
from collections.abc import Callable

from bokeh.application import Application
from bokeh.application.handlers.function import FunctionHandler
from bokeh.server.server import Server

from .app import make_document

#: Address served by default: this machine only.
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 5006


def is_loopback(host: str) -> bool:
    """True for ``localhost`` and the loopback addresses (127.0.0.0/8, ::1)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def free_port(host: str) -> int:
    """A port free on ``host`` now (the operating system's pick)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def make_server(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> Server:
    """A Bokeh server of the explorer on ``host:port`` (``port = 0``: a free port), not started.

    Browsers may open the page's websocket only from the served address (and
    ``localhost``); on an address other than loopback any origin is allowed,
    since the page is then meant to be opened from other machines.
    """
    port = free_port(host) if port == 0 else port
    origins = ["*"] if not is_loopback(host) else sorted({f"{h}:{port}" for h in (host, "localhost", "127.0.0.1")})
    app = Application(FunctionHandler(make_document))
    return Server({"/": app}, address=host, port=port, allow_websocket_origin=origins,
                  num_procs=1)


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, open_browser: bool = True,
          announce: Callable[[str], None] = print) -> None:
    """Start the explorer, announce its URL and serve until interrupted."""
    server = make_server(host, port)
    server.start()
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{server.port}/"
    announce(f"underact explore: serving {url} (Ctrl+C to stop)")
    if open_browser:
        server.io_loop.add_callback(server.show, "/")
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        announce("underact explore: stopped")
