"""Open a report in headless Chromium and say what failed: images, console, exceptions.

Chromium is driven over the DevTools protocol with the standard library only (a small
WebSocket client below), so checking a report needs nothing but the browser: Debian's
``chromium`` package (``apt-get install -y chromium``). :func:`check_page` loads a
local HTML file, waits for its ``load`` event, lists every ``<img>`` that did not load,
collects console errors, uncaught exceptions and failed resource loads, and saves a
full-page screenshot.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import tempfile
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

from armswing.errors import ArmswingError

#: Executables tried in this order (``ARMSWING_CHROMIUM`` overrides).
CHROMIUM_NAMES: tuple[str, ...] = ("chromium", "chromium-browser", "google-chrome", "chrome")
INSTALL_HINT = "install it with: apt-get update && apt-get install -y chromium"


class BrowserError(ArmswingError):
    """Chromium is missing, did not start, or did not answer over the DevTools protocol."""


def find_chromium() -> str:
    """Path of the Chromium executable; :class:`BrowserError` naming the fix if none."""
    override = os.environ.get("ARMSWING_CHROMIUM")
    if override:
        if shutil.which(override) is None:
            raise BrowserError(f"ARMSWING_CHROMIUM={override!r} is not an executable")
        return override
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise BrowserError(f"no Chromium found (tried {', '.join(CHROMIUM_NAMES)}); {INSTALL_HINT}")


class _WebSocket:
    """The client side of RFC 6455, just enough for the DevTools protocol (text frames)."""

    def __init__(self, url: str, timeout_s: float) -> None:
        parsed = urlparse(url)
        self.sock = socket.create_connection((parsed.hostname, parsed.port or 80), timeout_s)
        key = base64.b64encode(os.urandom(16)).decode("ascii")
        request = (
            f"GET {parsed.path or '/'} HTTP/1.1\r\nHost: {parsed.hostname}:{parsed.port}\r\n"
            "Upgrade: websocket\r\nConnection: Upgrade\r\n"
            f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        )
        self.sock.sendall(request.encode("ascii"))
        response = b""
        while b"\r\n\r\n" not in response:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise BrowserError("Chromium closed the DevTools connection during the handshake")
            response += chunk
        head, rest = response.split(b"\r\n\r\n", 1)
        self.buffer = bytearray(rest)
        if b" 101 " not in head.split(b"\r\n", 1)[0]:
            raise BrowserError(f"DevTools handshake refused: {head.splitlines()[0]!r}")

    def _read(self, n: int) -> bytes:
        while len(self.buffer) < n:
            chunk = self.sock.recv(max(65536, n - len(self.buffer)))
            if not chunk:
                raise BrowserError("Chromium closed the DevTools connection")
            self.buffer += chunk
        data = bytes(self.buffer[:n])
        del self.buffer[:n]
        return data

    def send(self, text: str) -> None:
        payload = text.encode("utf-8")
        header = bytearray([0x81])  # FIN + text
        n = len(payload)
        if n < 126:
            header.append(0x80 | n)
        elif n < 1 << 16:
            header.append(0x80 | 126)
            header += struct.pack("!H", n)
        else:
            header.append(0x80 | 127)
            header += struct.pack("!Q", n)
        mask = os.urandom(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(bytes(header) + mask + masked)

    def receive(self) -> str:
        parts: list[bytes] = []
        while True:
            b0, b1 = self._read(2)
            opcode, n = b0 & 0x0F, b1 & 0x7F
            if n == 126:
                (n,) = struct.unpack("!H", self._read(2))
            elif n == 127:
                (n,) = struct.unpack("!Q", self._read(8))
            mask = self._read(4) if b1 & 0x80 else None
            data = self._read(n)
            if mask is not None:
                data = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
            if opcode == 0x8:
                raise BrowserError("Chromium closed the DevTools connection")
            if opcode == 0x9:  # ping -> pong
                self.sock.sendall(bytes([0x8A, 0x80 | len(data)]) + b"\0\0\0\0" + data)
                continue
            if opcode in (0x1, 0x0):
                parts.append(data)
                if b0 & 0x80:
                    return b"".join(parts).decode("utf-8")

    def close(self) -> None:
        self.sock.close()


@dataclass(frozen=True)
class PageCheck:
    """What happened when a page was loaded.

    Attributes:
        images: ``(src, loaded)`` of every ``<img>`` (``src`` cut to 80 characters).
        console_errors: Console messages of level error, uncaught exceptions and failed
            resource loads, as text.
        screenshot: Path of the full-page PNG screenshot.
        title: The page's ``<title>``.
    """

    images: tuple[tuple[str, bool], ...]
    console_errors: tuple[str, ...]
    screenshot: Path
    title: str

    @property
    def broken_images(self) -> tuple[str, ...]:
        return tuple(src for src, ok in self.images if not ok)


class _Session:
    def __init__(self, ws: _WebSocket, deadline: float) -> None:
        self.ws = ws
        self.deadline = deadline
        self.next_id = 0
        self.events: list[dict[str, Any]] = []

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        self.next_id += 1
        my_id = self.next_id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        while True:
            message = self._next()
            if message.get("id") == my_id:
                if "error" in message:
                    raise BrowserError(f"DevTools {method} failed: {message['error']}")
                return dict(message.get("result", {}))

    def wait_for(self, method: str) -> dict[str, Any]:
        for event in self.events:
            if event.get("method") == method:
                return event
        while True:
            message = self._next()
            if message.get("method") == method:
                return message

    def _next(self) -> dict[str, Any]:
        if time.monotonic() > self.deadline:
            raise BrowserError("Chromium did not answer in time")
        message = json.loads(self.ws.receive())
        if "method" in message:
            self.events.append(message)
        return dict(message)


_IMAGES_JS = (
    "JSON.stringify(Array.from(document.images).map(i => "
    "[i.src.slice(0, 80), i.complete && i.naturalWidth > 0]))"
)


def _errors_from(events: list[dict[str, Any]]) -> list[str]:
    errors = []
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            text = " ".join(
                str(a.get("value", a.get("description", ""))) for a in params.get("args", [])
            )
            errors.append(f"console.{params.get('type')}: {text}")
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            errors.append(
                f"exception: {details.get('text', '')} "
                f"{details.get('exception', {}).get('description', '')}".strip()
            )
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            errors.append(f"log: {entry.get('text', '')} {entry.get('url', '')}".strip())
    return errors


def _stop_process_group(proc: subprocess.Popen[bytes]) -> None:
    """Stop Chromium and every helper process it started (its own process group)."""
    for sig, wait_s in ((signal.SIGTERM, 10.0), (signal.SIGKILL, None)):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        try:
            proc.wait(timeout=wait_s)
            break
        except subprocess.TimeoutExpired:
            continue
    # Helpers outlive the main process for a moment: wait until the group is gone.
    for _ in range(100):
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.02)


def check_page(
    html_path: Path, screenshot_path: Path, timeout_s: float = 30.0, width_px: int = 1200
) -> PageCheck:
    """Load a local HTML file in headless Chromium and report its images and errors.

    Args:
        html_path: The page to open (a local file).
        screenshot_path: Where to save the full-page PNG screenshot.
        timeout_s: Limit for the whole check [s].
        width_px: Viewport width [px].

    Raises:
        BrowserError: Chromium is missing, does not start or does not answer in time.
    """
    exe = find_chromium()
    page = Path(html_path).resolve()
    if not page.is_file():
        raise BrowserError(f"{page}: no such page to open")
    deadline = time.monotonic() + timeout_s
    # Chromium's helper processes may still write into the profile for a moment after the
    # browser is stopped: the whole process group is stopped, and a late file in the
    # temporary profile is not an error of the page.
    with tempfile.TemporaryDirectory(
        prefix="armswing-chromium-", ignore_cleanup_errors=True
    ) as profile:
        args = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--no-default-browser-check",
            "--mute-audio",
            f"--user-data-dir={profile}",
            "--remote-debugging-port=0",
            f"--window-size={width_px},900",
            "about:blank",
        ]
        # Chromium's own temporary files (org.chromium.Chromium.*) go inside the profile,
        # which is removed with it, not into the system's temporary directory.
        own_tmp = Path(profile) / "tmp"
        own_tmp.mkdir()
        proc = subprocess.Popen(
            args,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            env={**os.environ, "TMPDIR": str(own_tmp)},
        )
        try:
            port_file = Path(profile) / "DevToolsActivePort"
            while not (port_file.is_file() and port_file.read_text().strip()):
                if proc.poll() is not None:
                    raise BrowserError(f"{exe} exited with code {proc.returncode} at start")
                if time.monotonic() > deadline:
                    raise BrowserError(f"{exe} did not open its DevTools port in {timeout_s} s")
                time.sleep(0.05)
            port = int(port_file.read_text().split()[0])
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                targets = json.loads(r.read().decode("utf-8"))
            pages = [t for t in targets if t.get("type") == "page"]
            if not pages:
                raise BrowserError("Chromium has no page target")
            ws = _WebSocket(pages[0]["webSocketDebuggerUrl"], timeout_s)
            try:
                session = _Session(ws, deadline)
                for domain in ("Page", "Runtime", "Log"):
                    session.call(f"{domain}.enable")
                session.call("Page.navigate", url=page.as_uri())
                session.wait_for("Page.loadEventFired")
                images = json.loads(
                    session.call("Runtime.evaluate", expression=_IMAGES_JS, returnByValue=True)[
                        "result"
                    ]["value"]
                )
                title = session.call(
                    "Runtime.evaluate", expression="document.title", returnByValue=True
                )["result"].get("value", "")
                metrics = session.call("Page.getLayoutMetrics")
                size = metrics.get("cssContentSize") or metrics["contentSize"]
                shot = session.call(
                    "Page.captureScreenshot",
                    format="png",
                    captureBeyondViewport=True,
                    clip={
                        "x": 0,
                        "y": 0,
                        "width": size["width"],
                        "height": min(size["height"], 16000),
                        "scale": 1,
                    },
                )
                screenshot_path.parent.mkdir(parents=True, exist_ok=True)
                screenshot_path.write_bytes(base64.b64decode(shot["data"]))
                errors = _errors_from(session.events)
            finally:
                ws.close()
        finally:
            _stop_process_group(proc)
    return PageCheck(
        images=tuple((str(src), bool(ok)) for src, ok in images),
        console_errors=tuple(errors),
        screenshot=screenshot_path,
        title=str(title),
    )
