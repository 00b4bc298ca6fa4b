"""``underact explore``: the interactive grasp explorer in the browser (the ``explore`` extra)."""

from __future__ import annotations

from typing import Annotated

import typer

from ._app import app, fail


@app.command()
def explore(
    host: Annotated[str, typer.Option("--host", help="Address to serve on; only this machine by default.")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", help="Port to serve on (0: any free port).")] = 5006,
    no_browser: Annotated[bool, typer.Option("--no-browser", help="Do not open a browser.")] = False,
) -> None:
    """Explore grasps interactively: controls, the grasp and its forces, the force map (Bokeh)."""
    if not 0 <= port <= 65535:
        fail(f"--port = {port} is invalid: must be an integer in [0, 65535]")
    if not host.strip() or host != host.strip():
        # an empty address would bind every interface of the machine without saying so
        fail(f"--host = {host!r} is invalid: must be an address or host name without spaces "
             "(0.0.0.0 to serve on every interface)")
    try:
        from ..explore.server import serve
    except ImportError as exc:
        fail(f"the explorer needs the explore extra: pip install \"underact[explore]\" ({exc})")
        return
    try:
        serve(host, port, open_browser=not no_browser, announce=lambda m: typer.echo(m, err=False))
    except OSError as exc:
        fail(f"cannot serve on --host {host} --port {port}: {exc}")
