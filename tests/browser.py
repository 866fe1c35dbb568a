"""Headless Chromium for the browser tests, driven by Playwright (test-only tooling).

The browser tests (``-m browser``) open the pages ``elastocap paper`` and ``elastocap explore``
write in Debian's ``chromium`` (``.ci/run`` installs it with apt) through Playwright's Python
API: Playwright talks to the browser it is given by ``executable_path`` over the DevTools
protocol, so no browser of its own is downloaded.  :func:`chromium_page` opens one page and
collects the errors the page reports (console errors, uncaught exceptions).

It replaced a 240-line DevTools client of the package's own: starting Chromium, opening the
explorer page, waiting until it is ready, one selection and closing took 11.1 s with Playwright
against 10.5 s with that client (median of 3 on the shared 2-core machine at load 13, most of it
Chromium rendering the page).  Selenium would need Debian's ``chromium-driver`` as well.
"""

from __future__ import annotations

import os
import shutil
from contextlib import contextmanager

import pytest

__all__ = ["CHROMIUM_FLAGS", "find_chromium", "chromium_page", "needs_browser", "drag"]

#: flags for a sandbox-free headless start in a container without a GPU
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files")


def find_chromium() -> str | None:
    """Path of Debian's Chromium (``chromium``, or ``chromium-browser``), or None."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _playwright_installed() -> bool:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return False
    return True


def needs_browser(test):
    """Mark ``test`` as a browser test: skipped without Chromium or Playwright, except in CI
    (``CI=true``), where a missing browser is a failure (``.ci/run`` installs both)."""
    skip = pytest.mark.skipif(
        os.environ.get("CI") != "true" and not (find_chromium() and _playwright_installed()),
        reason="needs Debian's chromium and playwright (pip install -e '.[test]')",
    )
    return pytest.mark.browser(skip(test))


@contextmanager
def chromium_page(*, width: int = 1280, height: int = 900, timeout_ms: float = 60_000):
    """``(page, errors)``: a Playwright :class:`~playwright.sync_api.Page` in headless Chromium of
    ``width`` x ``height`` CSS pixels, and the list the page's errors are appended to."""
    from playwright.sync_api import sync_playwright

    exe = find_chromium()
    assert exe, "chromium is required for the browser tests (.ci/run installs it)"
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=list(CHROMIUM_FLAGS))
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            page.set_default_timeout(timeout_ms)
            errors: list[str] = []
            page.on("console", lambda msg: errors.append(f"console: {msg.text}") if msg.type == "error" else None)
            page.on("pageerror", lambda exc: errors.append(f"exception: {exc}"))
            yield page, errors
        finally:
            browser.close()


def drag(page, start, end, steps: int = 8) -> None:
    """Press the left button at ``start``, move in ``steps`` to ``end`` and release (CSS pixels)."""
    page.mouse.move(*start)
    page.mouse.down()
    page.mouse.move(*end, steps=steps)
    page.mouse.up()
