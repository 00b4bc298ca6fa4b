"""Serve the explorer page with a Bokeh server on this machine, or open it in a Jupyter notebook."""

from __future__ import annotations

import ctypes
import functools
import ipaddress
import multiprocessing
import os
import signal
import socket
from collections.abc import Callable
from concurrent.futures import Executor, ProcessPoolExecutor
from typing import Any

from bokeh.application import Application
from bokeh.application.handlers.function import FunctionHandler
from bokeh.document import Document
from bokeh.server.server import Server
from jinja2 import Template

from . import model
from .app import make_document

#: Address served by default: this machine only.
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 5006
#: prctl option: the signal a process gets when its parent ends (linux/prctl.h).
PR_SET_PDEATHSIG = 1

#: The page around the explorer: a loading note until the explorer is drawn.
PAGE = Template("""{% extends base %}
{% block preamble %}<style>
#underact-loading { font: 16px sans-serif; color: #333; margin: 48px; }
#underact-loading .spin { display: inline-block; width: 14px; height: 14px; margin-right: 10px;
  border: 3px solid #ccc; border-top-color: #2a6f97; border-radius: 50%;
  animation: underact-spin 0.8s linear infinite; vertical-align: middle; }
@keyframes underact-spin { to { transform: rotate(360deg); } }
</style>{% endblock %}
{% block contents %}
<div id="underact-loading"><span class="spin"></span>Loading the underact explorer: the page's
scripts, then the first grasp and its force map (a few seconds on a first start)…</div>
{{ super() }}
<script>
(function wait() {
  const d = window.Bokeh && Bokeh.documents && Bokeh.documents[0];
  const root = d && d.get_model_by_name("explorer");
  if (root && Bokeh.index.find_one(root)) { document.getElementById("underact-loading").remove(); }
  else { setTimeout(wait, 50); }
})();
</script>
{% endblock %}""")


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


def warm(executor: Executor | None = None) -> None:
    """Load the compiled kernels and cache the first view's grasps and maps, before a page asks.

    With ``executor``, its worker loads the kernels too and computes the
    first view's maps under every mechanics (cached here as they arrive).
    """
    first = model.Controls()
    for mechanics in model.CHOICE_FIELDS["mechanics"]:
        model.run_grasp(first.with_values(mechanics=mechanics))
    model.force_map(first)
    if executor is None:
        model.quality_map(first)
        return
    for mechanics in model.CHOICE_FIELDS["mechanics"]:
        controls = first.with_values(mechanics=mechanics)
        for kind, job in (("map", model.compute_map_for), ("quality", model.compute_sizes_for)):
            future = executor.submit(job, controls)
            future.add_done_callback(functools.partial(_keep_result, kind, controls))


def _keep_result(kind: str, controls: model.Controls, future: Any) -> None:
    if future.exception() is None:
        model.store(kind, controls, future.result())


def _worker_start() -> None:
    """Start the map worker: at the lowest priority, and ended with the server (Linux).

    A map takes up to a second of CPU; at low priority it leaves the cores to
    the server and the browser answering the page. The server may leave at
    once on a signal (:mod:`underact.cli._signals`), with no time to stop its
    worker, so the kernel ends the worker when the server ends.
    """
    os.nice(19)
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the worker ends with its queue
        pass


def map_executor() -> ProcessPoolExecutor:
    """One worker process for the maps, so that computing one never holds the page's server.

    The worker is forked now, before the server starts its threads.
    """
    pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("fork"),
                               initializer=_worker_start)
    pool.submit(int).result()
    return pool


def explorer_app(executor: Executor | None = None) -> Application:
    """The explorer as a Bokeh application: ``bokeh.io.show(explorer_app())`` in a Jupyter notebook.

    In a notebook, call ``bokeh.io.output_notebook()`` first; the explorer runs
    in the notebook's kernel. ``executor`` computes the maps away from the
    page (default: inline, which holds the page while a new map computes).
    """
    handler = FunctionHandler(functools.partial(_notebook_document, executor=executor))
    return Application(handler)


def _notebook_document(doc: Document, executor: Executor | None = None) -> None:
    from .app import Explorer

    Explorer(doc, executor=executor)


def make_server(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *,
                executor: Executor | None = None) -> Server:
    """A Bokeh server of the explorer on ``host:port`` (``port = 0``: a free port), not started.

    Browsers may open the page's websocket only from the served address (and
    ``localhost``); on an address other than loopback any origin is allowed,
    since the page is then meant to be opened from other machines.
    """
    port = free_port(host) if port == 0 else port
    origins = ["*"] if not is_loopback(host) else sorted({f"{h}:{port}" for h in (host, "localhost", "127.0.0.1")})

    def document(doc: Document) -> None:
        doc.template = PAGE
        make_document(doc, executor)

    app = Application(FunctionHandler(document))
    return Server({"/": app}, address=host, port=port, allow_websocket_origin=origins,
                  num_procs=1)


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, open_browser: bool = True,
          announce: Callable[[str], None] = print) -> None:
    """Start the explorer, announce its URL and serve until interrupted."""
    executor = map_executor()
    warm(executor)
    server = make_server(host, port, executor=executor)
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
    finally:
        executor.shutdown(wait=False, cancel_futures=True)
