"""Fixtures shared by the console's tests: a `missionctl` run serving its console, and headless Chromium."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# The runs in the tests' own processes get numpy's BLAS on one thread, as a missionctl process does (cli.main).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# A shell without job control starts its background jobs with SIGINT ignored (`pytest &` in a script), and the
# processes the tests start would inherit that: the Ctrl-C sent to them would go unheard and the test would wait
# out its limit. With a handler here, each child starts with the default, as from a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
CHROMIUM = "/usr/bin/chromium"
#: the flags this machine's closed network needs (no background connections, no sandbox as root)
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]


class Served:
    """A `missionctl sim|run ... --console` process and the URL it printed."""

    def __init__(self, proc: subprocess.Popen, url: str, lines: list[str]):
        self.proc, self.url, self.lines = proc, url, lines

    @property
    def base(self) -> str:
        return self.url.split("?")[0]

    @property
    def port(self) -> int:
        return int(re.search(r":(\d+)/", self.url).group(1))


@contextmanager
def console_run(*args: str, stdin=subprocess.DEVNULL) -> Iterator[Served]:
    """Start ``missionctl ARGS`` (with a --console) and wait for its console's URL; stop it afterwards."""
    proc = subprocess.Popen([sys.executable, "-m", "missionctl", *args], stdin=stdin, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=ROOT, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    lines: list[str] = []
    url = None
    for line in proc.stderr:
        lines.append(line)
        m = re.match(r"console: (http://\S+)", line)
        if m:
            url = m.group(1)
            break
    if url is None:
        proc.wait(10)
        pytest.fail("the console did not start:\n" + "".join(lines))
    try:
        yield Served(proc, url, lines)
    finally:
        interrupt(proc)
        proc.stdout.close()
        proc.stderr.close()


def interrupt(proc: subprocess.Popen, timeout: float = 10.0) -> None:
    """Ctrl-C a missionctl process (it stops its robot and its console), and kill it if it will not end."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    """One headless Chromium for the session (Debian's, driven by Playwright); skipped only if it cannot be had."""
    if not (os.path.exists(CHROMIUM) or shutil.which("chromium")):
        pytest.skip(f"no chromium at {CHROMIUM}: `make test` installs it with apt where it can "
                    "(apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("the playwright package is missing: pip install -e '.[test]'")
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM if os.path.exists(CHROMIUM)
            else shutil.which("chromium"), headless=True, args=CHROMIUM_FLAGS, viewport={"width": 1400, "height": 1000})
        context.set_default_timeout(20_000)
        yield context
        context.close()


@pytest.fixture
def page(browser):
    """A fresh page; any script error on it fails the test."""
    page = browser.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    yield page
    page.close()
    assert not errors, errors


def pytest_collection_finish(session: pytest.Session) -> None:
    """Spare the tests the garbage collector's walks over what collection built.

    A worker's collection leaves a few hundred thousand long-lived objects (modules, Hypothesis strategies,
    items), and every full collection walked them again. Frozen, with young collections every 20,000
    allocations instead of 700, the two workers spent 2.6 s of CPU collecting instead of 4.3 s. The processes
    the tests start keep Python's defaults.
    """
    import gc

    gc.collect()
    gc.freeze()
    gc.set_threshold(20_000, 20, 20)
