"""Drive headless Chromium over the DevTools protocol on a pipe (no extra Python packages).

Chromium started with ``--remote-debugging-pipe`` reads DevTools-protocol commands (JSON, each
terminated by a NUL byte) from file descriptor 3 and writes responses and events to descriptor 4.
:class:`HeadlessChromium` speaks that protocol with the standard library only, so that the
explorer's browser test and its screenshot script need nothing beyond Debian's ``chromium``
package: open a page, evaluate JavaScript, dispatch real mouse events, collect console errors,
take a screenshot.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import signal
import tempfile
import time

__all__ = ["HeadlessChromium", "find_chromium", "BrowserError"]

#: flags for a quiet, sandbox-free headless start on a machine without network (Debian chromium)
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-extensions", "--allow-file-access-from-files", "--hide-scrollbars",
    "--remote-debugging-pipe",
)
#: seconds to wait for one protocol answer
DEFAULT_TIMEOUT = 60.0


class BrowserError(RuntimeError):
    """The browser did not start, died, or answered a command with an error."""


def find_chromium() -> str | None:
    """Path of a Chromium executable (``chromium`` or ``chromium-browser``), or None."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


class HeadlessChromium:
    """One headless Chromium with one page, driven over the DevTools pipe.

    Use as a context manager::

        with HeadlessChromium(width=1200, height=900) as browser:
            browser.open("file:///path/page.html")
            browser.evaluate("document.title")
            browser.click(300, 200)
            png = browser.screenshot()

    ``errors`` collects every console error, uncaught exception and failed load that the page
    reported.
    """

    def __init__(self, executable: str | None = None, *, width: int = 1280, height: int = 900,
                 scale: float = 1.0, timeout: float = DEFAULT_TIMEOUT):
        self.executable = executable or find_chromium()
        if not self.executable:
            raise BrowserError("no Chromium found (Debian package `chromium`)")
        self.width, self.height, self.scale, self.timeout = int(width), int(height), float(scale), timeout
        self.errors: list[str] = []
        self._events: list[dict] = []
        self._buffer = b""
        self._next_id = 0
        self._pid = None
        self._profile = None
        self._session = None

    # ------------------------------------------------------------------ lifecycle
    def __enter__(self) -> "HeadlessChromium":
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self) -> None:
        self._profile = tempfile.mkdtemp(prefix="elastocap-chromium-")
        cmd_r, self._cmd_w = os.pipe()
        self._resp_r, resp_w = os.pipe()
        devnull = os.open(os.devnull, os.O_RDWR)
        argv = [self.executable, *CHROMIUM_FLAGS, f"--user-data-dir={self._profile}",
                f"--window-size={self.width},{self.height}", "about:blank"]
        actions = [(os.POSIX_SPAWN_DUP2, cmd_r, 3), (os.POSIX_SPAWN_DUP2, resp_w, 4),
                   (os.POSIX_SPAWN_DUP2, devnull, 0), (os.POSIX_SPAWN_DUP2, devnull, 1),
                   (os.POSIX_SPAWN_DUP2, devnull, 2)]
        try:
            self._pid = os.posix_spawn(self.executable, argv, os.environ, file_actions=actions)
        finally:
            for fd in (cmd_r, resp_w, devnull):
                os.close(fd)
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self._session = self.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.send(f"{domain}.enable")
        self.send("Emulation.setDeviceMetricsOverride", width=self.width, height=self.height,
                  deviceScaleFactor=self.scale, mobile=False)

    def close(self) -> None:
        if self._pid is not None:
            try:
                self.send("Browser.close", _session=False, _wait=False)
            except (BrowserError, OSError):
                pass
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline:
                pid, _ = os.waitpid(self._pid, os.WNOHANG)
                if pid:
                    break
                time.sleep(0.05)
            else:
                os.kill(self._pid, signal.SIGKILL)
                os.waitpid(self._pid, 0)
            self._pid = None
            for fd in (self._cmd_w, self._resp_r):
                os.close(fd)
        if self._profile:
            shutil.rmtree(self._profile, ignore_errors=True)
            self._profile = None

    # ------------------------------------------------------------------ protocol
    def send(self, method: str, _session: bool = True, _wait: bool = True, **params) -> dict:
        """Send one command and return its ``result`` (raises :class:`BrowserError` on error)."""
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params}
        if _session and self._session:
            msg["sessionId"] = self._session
        os.write(self._cmd_w, json.dumps(msg).encode() + b"\0")
        if not _wait:
            return {}
        want = self._next_id
        while True:
            reply = self._read()
            if reply.get("id") == want:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error'].get('message')}")
                return reply.get("result", {})
            self._event(reply)

    def _read(self, timeout: float | None = None) -> dict:
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("no answer from Chromium in time")
            ready, _, _ = select.select([self._resp_r], [], [], left)
            if ready:
                chunk = os.read(self._resp_r, 1 << 20)
                if not chunk:
                    raise BrowserError("Chromium closed the DevTools pipe (it exited)")
                self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def _event(self, msg: dict) -> None:
        method, params = msg.get("method", ""), msg.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            args = params.get("args", [])
            self.errors.append("console: " + " ".join(str(a.get("value", a.get("description", ""))) for a in args))
        elif method == "Runtime.exceptionThrown":
            det = params.get("exceptionDetails", {})
            self.errors.append("exception: " + str(det.get("exception", {}).get("description", det.get("text"))))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            self.errors.append("log: " + params["entry"].get("text", ""))
        self._events.append(msg)

    def wait_event(self, method: str, timeout: float | None = None) -> dict:
        """Wait for the next event named ``method`` (events already received count)."""
        for k, ev in enumerate(self._events):
            if ev.get("method") == method:
                del self._events[k]
                return ev
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while True:
            msg = self._read(max(deadline - time.monotonic(), 0.0))
            if "id" in msg:
                continue
            self._event(msg)
            if msg.get("method") == method:
                self._events.pop()
                return msg

    # ------------------------------------------------------------------ page actions
    def open(self, url: str, timeout: float | None = None) -> None:
        """Navigate to ``url`` and wait for its load event."""
        self._events.clear()
        res = self.send("Page.navigate", url=url)
        if res.get("errorText"):
            raise BrowserError(f"cannot open {url}: {res['errorText']}")
        self.wait_event("Page.loadEventFired", timeout)

    def evaluate(self, expression: str, *, await_promise: bool = False):
        """Value of a JavaScript expression in the page (JSON-serialisable values)."""
        res = self.send("Runtime.evaluate", expression=expression, returnByValue=True,
                        awaitPromise=await_promise)
        if "exceptionDetails" in res:
            det = res["exceptionDetails"]
            raise BrowserError("page script failed: "
                               + str(det.get("exception", {}).get("description", det.get("text"))))
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str, timeout: float = 30.0, poll: float = 0.05):
        """Poll a JavaScript expression until it is truthy; return its value."""
        deadline = time.monotonic() + timeout
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise BrowserError(f"timed out waiting for {expression!r}")
            time.sleep(poll)

    def mouse(self, kind: str, x: float, y: float, *, buttons: int = 0) -> None:
        """One mouse event (``kind`` "mousePressed", "mouseReleased" or "mouseMoved") at CSS pixels."""
        extra = {"button": "left", "clickCount": 1} if kind != "mouseMoved" else {}
        self.send("Input.dispatchMouseEvent", type=kind, x=float(x), y=float(y), buttons=buttons, **extra)

    def click(self, x: float, y: float) -> None:
        """A left click at ``(x, y)`` CSS pixels of the viewport."""
        self.mouse("mouseMoved", x, y)
        self.mouse("mousePressed", x, y, buttons=1)
        self.mouse("mouseReleased", x, y)

    def drag(self, start, end, steps: int = 8) -> None:
        """Press at ``start``, move in ``steps`` to ``end`` and release (CSS pixels)."""
        (x0, y0), (x1, y1) = start, end
        self.mouse("mouseMoved", x0, y0)
        self.mouse("mousePressed", x0, y0, buttons=1)
        for k in range(1, steps + 1):
            f = k / steps
            self.mouse("mouseMoved", x0 + f * (x1 - x0), y0 + f * (y1 - y0), buttons=1)
        self.mouse("mouseReleased", x1, y1)

    def screenshot(self) -> bytes:
        """PNG of the viewport."""
        return base64.b64decode(self.send("Page.captureScreenshot", format="png")["data"])
