"""The browser views' web server (viser): start, address, stop, serve until Ctrl-C, and
the views' command-line options."""

from __future__ import annotations

import argparse
import contextlib
import io
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import viser

from armswing.viewer.scene import ShowError

DEFAULT_PORT = 8080
DEFAULT_HOST = "127.0.0.1"


def add_web_arguments(parser: argparse._ActionsContainer) -> None:
    """``--port``, ``--host`` and ``--screenshot`` of the browser views (``robot show``,
    ``replay --web``)."""
    parser.add_argument(
        "--port",
        type=int,
        default=DEFAULT_PORT,
        metavar="N",
        help="port of the viewer's web server (the next free one if taken; 0: any free one)",
    )
    parser.add_argument(
        "--host",
        default=DEFAULT_HOST,
        metavar="ADDR",
        help="address to serve on (0.0.0.0: every interface)",
    )
    parser.add_argument(
        "--screenshot",
        type=Path,
        default=None,
        metavar="PNG",
        help="open the page in headless Chromium, save a screenshot once the scene is drawn, "
        "and exit (needs Playwright and Chromium)",
    )


def start_server(host: str, port: int, label: str) -> viser.ViserServer:
    """A viser server on ``host:port`` (viser takes the next free port if that one is
    taken; ``port`` 0 asks the system for a free one)."""
    if not 0 <= port <= 65535:
        raise ShowError(f"--port must be in 0..65535, got {port}")
    import viser

    try:
        with _quiet():  # viser prints its own address box; armswing prints one line
            server = viser.ViserServer(host=host, port=port, label=label, verbose=False)
    except OSError as e:
        raise ShowError(f"cannot serve on {host}:{port}: {e}") from None
    server.gui.configure_theme(control_width="medium", show_share_button=False)
    return server


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    with contextlib.redirect_stdout(io.StringIO()):
        yield


def stop_server(server: viser.ViserServer) -> None:
    """Stop the server (and its "(viser) Server stopped" line)."""
    with _quiet():
        server.stop()


def server_url(server: viser.ViserServer) -> str:
    host = server.get_host()
    shown = "localhost" if host in ("0.0.0.0", "127.0.0.1", "::", "localhost") else host
    return f"http://{shown}:{server.get_port()}"


def _local_url(server: viser.ViserServer) -> str:
    """The page's address from this machine (the loopback address where the server
    listens on every interface or on localhost)."""
    host = server.get_host()
    if host in ("0.0.0.0", "::", "localhost"):
        host = "127.0.0.1"
    return f"http://{host}:{server.get_port()}"


def serve_until_interrupted(server: viser.ViserServer, what: str) -> None:
    print(f"{what}: {server_url(server)} (Ctrl-C to stop)", flush=True)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        stop_server(server)


@contextlib.contextmanager
def _stopping(server: viser.ViserServer) -> Iterator[viser.ViserServer]:
    try:
        yield server
    except BaseException:
        stop_server(server)
        raise
