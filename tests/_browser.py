"""A headless Chromium driven over the DevTools protocol: load a page, evaluate, screenshot.

Debian's ``chromium`` package (``tests/install-tools.sh`` installs it); nothing downloads a
browser. The protocol runs over the browser's local WebSocket, with tornado's client (a
dependency of ``distributed``). Console errors, uncaught exceptions and failed loads are
collected while the page runs.
"""

from __future__ import annotations

import asyncio
import base64
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

from tornado.websocket import websocket_connect

#: The browser's executable: Debian's package, or CHROMIUM=/path.
CHROMIUM = (
    os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
)


class Browser:
    """One headless Chromium process with its DevTools port; close() ends it."""

    def __init__(self) -> None:
        if CHROMIUM is None:
            raise RuntimeError(
                "no chromium on PATH: run sh tests/install-tools.sh (Debian: apt-get install "
                "chromium)"
            )
        self.profile = tempfile.mkdtemp(prefix="fv-chromium-")
        self.proc = subprocess.Popen(
            [
                CHROMIUM,
                "--headless=new",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                "--no-default-browser-check",
                "--disable-extensions",
                "--mute-audio",
                "--autoplay-policy=no-user-gesture-required",
                "--allow-file-access-from-files",
                f"--user-data-dir={self.profile}",
                "--remote-debugging-port=0",
                "--window-size=1280,900",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.port = self._port()

    def _port(self) -> int:
        deadline = time.monotonic() + 30
        assert self.proc.stderr is not None
        while time.monotonic() < deadline:
            line = self.proc.stderr.readline()
            m = re.search(r"DevTools listening on ws://[^:]+:(\d+)/", line)
            if m:
                return int(m.group(1))
            if not line and self.proc.poll() is not None:
                break
        self.close()
        raise RuntimeError("chromium did not open its DevTools port within 30 s")

    def new_page(self) -> str:
        """A new tab; its WebSocket URL."""
        req = urllib.request.Request(
            f"http://127.0.0.1:{self.port}/json/new?about:blank", method="PUT"
        )
        with urllib.request.urlopen(req, timeout=10) as r:
            return json.loads(r.read())["webSocketDebuggerUrl"]

    def close(self) -> None:
        """End the browser and remove its profile."""
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        if self.proc.stderr is not None:
            self.proc.stderr.close()
        shutil.rmtree(self.profile, ignore_errors=True)


class Page:
    """A tab over the DevTools protocol (use ``async with``)."""

    def __init__(self, url: str) -> None:
        self.url = url
        self.errors: list[str] = []
        self._id = 0
        self._waiting: dict[int, asyncio.Future[Any]] = {}
        self._events: dict[str, asyncio.Event] = {}

    async def __aenter__(self) -> Page:
        self.ws = await websocket_connect(self.url, max_message_size=256 * 2**20)
        self._reader = asyncio.ensure_future(self._read())
        for domain in ("Page", "Runtime", "Log", "Network"):
            await self.send(f"{domain}.enable")
        return self

    async def __aexit__(self, *exc: object) -> None:
        self.ws.close()  # the reader ends when the close handshake is done, and the socket too
        try:
            await asyncio.wait_for(self._reader, timeout=10)
        except (TimeoutError, asyncio.CancelledError):
            self._reader.cancel()
        if self.ws.protocol is not None and self.ws.protocol.stream is not None:
            self.ws.protocol.stream.close()

    async def _read(self) -> None:
        while True:
            msg = await self.ws.read_message()
            if msg is None:
                return
            data = json.loads(msg)
            if "id" in data and data["id"] in self._waiting:
                self._waiting.pop(data["id"]).set_result(data)
                continue
            self._event(data.get("method", ""), data.get("params", {}))

    def _event(self, method: str, p: dict[str, Any]) -> None:
        if method == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            self.errors.append(f"exception: {d.get('exception', {}).get('description', d)}")
        elif method == "Runtime.consoleAPICalled" and p["type"] in ("error", "assert"):
            self.errors.append(
                "console: " + " ".join(str(a.get("value", a.get("description"))) for a in p["args"])
            )
        elif method == "Log.entryAdded" and p["entry"]["level"] == "error":
            self.errors.append(f"log: {p['entry']['text']} ({p['entry'].get('url', '')})")
        elif method == "Network.loadingFailed" and not p.get("canceled"):
            self.errors.append(f"load failed: {p.get('errorText')}")
        self._events.setdefault(method, asyncio.Event()).set()

    async def send(self, method: str, **params: Any) -> dict[str, Any]:
        """Call a protocol method; its result (an error reply raises)."""
        self._id += 1
        fut: asyncio.Future[Any] = asyncio.get_running_loop().create_future()
        self._waiting[self._id] = fut
        await self.ws.write_message(
            json.dumps({"id": self._id, "method": method, "params": params})
        )
        reply = await asyncio.wait_for(fut, timeout=60)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    async def goto(self, path: Path) -> None:
        """Open a file and wait for its load event."""
        self._events.pop("Page.loadEventFired", None)
        ev = self._events.setdefault("Page.loadEventFired", asyncio.Event())
        await self.send("Page.navigate", url=path.resolve().as_uri())
        await asyncio.wait_for(ev.wait(), timeout=60)

    async def js(self, expression: str) -> Any:
        """Evaluate ``expression`` (awaiting a promise); its value."""
        r = await self.send(
            "Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True
        )
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression[:60]}...: {r['exceptionDetails']}")
        return r["result"].get("value")

    async def screenshot(self) -> bytes:
        """A PNG of the whole page."""
        r = await self.send("Page.captureScreenshot", format="png", captureBeyondViewport=True)
        return base64.b64decode(r["data"])
