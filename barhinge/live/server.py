"""The local server of ``barhinge serve``: the live page, its websocket, file drops and exports (aiohttp).

Security of a server on the user's machine:

* it binds the loopback interface (127.0.0.1) unless told another host;
* every request and the websocket carry a random token (``?token=``, 128
  bits from `secrets`) compared in constant time, else 403;
* a request with an ``Origin`` header (every browser's websocket and
  ``fetch``) from anywhere but this server's own origin is refused (403):
  another site open in the same browser can neither drive nor read it.
  Bound to every interface (``0.0.0.0``, ``::``, as the user asked), the page
  may be opened by any of the machine's addresses: the origin the request's
  ``Host`` names is this server's then (a rebound name would still lack
  the token);
* a websocket message is at most `barhinge.live.protocol.MAX_MESSAGE` bytes,
  a dropped file at most `barhinge.live.protocol.MAX_UPLOAD`; a bad message
  or file is answered with the project's error, and the server goes on.

The solver runs in a worker thread (`barhinge.live.session.Session`); its
frames reach the event loop through ``call_soon_threadsafe``.  Each socket
holds only the newest frame and sends it once the page has said it drew the
one before (``drawn``), so a slow page skips states instead of queueing them.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import os
import secrets
import tempfile
from importlib import resources

from aiohttp import WSMsgType, web

from ..errors import BarhingeError, PatternError
from ..io.html import MAP_LABELS, page, topology
from .protocol import MAX_MESSAGE, MAX_UPLOAD, parse_command
from .session import Session

#: what the page may export: format -> (file suffix, content type)
EXPORTS = {"fold": (".fold", "application/json"), "obj": (".obj", "text/plain"),
           "stl": (".stl", "application/octet-stream"), "html": (".html", "text/html")}
#: pattern files the page may drop
DROP_SUFFIXES = (".fold", ".svg")
#: hosts that bind every interface (the page may then be opened by any address of the machine)
WILDCARD_HOSTS = ("0.0.0.0", "::", "")


def live_data(mesh, title: str) -> dict:
    """The page data of a live pattern: its topology and empty colour maps (filled by the frames)."""
    data = topology(mesh, title, f"{mesh.n_vertices} vertices, {len(mesh.faces)} triangles, live "
                                 "(explicit solver, then Newton and the certificate when it settles)")
    data.update({"positions": [], "maps": {name: {"label": label, "unit": unit, "scale": scale,
                                                  "lo": 0.0, "hi": 1.0, "data": []}
                                           for name, (label, unit, scale) in MAP_LABELS.items()},
                 "certificates": [], "labels": [], "note": ""})
    return data


class LiveServer:
    """The app: one pattern folding live (`Session`), shared by the sockets open on it.

    Parameters
    ----------
    mesh : CreasePattern
        Triangulated.
    host : str
    port : int
        0: any free port (`url` tells the one bound).
    title : str
    """

    def __init__(self, mesh, host: str = "127.0.0.1", port: int = 0, title: str = ""):
        self.host, self.port, self.title = host, port, title or (os.path.basename(mesh.source or "") or "pattern")
        self.token = secrets.token_urlsafe(16)
        self.mesh = mesh
        self.sockets = set()
        self.loop = None
        self.session = None
        self.runner = None
        self.last_frame = None

    # ---------------------------------------------------------------- lifecycle
    @property
    def origin(self) -> str:
        host = "127.0.0.1" if self.host in ("127.0.0.1", "0.0.0.0") else self.host
        return f"http://{'[' + host + ']' if ':' in host else host}:{self.port}"

    @property
    def url(self) -> str:
        return f"{self.origin}/?token={self.token}"

    async def start(self):
        self.loop = asyncio.get_running_loop()
        app = web.Application(middlewares=[self._guard], client_max_size=MAX_UPLOAD)
        app.add_routes([web.get("/", self._page), web.get("/ws", self._socket), web.post("/load", self._load),
                        web.get("/export", self._export)])
        self.runner = web.AppRunner(app, access_log=None)
        await self.runner.setup()
        site = web.TCPSite(self.runner, self.host, self.port)
        await site.start()
        self.port = site._server.sockets[0].getsockname()[1]
        self._new_session(self.mesh)

    async def stop(self):
        if self.session is not None:
            await asyncio.to_thread(self.session.stop)
        for ws in list(self.sockets):
            await ws.close()
        if self.runner is not None:
            await self.runner.cleanup()

    def _new_session(self, mesh):
        if self.session is not None:
            self.session.stop()
        self.mesh, self.last_frame = mesh, None
        self.session = Session(mesh, self._publish)
        self.session.start()

    # ---------------------------------------------------------------- guard: token and origin
    @web.middleware
    async def _guard(self, request, handler):
        token = request.query.get("token", "")
        if not hmac.compare_digest(token.encode(), self.token.encode()):
            return web.Response(status=403, text="barhinge serve: this request lacks the session's token "
                                                 "(open the URL that barhinge serve printed)")
        origin = request.headers.get("Origin")
        allowed = (self.origin, f"http://localhost:{self.port}")
        if self.host in WILDCARD_HOSTS:
            allowed += (f"http://{request.host}",)
        if origin is not None and origin not in allowed:
            return web.Response(status=403, text=f"barhinge serve: requests from {origin} are refused")
        return await handler(request)

    # ---------------------------------------------------------------- frames from the worker thread
    def _publish(self, kind, payload):
        self.loop.call_soon_threadsafe(self._deliver, kind, payload)

    def _deliver(self, kind, payload):
        if kind == "frame":
            self.last_frame = payload  # what a page that opens now is shown first
        for ws in list(self.sockets):
            if kind == "frame":
                ws.barhinge_latest = payload  # only the newest waits: older ones are dropped
                ws.barhinge_wake.set()
            else:
                asyncio.ensure_future(self._send_json(ws, {"type": kind, "message" if kind == "error" else
                                                           "certificate": payload}))

    async def _send_json(self, ws, msg):
        if not ws.closed:
            try:
                await ws.send_str(json.dumps(msg, allow_nan=False))
            except (ConnectionError, RuntimeError):
                pass

    async def _sender(self, ws):
        """Send the newest frame each time the page has drawn the one before."""
        while not ws.closed:
            await ws.barhinge_wake.wait()
            await ws.barhinge_drawn.wait()
            ws.barhinge_wake.clear()
            frame, ws.barhinge_latest = ws.barhinge_latest, None
            if frame is None or ws.closed:
                continue
            ws.barhinge_drawn.clear()
            try:
                await ws.send_bytes(frame)
            except (ConnectionError, RuntimeError):
                return

    # ---------------------------------------------------------------- routes
    async def _page(self, request):
        script = resources.files(__package__).joinpath("live.js").read_text(encoding="utf-8")
        text = page(live_data(self.mesh, self.title), extra_scripts=(script,),
                    csp_connect=f"'self' ws://{request.host}")
        return web.Response(text=text, content_type="text/html",
                            headers={"Cache-Control": "no-store", "Referrer-Policy": "no-referrer"})

    async def _socket(self, request):
        ws = web.WebSocketResponse(max_msg_size=MAX_MESSAGE, heartbeat=30)
        await ws.prepare(request)
        ws.barhinge_latest, ws.barhinge_wake, ws.barhinge_drawn = None, asyncio.Event(), asyncio.Event()
        ws.barhinge_drawn.set()
        self.sockets.add(ws)
        sender = asyncio.ensure_future(self._sender(ws))
        await self._send_json(ws, {"type": "pattern", "data": live_data(self.mesh, self.title)})
        if self.last_frame is not None:
            ws.barhinge_latest = self.last_frame
            ws.barhinge_wake.set()
        # no certificate yet: the page asks for its percent, and the state settled there is certified anew
        try:
            async for msg in ws:
                if msg.type != WSMsgType.TEXT:
                    await self._send_json(ws, {"type": "error", "message": "live command: send JSON text"})
                    continue
                try:
                    cmd = parse_command(msg.data, self.mesh.n_vertices)
                except BarhingeError as exc:  # one bad message: its error, and the socket goes on
                    await self._send_json(ws, {"type": "error", "message": str(exc)})
                    continue
                if cmd["type"] == "drawn":
                    ws.barhinge_drawn.set()
                else:
                    self.session.command(cmd)
        finally:
            self.sockets.discard(ws)
            sender.cancel()
        return ws

    async def _load(self, request):
        """A dropped pattern file: load, triangulate and fold it live; the project's error if it is bad.

        A bad file is an answer, ``{"error": message}`` with status 200, which
        the page shows; the pattern before stays.
        """
        name = os.path.basename(request.query.get("name", "dropped"))
        suffix = os.path.splitext(name)[1].lower()
        if suffix not in DROP_SUFFIXES:
            return web.json_response({"error": f"{name}: drop a crease pattern, a .fold or .svg file"})
        try:
            body = await request.read()
        except web.HTTPRequestEntityTooLarge:
            return web.json_response({"error": f"{name}: larger than {MAX_UPLOAD // 2 ** 20} MiB"}, status=413)
        try:
            mesh = await asyncio.to_thread(_read_pattern, name, suffix, body)
        except BarhingeError as exc:  # answered (200), not failed: the page shows the project's error
            return web.json_response({"error": str(exc)})
        self.title = name
        data = live_data(mesh, name)
        for ws in list(self.sockets):  # the new pattern first, then its frames
            ws.barhinge_latest = None
            await self._send_json(ws, {"type": "pattern", "data": data})
        await asyncio.to_thread(self._new_session, mesh)
        return web.json_response({"ok": True, "n_vertices": mesh.n_vertices})

    async def _export(self, request):
        fmt = request.query.get("format", "")
        if fmt not in EXPORTS:
            return web.json_response({"error": f"export format must be one of {', '.join(EXPORTS)}"}, status=400)
        suffix, ctype = EXPORTS[fmt]
        stem = os.path.splitext(self.title)[0] or "fold"
        try:
            result = await asyncio.wait_for(asyncio.wrap_future(self.session.export()), 60)
            body = await asyncio.to_thread(_write_result, result, suffix)
        except BarhingeError as exc:
            return web.json_response({"error": str(exc)}, status=400)
        return web.Response(body=body, content_type=ctype,
                            headers={"Content-Disposition": f'attachment; filename="{stem}{suffix}"'})


def _read_pattern(name: str, suffix: str, body: bytes):
    """A dropped file's triangulated pattern, read by the project's loader under the file's own name."""
    from .. import load
    from ..meshing import triangulate

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "dropped" + suffix)
        with open(path, "wb") as fh:
            fh.write(body)
        try:
            pattern = load(path)
        except BarhingeError as exc:  # named by the file the user dropped, not the temporary copy
            raise PatternError(str(exc).replace(path, name)) from None
    pattern.source = name
    return pattern if pattern.is_triangulated else triangulate(pattern)


def _write_result(result, suffix: str) -> bytes:
    from .. import save

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "export" + suffix)
        save(result, path)
        with open(path, "rb") as fh:
            return fh.read()
