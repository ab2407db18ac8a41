"""Open a page in headless Chromium over the DevTools protocol and report what a reader would see:
the title, the images that rendered, the console errors, and a screenshot.

Chromium comes from the system (Debian's `chromium-headless-shell` or `chromium`); the protocol
is spoken over tornado's websocket client (tornado comes with the notebook kernel)."""

from __future__ import annotations

import asyncio
import base64
import contextlib
import functools
import http.server
import json
import os
import shutil
import signal
import socket
import subprocess
import threading
import time
import urllib.request
from pathlib import Path

BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser", "google-chrome")


def find_browser() -> str | None:
    return next((p for p in map(shutil.which, BROWSERS) if p), None)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def serve(directory: Path):
    """An HTTP server for `directory` on a free local port: **yields** its base URL."""
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(directory))
    handler.log_message = lambda *a, **k: None
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    t = threading.Thread(target=httpd.serve_forever, daemon=True)
    t.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}"
    finally:
        httpd.shutdown()
        httpd.server_close()


@contextlib.contextmanager
def browser(binary: str):
    """A headless Chromium with its DevTools endpoint: **yields** the endpoint's base URL.

    It runs in a process group of its own, ended as a whole on exit: Debian's
    `chromium-headless-shell` is a shell script that starts the browser as its child, so ending
    the script alone would leave the browser running after the suite."""
    port = _free_port()
    proc = subprocess.Popen(
        [
            binary,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            f"--remote-debugging-port={port}",
            "--window-size=1280,1600",
            "about:blank",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(200):
            try:
                urllib.request.urlopen(f"{base}/json/version", timeout=1).read()
                break
            except OSError:
                time.sleep(0.1)
        else:
            raise RuntimeError(f"{binary} did not open its DevTools port")
        yield base
    finally:
        _end_group(proc)


def _end_group(proc: subprocess.Popen) -> None:
    """SIGTERM to `proc`'s process group, then SIGKILL to whatever of it is left after 10 s."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGTERM)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=10)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.killpg(proc.pid, 0)  # anyone left in the group?
        except ProcessLookupError:
            return
        time.sleep(0.1)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)


_PROBE = """(() => {
  const imgs = Array.from(document.images);
  return JSON.stringify({
    title: document.title,
    h1: (document.querySelector("h1") || {}).textContent || "",
    images: imgs.map(i => ({src: i.src.slice(0, 40), w: i.naturalWidth, h: i.naturalHeight})),
  });
})()"""


async def _visit(devtools: str, url: str, screenshot: Path | None, settle: float) -> dict:
    from tornado.websocket import websocket_connect

    targets = json.loads(urllib.request.urlopen(f"{devtools}/json", timeout=5).read())
    page = next(t for t in targets if t["type"] == "page")
    ws = await websocket_connect(page["webSocketDebuggerUrl"], max_message_size=1 << 28)
    errors: list[str] = []
    pending: dict[int, asyncio.Future] = {}
    loaded = asyncio.Event()
    counter = iter(range(1, 1 << 30))

    async def reader():
        while True:
            raw = await ws.read_message()
            if raw is None:
                return
            msg = json.loads(raw)
            if "id" in msg and msg["id"] in pending:
                pending.pop(msg["id"]).set_result(msg)
                continue
            method, params = msg.get("method"), msg.get("params", {})
            if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
                args = " ".join(
                    str(a.get("value", a.get("description", ""))) for a in params["args"]
                )
                errors.append(f"console.{params['type']}: {args}")
            elif method == "Runtime.exceptionThrown":
                d = params["exceptionDetails"]
                errors.append(f"exception: {d.get('exception', {}).get('description', d['text'])}")
            elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
                e = params["entry"]
                errors.append(f"log: {e['text']} {e.get('url', '')}".strip())
            elif method == "Page.loadEventFired":
                loaded.set()

    task = asyncio.ensure_future(reader())

    async def call(method, **params):
        i = next(counter)
        fut = asyncio.get_running_loop().create_future()
        pending[i] = fut
        await ws.write_message(json.dumps({"id": i, "method": method, "params": params}))
        return (await asyncio.wait_for(fut, 60))["result"]

    try:
        for domain in ("Runtime", "Log", "Page"):
            await call(f"{domain}.enable")
        await call("Page.navigate", url=url)
        await asyncio.wait_for(loaded.wait(), 60)
        await asyncio.sleep(settle)  # late scripts, lazy images
        probe = await call("Runtime.evaluate", expression=_PROBE, returnByValue=True)
        report = json.loads(probe["result"]["value"])
        if screenshot is not None:
            shot = await call("Page.captureScreenshot", format="png", captureBeyondViewport=False)
            screenshot.write_bytes(base64.b64decode(shot["data"]))
        report["errors"] = errors
        return report
    finally:
        ws.close()
        task.cancel()


def visit(devtools: str, url: str, screenshot: Path | None = None, settle: float = 1.5) -> dict:
    """Load `url` and report `title`, `h1`, `images` (src prefix, natural size) and `errors`
    (console errors, uncaught exceptions, failed loads); save a PNG to `screenshot`."""
    return asyncio.run(_visit(devtools, url, screenshot, settle))
