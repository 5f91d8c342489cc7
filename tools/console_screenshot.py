"""Take the README's screenshot of the operator console: the clapping scenario, held while the robot attends.

    .venv/bin/python tools/console_screenshot.py [docs/console.png]

Needs Debian's chromium and the test extras (playwright), as the console's tests do.
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
HOLD_AT = 161.0  # s: person3 claps, the robot has turned to attend


def main(out: Path) -> None:
    from playwright.sync_api import sync_playwright

    proc = subprocess.Popen([sys.executable, "-m", "missionctl", "sim", "--scenario", "clapping", "--quiet",
                             "--console", "0", "--speed", "40"], stderr=subprocess.PIPE, text=True, cwd=ROOT)
    url = next(m.group(1) for line in proc.stderr if (m := re.match(r"console: (\S+)", line)))
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch_persistent_context(tempfile.mkdtemp(), executable_path="/usr/bin/chromium",
                                                           headless=True, args=FLAGS,
                                                           viewport={"width": 1400, "height": 960})
            page = browser.new_page()
            page.goto(url)
            def wait_for(t: float) -> None:
                while float(page.get_by_test_id("time").text_content().split()[0]) < t:
                    page.wait_for_timeout(20)

            wait_for(HOLD_AT - 15)
            page.get_by_test_id("speed").select_option("2")  # slow down to stop where wanted
            wait_for(HOLD_AT)
            page.get_by_test_id("pause").click()
            time.sleep(0.5)
            page.screenshot(path=str(out), full_page=True)
            browser.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(10)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "console.png")
