"""``--screenshot``: the page of a viewer's server in headless Chromium (Playwright,
imported only then), saved as a PNG once the browser has drawn the scene."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import viser

from armswing.viewer.scene import ShowError
from armswing.viewer.server import _local_url

#: Browser window of ``--screenshot`` [px].
SCREENSHOT_SIZE_PX = (1280, 800)
#: Limit for the whole ``--screenshot`` (start Chromium, load, render, save) [s].
SCREENSHOT_TIMEOUT_S = 90.0
#: Chromium executables tried in this order (``ARMSWING_CHROMIUM`` overrides).
#: Chromium's flags: WebGL on the CPU (SwiftShader), which headless Chromium without a GPU
#: only allows when asked to.
CHROMIUM_ARGS = ("--enable-unsafe-swiftshader", "--disable-dev-shm-usage", "--mute-audio")
HIDE_NOTIFICATIONS_CSS = (
    ".mantine-Notifications-root, .mantine-Notification-root { display: none !important; }"
)


def find_chromium() -> str:
    """Path of the system's Chromium (:func:`armswing.chromium.find_chromium`)."""
    from armswing.chromium import ChromiumNotFoundError
    from armswing.chromium import find_chromium as find

    try:
        return find()
    except ChromiumNotFoundError as e:
        raise ShowError(f"--screenshot needs Chromium: {e}") from None


def _wait_for_client(server: viser.ViserServer, deadline: float) -> Any:
    while time.monotonic() < deadline:
        clients = server.get_clients()
        if clients:
            return next(iter(clients.values()))
        time.sleep(0.05)
    raise ShowError("the page did not connect to the viewer's server in time")


def save_screenshot(
    server: viser.ViserServer,
    path: Path,
    timeout_s: float = SCREENSHOT_TIMEOUT_S,
) -> None:
    """Open the server's page in headless Chromium, wait until it has drawn the scene,
    and save a PNG screenshot of the page to ``path``.

    "Drawn" is the page's answer to a render request (``ClientHandle.get_render``): the
    client answers only once it has received the whole scene and rendered a frame of it.

    Raises:
        ShowError: Playwright or Chromium is missing, or the page did not draw in time.
    """
    try:
        from playwright.sync_api import Error as PlaywrightError
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise ShowError("--screenshot needs Playwright: pip install playwright") from None
    exe = find_chromium()
    deadline = time.monotonic() + timeout_s

    def left_ms() -> float:
        left = deadline - time.monotonic()
        if left <= 0:
            raise ShowError(f"the page did not draw the scene within {timeout_s:g} s")
        return 1000.0 * left

    width, height = SCREENSHOT_SIZE_PX
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(
        prefix="armswing-chromium-", ignore_cleanup_errors=True
    ) as own_tmp:
        try:
            with sync_playwright() as playwright:
                browser = playwright.chromium.launch(
                    executable_path=exe,
                    headless=True,
                    args=list(CHROMIUM_ARGS),
                    env={
                        **os.environ,
                        "TMPDIR": own_tmp,
                        "XDG_CACHE_HOME": own_tmp,
                        "XDG_CONFIG_HOME": own_tmp,
                    },
                    timeout=left_ms(),
                )
                try:
                    page = browser.new_page(viewport={"width": width, "height": height})
                    page.set_default_timeout(left_ms())
                    page.goto(_local_url(server), wait_until="load", timeout=left_ms())
                    client = _wait_for_client(server, deadline)
                    try:
                        client.get_render(height // 4, width // 4, timeout=left_ms() / 1000.0)
                    except TimeoutError:
                        raise ShowError(
                            f"the page did not draw the scene within {timeout_s:g} s"
                        ) from None
                    # viser's notices ("Software WebGL rendering detected") would cover
                    # the scene.
                    page.add_style_tag(content=HIDE_NOTIFICATIONS_CSS)
                    page.wait_for_timeout(300)
                    page.screenshot(path=str(path), type="png", timeout=left_ms())
                finally:
                    browser.close()
        except PlaywrightError as err:
            raise ShowError(f"Chromium ({exe}) failed: {err.message}") from None
