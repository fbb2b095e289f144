"""Open pages in a real headless Chromium (through Playwright) to check and time them.

The browser is the system's (Debian's ``chromium`` package), never one Playwright downloads; it runs
with a fresh profile and no network features, so a page that tried to fetch anything would show it.
Used by the browser tests and ``bench/bench_view.py``; Playwright is imported only here.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

CHROMIUM_ARGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync")
CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser")


def chromium_path() -> str | None:
    """The system Chromium (``LOCOMO_CHROMIUM`` overrides), or None when there is none."""
    wanted = os.environ.get("LOCOMO_CHROMIUM")
    if wanted:
        return wanted if os.path.isfile(wanted) else None
    for path in CANDIDATES:
        if os.path.isfile(path):
            return path
    found = shutil.which("chromium")
    return found


def missing() -> str | None:
    """Why pages cannot be opened here (no Chromium, no Playwright), or None when they can."""
    if chromium_path() is None:
        return "no system Chromium (apt-get install chromium, or set LOCOMO_CHROMIUM)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the playwright package is not installed (pip install -e '.[test]')"
    return None


@contextmanager
def browser(width: int = 1400, height: int = 900) -> Iterator[Any]:
    """A Playwright browser context on the system Chromium with a fresh, throw-away profile."""
    from playwright.sync_api import sync_playwright

    executable = chromium_path()
    if executable is None:
        raise RuntimeError(missing() or "no Chromium")
    with sync_playwright() as pw, tempfile.TemporaryDirectory(prefix="locomo-chromium-") as profile:
        context = pw.chromium.launch_persistent_context(
            profile, executable_path=executable, args=list(CHROMIUM_ARGS), headless=True,
            viewport={"width": width, "height": height})
        try:
            yield context
        finally:
            context.close()
