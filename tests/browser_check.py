"""Open a report in headless Chromium and say what failed: images, console, exceptions.

Test helper (``from browser_check import check_page``): Playwright drives the system's
Chromium (Debian's ``chromium`` package, ``apt-get install -y chromium``, installed by
``.ci/install-system-deps.sh``), never a browser build of Playwright's own, so no
``playwright install`` is needed. :func:`check_page` loads a local HTML file, waits for
its ``load`` event, lists every ``<img>`` that did not load, collects console errors,
uncaught exceptions and failed resource loads, and saves a full-page screenshot.
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from playwright.sync_api import ConsoleMessage, Request, sync_playwright
from playwright.sync_api import Error as PlaywrightError

from armswing.chromium import ChromiumNotFoundError
from armswing.chromium import find_chromium as armswing_find_chromium
from armswing.errors import ArmswingError

#: Screenshots stop at this height [px] (Chromium's largest texture is 16384 px).
MAX_SCREENSHOT_HEIGHT_PX = 16000
#: Chromium logs a failed load of a resource as a console error starting with this.
_FAILED_LOAD = "Failed to load resource:"


class BrowserError(ArmswingError):
    """Chromium is missing, did not start, or did not answer in time."""


def find_chromium() -> str:
    """Path of the Chromium executable; :class:`BrowserError` naming the fix if none."""
    try:
        return armswing_find_chromium()
    except ChromiumNotFoundError as e:
        raise BrowserError(str(e)) from None


@dataclass(frozen=True)
class PageCheck:
    """What happened when a page was loaded.

    Attributes:
        images: ``(src, loaded)`` of every ``<img>`` (``src`` cut to 80 characters).
        console_errors: Console messages of level error, uncaught exceptions and failed
            resource loads, as text.
        screenshot: Path of the full-page PNG screenshot.
        title: The page's ``<title>``.
        first_table: The text of the page's first ``<table>`` as Chromium lays it out:
            its caption, then its rows of cells (header first); empty if it has none.
    """

    images: tuple[tuple[str, bool], ...]
    console_errors: tuple[str, ...]
    screenshot: Path
    title: str
    first_table: tuple[tuple[str, ...], ...] = ()

    @property
    def broken_images(self) -> tuple[str, ...]:
        return tuple(src for src, ok in self.images if not ok)


_IMAGES_JS = (
    "Array.from(document.images).map(i => [i.src.slice(0, 80), i.complete && i.naturalWidth > 0])"
)
_FIRST_TABLE_JS = (
    "(() => { const t = document.querySelector('table'); if (!t) return []; "
    "return [[t.caption ? t.caption.innerText : '']].concat(Array.from(t.rows).map("
    "r => Array.from(r.cells).map(c => c.innerText.trim()))); })()"
)
_SIZE_JS = (
    "[document.documentElement.scrollWidth, "
    "Math.max(document.documentElement.scrollHeight, document.body ? document.body.scrollHeight : 0)]"
)


class _Errors:
    """Console errors, uncaught exceptions and failed loads, in the order they came."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.failed_urls: set[str] = set()
        self.failed_requests: list[tuple[str, str]] = []

    def console(self, message: ConsoleMessage) -> None:
        if message.type not in ("error", "assert"):
            return
        if message.text.startswith(_FAILED_LOAD):
            url = message.location.get("url", "")
            self.failed_urls.add(url)
            self.lines.append(f"log: {message.text} {url}".strip())
        else:
            self.lines.append(f"console.{message.type}: {message.text}")

    def page_error(self, error: PlaywrightError) -> None:
        self.lines.append(f"exception: {error.name}: {error.message}".strip())

    def request_failed(self, request: Request) -> None:
        self.failed_requests.append((request.url, request.failure or "failed"))

    def all(self) -> tuple[str, ...]:
        # A failed request that Chromium did not also log as a console error.
        unlogged = [
            f"log: {_FAILED_LOAD} {failure} {url}"
            for url, failure in self.failed_requests
            if url not in self.failed_urls
        ]
        return (*self.lines, *unlogged)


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
    page_file = Path(html_path).resolve()
    if not page_file.is_file():
        raise BrowserError(f"{page_file}: no such page to open")
    deadline = time.monotonic() + timeout_s

    def left_ms() -> float:
        left = deadline - time.monotonic()
        if left <= 0:
            raise BrowserError(f"Chromium did not answer in {timeout_s} s")
        return 1000.0 * left

    errors = _Errors()
    # Chromium's own temporary, cache and config files (org.chromium.Chromium.*, crash
    # report settings) go into a folder removed afterwards, not into the system's
    # temporary directory or the home folder; a late file of one of its helper processes
    # is not an error of the page.
    with tempfile.TemporaryDirectory(
        prefix="armswing-chromium-", ignore_cleanup_errors=True
    ) as own_tmp:
        try:
            with sync_playwright() as playwright:
                try:
                    browser = playwright.chromium.launch(
                        executable_path=exe,
                        headless=True,
                        args=["--disable-gpu", "--disable-dev-shm-usage", "--mute-audio"],
                        env={
                            **os.environ,
                            "TMPDIR": own_tmp,
                            "XDG_CACHE_HOME": own_tmp,
                            "XDG_CONFIG_HOME": own_tmp,
                        },
                        timeout=left_ms(),
                    )
                except PlaywrightError as err:
                    raise BrowserError(f"{exe} did not start: {err.message}") from err
                try:
                    page = browser.new_page(viewport={"width": width_px, "height": 900})
                    page.set_default_timeout(left_ms())
                    page.on("console", errors.console)
                    page.on("pageerror", errors.page_error)
                    page.on("requestfailed", errors.request_failed)
                    page.goto(page_file.as_uri(), wait_until="load", timeout=left_ms())
                    images = page.evaluate(_IMAGES_JS)
                    title = page.title()
                    first_table = page.evaluate(_FIRST_TABLE_JS)
                    width, height = page.evaluate(_SIZE_JS)
                    screenshot_path.parent.mkdir(parents=True, exist_ok=True)
                    page.screenshot(
                        path=screenshot_path,
                        type="png",
                        full_page=True,
                        clip={
                            "x": 0,
                            "y": 0,
                            "width": max(int(width), 1),
                            "height": max(min(int(height), MAX_SCREENSHOT_HEIGHT_PX), 1),
                        },
                        timeout=left_ms(),
                    )
                finally:
                    browser.close()
        except PlaywrightError as err:
            raise BrowserError(f"Chromium failed on {page_file}: {err.message}") from err
    return PageCheck(
        images=tuple((str(src), bool(ok)) for src, ok in images),
        console_errors=errors.all(),
        screenshot=screenshot_path,
        title=str(title),
        first_table=tuple(tuple(str(c) for c in row) for row in first_table),
    )
