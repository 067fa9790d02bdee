"""Where the system's Chromium is: the one lookup armswing's headless-browser uses share
(``armswing robot show --screenshot``, the report checks in the tests)."""

from __future__ import annotations

import os
import shutil

from armswing.errors import ArmswingError

CHROMIUM_NAMES: tuple[str, ...] = ("chromium", "chromium-browser", "google-chrome", "chrome")
"""Executables tried in this order (``ARMSWING_CHROMIUM`` overrides)."""
INSTALL_HINT = "install it with: apt-get update && apt-get install -y chromium"


class ChromiumNotFoundError(ArmswingError):
    """No Chromium executable (the message names the fix)."""


def find_chromium() -> str:
    """Path of the Chromium executable: ``ARMSWING_CHROMIUM`` if set, else the first of
    :data:`CHROMIUM_NAMES` on the PATH.

    Raises:
        ChromiumNotFoundError: none found, or the override is not an executable.
    """
    override = os.environ.get("ARMSWING_CHROMIUM")
    if override:
        found = shutil.which(override)
        if found is None:
            raise ChromiumNotFoundError(f"ARMSWING_CHROMIUM={override!r} is not an executable")
        return found
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise ChromiumNotFoundError(
        f"no Chromium found (tried {', '.join(CHROMIUM_NAMES)}); {INSTALL_HINT}"
    )
