"""Regenerate docs/explorer.png: the explorer at Gamma = 100, H_inf = 8 in headless Chromium.

    python docs/make_explorer_screenshot.py [EXPLORER.html]

Without an argument the page is generated first (``elastocap explore``, ~30 s).
"""

import os
import subprocess
import sys
import tempfile
import time

from elastocap.explorer.headless import HeadlessChromium

HERE = os.path.dirname(os.path.abspath(__file__))


def main(argv):
    path = argv[1] if len(argv) > 1 else os.path.join(tempfile.mkdtemp(), "explorer.html")
    if len(argv) < 2:
        subprocess.run([sys.executable, "-m", "elastocap.cli", "explore", "-o", path], check=True)
    with HeadlessChromium(width=1280, height=1060) as browser:
        browser.open("file://" + os.path.abspath(path))
        browser.wait_for("document.body.getAttribute('data-explorer-ready')", timeout=60)
        browser.evaluate("elastocapExplorer.select(100, 8); document.getElementById('frame').value")
        time.sleep(0.5)
        png = browser.screenshot()
        if browser.errors:
            raise SystemExit(f"page errors: {browser.errors}")
    out = os.path.join(HERE, "explorer.png")
    with open(out, "wb") as fh:
        fh.write(png)
    print(out)


if __name__ == "__main__":
    main(sys.argv)
