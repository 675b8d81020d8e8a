"""``barhinge serve``: the live server, its security, and its page in a real browser.

The server runs in a thread of this process on the loopback interface with a
small pattern (Origami Simulator's simpleVertex.svg); the browser is Debian's
chromium through Playwright with SwiftShader's WebGL, as tests/test_viewer.py
drives it.  Browser waits poll ``page.evaluate`` (Playwright's
``wait_for_function`` evaluates a string, which the page's CSP forbids).
"""

import asyncio
import json
import os
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import barhinge as bh
from barhinge.errors import OptionError
from barhinge.live.protocol import FIELDS, MAX_MESSAGE, MAX_UPLOAD, decode_frame, encode_frame, parse_command
from barhinge.live.server import LiveServer
from barhinge.examples import PATTERNS

from test_viewer import ARGS, CHROMIUM, playwright  # noqa: F401  (the fixture: playwright, or why it is missing)

ASSETS = PATTERNS / "origami-simulator" / "assets"
VERTEX = ASSETS / "SimpleFolds" / "simpleVertex.svg"
BIRD = ASSETS / "Origami" / "flappingBird.svg"
ROOT = Path(__file__).resolve().parent.parent


# ------------------------------------------------------------------ protocol (no server)
def test_a_frame_round_trips_as_float32():
    x = np.random.default_rng(0).normal(size=(7, 3))
    fields = {name: np.arange(7.0) * (i + 1) for i, name in enumerate(FIELDS)}
    seq, p, y, f = decode_frame(encode_frame(5, 0.25, x, fields))
    assert seq == 5 and p == 0.25
    np.testing.assert_array_equal(y, x.astype(np.float32))
    for name in FIELDS:
        np.testing.assert_array_equal(f[name], fields[name].astype(np.float32))
    with pytest.raises(OptionError, match="not a barhinge frame"):
        decode_frame(encode_frame(5, 0.25, x, fields)[:-4])


@pytest.mark.parametrize("text, match", [
    ("{", "not JSON"), ('{"type": "explode"}', "type must be one of"),
    ('{"type": "percent", "value": 1.5}', r"value must be a number in \[0, 1\]"),
    ('{"type": "percent", "value": NaN}', "value must be a number"),
    ('{"type": "grab", "node": 99, "target": [0, 0, 0]}', "node must be a number in"),
    ('{"type": "preset", "params": {"gravity": 1}}', "params must name only"),
    ("x" * (MAX_MESSAGE + 1), "at most"),
])
def test_a_bad_command_is_refused_by_name(text, match):
    with pytest.raises(OptionError, match=match):
        parse_command(text, n_vertices=10)
    assert parse_command('{"type": "percent", "value": 0.5}', 10) == {"type": "percent", "value": 0.5}


# ------------------------------------------------------------------ a server in a thread
class Running:
    def __init__(self, mesh):
        self.loop = asyncio.new_event_loop()
        self.server = LiveServer(mesh)
        started = threading.Event()

        def main():
            asyncio.set_event_loop(self.loop)
            self.loop.run_until_complete(self.server.start())
            started.set()
            self.loop.run_forever()

        self.thread = threading.Thread(target=main, daemon=True)
        self.thread.start()
        assert started.wait(60)

    def close(self):
        asyncio.run_coroutine_threadsafe(self.server.stop(), self.loop).result(30)
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(10)


@pytest.fixture(scope="module")
def server():
    s = Running(bh.triangulate(bh.load(VERTEX)))
    yield s.server
    s.close()


def _run(coro):
    """``asyncio.run`` in a thread of its own (Playwright's sync API holds this thread's event loop)."""
    out = {}

    def main():
        try:
            out["value"] = asyncio.run(coro)
        except BaseException as exc:  # re-raised in the test's thread
            out["error"] = exc

    t = threading.Thread(target=main)
    t.start()
    t.join(120)
    if "error" in out:
        raise out["error"]
    return out["value"]


def _out_of_plane(x):
    """The smallest singular value of the centred positions over sqrt(n): 0 for a plane."""
    return np.linalg.svd(x - x.mean(axis=0), compute_uv=False)[-1] / np.sqrt(len(x))


def _get(url, headers=None):
    try:
        with urllib.request.urlopen(urllib.request.Request(url, headers=headers or {}), timeout=30) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read()


def test_it_listens_on_loopback_and_refuses_requests_without_the_token(server):
    assert server.url.startswith("http://127.0.0.1:") and server.token in server.url
    base = server.origin
    assert _get(base + "/")[0] == 403
    assert _get(base + "/?token=wrong")[0] == 403
    assert _get(base + "/export?format=fold")[0] == 403
    status, body = _get(server.url)
    assert status == 200 and b"barhinge-data" in body
    # another site in the same browser: refused, token or not
    assert _get(server.url, {"Origin": "http://evil.example"})[0] == 403


def test_a_file_past_the_upload_bound_is_refused(server):
    body = b"<svg>" + b" " * (MAX_UPLOAD + 1)
    req = urllib.request.Request(f"{server.origin}/load?token={server.token}&name=big.svg", data=body,
                                 method="POST")
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            status = r.status
    except urllib.error.HTTPError as exc:
        status = exc.code
    except (ConnectionError, urllib.error.URLError):  # the server may cut the upload short
        status = 413
    assert status == 413
    assert _get(server.url)[0] == 200  # and it goes on


def test_one_bad_message_never_stops_the_socket(server):
    import aiohttp

    async def talk():
        async with aiohttp.ClientSession() as http:
            ws_url = f"ws://127.0.0.1:{server.port}/ws?token={server.token}"
            async with http.ws_connect(ws_url, origin=server.origin) as ws:
                first = json.loads((await ws.receive(timeout=30)).data)
                assert first["type"] == "pattern" and first["data"]["n_vertices"] == server.mesh.n_vertices
                await ws.send_str("{not json")
                await ws.send_bytes(b"\x00\x01")
                errors = []
                frames = 0
                await ws.send_str(json.dumps({"type": "percent", "value": 0.5}))
                t0 = time.time()
                while time.time() - t0 < 30 and (len(errors) < 2 or frames < 2):
                    msg = await ws.receive(timeout=30)
                    if msg.type == aiohttp.WSMsgType.TEXT and json.loads(msg.data)["type"] == "error":
                        errors.append(json.loads(msg.data)["message"])
                    elif msg.type == aiohttp.WSMsgType.BINARY:
                        seq, p, x, _ = decode_frame(msg.data)
                        frames += p == pytest.approx(0.5)
                        await ws.send_str(json.dumps({"type": "drawn", "seq": seq}))
                return errors, frames

    errors, frames = _run(talk())
    assert any("not JSON" in e for e in errors) and any("JSON text" in e for e in errors), errors
    assert frames >= 2  # it went on folding after the bad messages

    async def no_token():
        async with aiohttp.ClientSession() as http:
            with pytest.raises(aiohttp.WSServerHandshakeError) as exc:
                await http.ws_connect(f"ws://127.0.0.1:{server.port}/ws", origin=server.origin)
            return exc.value.status

    assert _run(no_token()) == 403

    async def other_origin():  # a page of another site, token or not: its socket is refused
        async with aiohttp.ClientSession() as http:
            with pytest.raises(aiohttp.WSServerHandshakeError) as exc:
                await http.ws_connect(f"ws://127.0.0.1:{server.port}/ws?token={server.token}",
                                      origin="http://evil.example")
            return exc.value.status

    assert _run(other_origin()) == 403

    async def too_long():  # a message past the bound closes its socket; the next socket is served
        async with aiohttp.ClientSession() as http:
            ws_url = f"ws://127.0.0.1:{server.port}/ws?token={server.token}"
            async with http.ws_connect(ws_url, origin=server.origin) as ws:
                await ws.receive(timeout=30)
                await ws.send_str("x" * (MAX_MESSAGE + 1))
                while (msg := await ws.receive(timeout=30)).type not in (aiohttp.WSMsgType.CLOSE,
                                                                         aiohttp.WSMsgType.CLOSED):
                    pass
                code = ws.close_code
            async with http.ws_connect(ws_url, origin=server.origin) as ws:
                return code, json.loads((await ws.receive(timeout=30)).data)["type"]

    assert _run(too_long()) == (1009, "pattern")  # 1009: message too big


async def _frames_until(ws, stop, timeout=30.0, ack=True):
    """Read the socket until ``stop(frames, certificates)``: the frames ``(seq, percent, x)`` and certificates.

    Each frame is acknowledged as drawn (``ack``), as the page does.
    """
    import aiohttp

    frames, certificates, t0 = [], [], time.time()
    while not stop(frames, certificates):
        assert time.time() - t0 < timeout, (len(frames), len(certificates))
        msg = await ws.receive(timeout=timeout)
        if msg.type == aiohttp.WSMsgType.BINARY:
            seq, p, x, _ = decode_frame(msg.data)
            frames.append((seq, p, x.astype(float)))
            if ack:
                await ws.send_str(json.dumps({"type": "drawn", "seq": seq}))
        elif msg.type == aiohttp.WSMsgType.TEXT and json.loads(msg.data)["type"] == "certificate":
            certificates.append(json.loads(msg.data)["certificate"])
    return frames, certificates


def test_a_slow_page_gets_the_newest_state_and_the_ones_between_are_dropped(server):
    import aiohttp

    async def slow():
        async with aiohttp.ClientSession() as http:
            ws_url = f"ws://127.0.0.1:{server.port}/ws?token={server.token}"
            async with http.ws_connect(ws_url, origin=server.origin) as ws:
                assert json.loads((await ws.receive(timeout=30)).data)["type"] == "pattern"
                target = 0.9 if server.session.percent < 0.5 else 0.1  # the sheet moves for a while
                await ws.send_str(json.dumps({"type": "percent", "value": target}))
                # a page that does not draw: one frame sent, then nothing until it says "drawn"
                first, _ = await _frames_until(ws, lambda f, c: len(f) == 1, ack=False)
                late = []
                try:
                    late, _ = await _frames_until(ws, lambda f, c: len(f) == 1, timeout=0.8, ack=False)
                except (AssertionError, asyncio.TimeoutError):
                    pass
                states = server.session.seq  # the states the solver made meanwhile
                await ws.send_str(json.dumps({"type": "drawn", "seq": first[0][0]}))
                (seq, p, _), = (await _frames_until(ws, lambda f, c: len(f) == 1, ack=False))[0]
                return first[0][0], late, states, seq, p, target

    first, late, states, seq, p, target = _run(slow())
    assert late == []  # nothing queued behind the frame not yet drawn
    # the solver went on (states first + 1 .. states); the page then gets the newest, the ones between
    # were dropped, not queued
    assert states - first >= 2 and seq >= states and p == pytest.approx(target)


def test_a_slider_move_retargets_the_running_solve_without_restarting_it(tmp_path):
    from barhinge.live.session import Session

    frames, events = [], []

    def publish(kind, payload):
        events.append(kind)
        if kind == "frame":
            frames.append(decode_frame(payload))

    def until(ok, timeout=60.0):
        t0 = time.time()
        while not ok():
            assert time.time() - t0 < timeout, events[-5:]
            time.sleep(0.01)

    # a sheet of 625 nodes: it takes some frames to fold (a small one folds within a frame or two)
    s = Session(bh.triangulate(bh.patterns.miura(12, 12)), publish)
    s.start()
    try:
        s.command({"type": "percent", "value": 0.9})
        until(lambda: sum(p == pytest.approx(0.9) for _, p, _, _ in frames) >= 2)
        state, steps = s.state, s.state.step
        s.command({"type": "percent", "value": 0.3})  # the slider moves again while the sheet folds
        until(lambda: "certificate" in events)
        first = next(k for k, f in enumerate(frames) if f[1] == pytest.approx(0.3))
        assert "certificate" not in events[:events.index("frame") + first]  # never settled at 90 %
        last = frames[first - 1][2].astype(float)
        assert _out_of_plane(last) > 1e-3 * np.ptp(last, axis=0).max()  # it was folding toward 90 %
        # retargeted, not restarted: the same explicit state (velocities included) went on stepping
        # (a chunk of ~12 ms is thousands of steps on this sheet, so positions alone cannot tell)
        assert s.state is state and s.state.step > steps
        assert frames[-1][1] == pytest.approx(0.3) and s.certificate.status == "converged"
        # the export: the state shown, with the settled states as the FOLD file's frames
        bh.save(s.export().result(60), tmp_path / "live.fold")
        fold = json.loads((tmp_path / "live.fold").read_text(encoding="utf-8"))
        assert len(fold["vertices_coords"]) == s.mesh.n_vertices
        assert 1 + len(fold.get("file_frames", [])) >= len(s.frames) == 1, sorted(fold)
    finally:
        s.stop()


# ------------------------------------------------------------------ the page in a browser
@pytest.fixture(scope="module")
def browser(playwright):
    """Chromium with WebGL (test_viewer's launch arguments), from test_viewer's `playwright` fixture."""
    b = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
    yield b
    b.close()


def wait(page, expr, timeout=30.0):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if page.evaluate(expr):
            return time.time() - t0
        time.sleep(0.03)
    raise AssertionError(f"not within {timeout} s: {expr}")


class LivePage:
    """The served page; every request that leaves this server's origin is recorded and aborted."""

    def __init__(self, browser, server):
        self.page = browser.new_page(viewport={"width": 900, "height": 650})
        self.errors, self.outside = [], []
        self.page.on("console", lambda m: m.type in ("error", "warning") and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("websocket", lambda ws: ws.url.startswith(f"ws://127.0.0.1:{server.port}/")
                     or self.outside.append(ws.url))
        self.page.route("**/*", self._route(server.origin))
        self.page.goto(server.url)
        wait(self.page, "window.barhingeLive && barhingeLive.frames > 0", 60)

    def _route(self, origin):
        def route(r):
            if r.request.url.startswith(origin + "/"):
                r.continue_()
            else:
                self.outside.append(r.request.url)
                r.abort()
        return route

    def positions(self):
        return np.array(self.page.evaluate("Array.from(barhingeViewer.V.X)")).reshape(-1, 3)

    def canvas(self):
        import io

        from PIL import Image

        png = self.page.locator("#view").screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)

    def drop(self, name, text):
        """Drop a file on the page as a user would (a drop event carrying it)."""
        self.page.evaluate("""([name, text]) => {
            const dt = new DataTransfer();
            dt.items.add(new File([text], name));
            document.dispatchEvent(new DragEvent("drop", {dataTransfer: dt, bubbles: true, cancelable: true}));
        }""", [name, text])


@pytest.fixture
def live(browser, server):
    p = LivePage(browser, server)
    yield p
    p.page.close()


def test_the_slider_folds_the_sheet_live_within_a_second(live):
    # the page asks for 0 % when it opens (another test may have left the shared sheet folded)
    wait(live.page, "barhingeViewer.V.certificate !== null && barhingeViewer.V.label.startsWith('fold percent 0.0')",
         60)
    flat, img0 = live.positions(), live.canvas()
    size = np.ptp(flat, axis=0).max()
    assert _out_of_plane(flat) < 1e-6 * size  # flat (a free sheet may lie tilted)
    frames = live.page.evaluate("barhingeLive.frames")
    live.page.locator("#frame").fill("80")  # an input event, as a drag of the slider fires
    t0 = time.time()
    wait(live.page, f"barhingeLive.frames > {frames}", 5.0)
    while _out_of_plane(live.positions()) < 1e-3 * size and time.time() - t0 < 5.0:
        time.sleep(0.02)
    took = time.time() - t0
    assert took < 1.0, f"the sheet moved {took:.2f} s after the slider"
    wait(live.page, "barhingeViewer.V.certificate !== null", 60)
    assert _out_of_plane(live.positions()) > 0.05 * size  # it folded out of the plane
    cert = live.page.locator("#certificate").inner_text()
    assert "converged" in cert and "valid: no layers cross" in cert and "%" in cert, cert
    img = live.canvas()
    background = np.array([0xF4, 0xF4, 0xF2])
    drawn = np.any(np.abs(img - background) > 8, axis=2)
    assert 0.02 < drawn.mean() < 0.9
    assert np.abs(img - img0).max(axis=2).astype(bool).mean() > 0.02  # the picture changed
    assert live.errors == [] and live.outside == []


def test_a_dropped_file_refolds_and_a_bad_file_shows_the_error(live, server):
    n_before = live.page.evaluate("barhingeViewer.V.n")
    live.drop("bad.fold", "{ this is not a FOLD file")
    wait(live.page, "barhingeLive.errors.length > 0", 30)
    err = live.page.locator("#live-error").inner_text()
    assert "bad.fold" in err and "JSON" in err and "Traceback" not in err, err
    assert live.page.evaluate("barhingeViewer.V.n") == n_before  # the pattern before is kept
    live.drop("flappingBird.svg", BIRD.read_text(encoding="utf-8"))
    wait(live.page, "barhingeLive.pattern > 1", 60)
    bird = bh.triangulate(bh.load(BIRD))
    assert live.page.evaluate("barhingeViewer.V.n") == bird.n_vertices
    assert "flappingBird.svg" in live.page.locator("#title").inner_text()
    frames = live.page.evaluate("barhingeLive.frames")
    live.page.locator("#frame").fill("50")
    wait(live.page, f"barhingeLive.frames > {frames + 2}", 30)
    assert np.ptp(live.positions()[:, 2]) > 0  # the dropped pattern folds
    assert live.errors == [] and live.outside == []
    # the server kept running and serves the new pattern
    status, body = _get(server.url)
    assert status == 200 and b"flappingBird.svg" in body


@pytest.mark.parametrize("no_open", [True, False])
def test_cli_prints_the_url_first_and_starts_no_browser(tmp_path, no_open):
    marker = tmp_path / "opened"
    # the "browser" that webbrowser starts (BROWSER): it writes the URL it was given to `marker`
    browser = f"{sys.executable} -c \"import sys; open(sys.argv[1], 'w').write(sys.argv[2])\" {marker} %s"
    env = dict(os.environ, PYTHONPATH=str(ROOT), BROWSER=browser)
    proc = subprocess.Popen([sys.executable, "-m", "barhinge", "serve", str(VERTEX)] + ["--no-open"] * no_open,
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline().strip()
        assert line.startswith("http://127.0.0.1:") and "/?token=" in line, line
        assert _get(line)[0] == 200
        assert _get(line.split("?")[0])[0] == 403
        t0 = time.time()
        while not no_open and not marker.exists() and time.time() - t0 < 20:
            time.sleep(0.05)
        time.sleep(0.5)
        # with --no-open no browser was started; without, the page's URL (token included) was opened
        assert (not marker.exists()) if no_open else marker.read_text() == line
    finally:
        proc.terminate()
        proc.wait(30)


def test_a_grabbed_node_follows_the_pull_and_export_writes_the_state_shown(server):
    import aiohttp

    async def grab():
        async with aiohttp.ClientSession() as http:
            ws_url = f"ws://127.0.0.1:{server.port}/ws?token={server.token}"
            async with http.ws_connect(ws_url, origin=server.origin) as ws:
                x = None

                async def next_frame():
                    while True:
                        msg = await ws.receive(timeout=30)
                        if msg.type == aiohttp.WSMsgType.BINARY:
                            seq, _, y, _ = decode_frame(msg.data)
                            await ws.send_str(json.dumps({"type": "drawn", "seq": seq}))
                            return y.astype(float)

                x = await next_frame()
                node = int(np.argmax(np.linalg.norm(x - x.mean(axis=0), axis=1)))  # a corner
                size = np.ptp(x, axis=0).max()
                target = x[node] + [0.0, 0.0, 0.3 * size]  # lift the corner out of the sheet
                await ws.send_str(json.dumps({"type": "grab", "node": node, "target": target.tolist()}))
                t0, y = time.time(), x
                while time.time() - t0 < 20 and np.linalg.norm(y[node] - target) > 0.5 * 0.3 * size:
                    y = await next_frame()
                await ws.send_str(json.dumps({"type": "release"}))
                return np.linalg.norm(x[node] - target), np.linalg.norm(y[node] - target), size

    before, after, size = _run(grab())
    assert after < 0.5 * before, (before, after, size)  # pulled at least halfway to the cursor
    status, body = _get(f"{server.origin}/export?format=obj&token={server.token}")
    lines = body.decode().splitlines()
    assert status == 200 and sum(ln.startswith("v ") for ln in lines) == server.mesh.n_vertices
    status, body = _get(f"{server.origin}/export?format=fold&token={server.token}")
    fold = json.loads(body)
    assert status == 200 and len(fold["vertices_coords"]) == server.mesh.n_vertices
    status, body = _get(f"{server.origin}/export?format=stl&token={server.token}")
    assert status == 200 and len(body) > 84  # an STL header and triangles
    status, body = _get(f"{server.origin}/export?format=html&token={server.token}")
    assert status == 200 and b"barhinge-data" in body and b"connect-src" not in body  # the offline page
    assert _get(f"{server.origin}/export?format=exe&token={server.token}")[0] == 400


def test_a_refused_preset_keeps_the_session_folding():
    from barhinge.live.session import Session

    events = []
    s = Session(bh.triangulate(bh.load(VERTEX)), lambda kind, payload: events.append((kind, payload)))
    s.start()
    try:
        s.command({"type": "preset", "params": {"axial": 0.0}})  # OrigamiSimulator refuses axial 0
        s.command({"type": "contact", "on": True, "thickness": 0.0})  # a contact distance of 0: refused
        s.command({"type": "percent", "value": 0.4})
        t0 = time.time()
        while time.time() - t0 < 30 and not any(k == "certificate" and e > 2 for e, (k, _) in enumerate(events)):
            time.sleep(0.05)
        errors = [p for k, p in events if k == "error"]
        assert len(errors) == 2 and "axial" in errors[0], errors
        assert s.params == {} and s.contact is None  # the refused values were not kept
        assert s.certificate is not None and s.certificate.status == "converged"
        assert s.percent == 0.4
    finally:
        s.stop()


def test_contact_and_preset_controls_rebuild_the_model_and_it_settles():
    from barhinge.live.session import Session

    mesh = bh.triangulate(bh.load(VERTEX))
    size = np.ptp(mesh.vertices_3d, axis=0).max()
    events = []
    s = Session(mesh, lambda kind, payload: events.append(kind))
    s.start()
    try:
        s.command({"type": "contact", "on": True, "thickness": 1e-3 * size})
        s.command({"type": "preset", "params": {"damping": 0.6, "crease": 1.0}})
        s.command({"type": "percent", "value": 0.5})
        t0 = time.time()
        while time.time() - t0 < 60 and not (s.percent == 0.5 and s.settled and events[-1:] == ["certificate"]):
            time.sleep(0.05)
        assert "error" not in events
        assert s.model.contact is not None and s.model.scene.thickness == pytest.approx(1e-3 * size)
        assert s.model.scene.stiffness.damping == 0.6 and s.model.scene.stiffness.crease == 1.0
        assert s.certificate.status == "converged" and s.certificate.self_intersections == 0
    finally:
        s.stop()


def test_a_node_pulled_with_the_mouse_follows_it_and_png_export_downloads(live):
    wait(live.page, "barhingeViewer.V.certificate !== null", 60)
    x0 = live.positions()
    # the node nearest the middle of the view (panels cover its edges), and its place on the
    # screen in CSS pixels, as the page projects it
    node, sx, sy = live.page.evaluate("""() => {
        const v = barhingeViewer.V, c = document.getElementById("gl"), dpr = window.devicePixelRatio || 1;
        const w = barhingeViewer.viewOf(c.width, c.height), R = w.R;
        let best = [-1, 0, 0, Infinity];
        for (let i = 0; i < v.n; i++) {
            const d = [0, 1, 2].map(a => v.X[3 * i + a] - w.center[a]);
            const x = (w.ox + w.s * (R[0] * d[0] + R[1] * d[1] + R[2] * d[2])) / dpr;
            const y = (w.oy - w.s * (R[6] * d[0] + R[7] * d[1] + R[8] * d[2])) / dpr;
            const r = Math.hypot(x - c.clientWidth / 2, y - c.clientHeight / 2);
            if (r < best[3]) best = [i, x, y, r];
        }
        return best.slice(0, 3); }""")
    box = live.page.locator("#view").bounding_box()
    mouse = live.page.mouse
    mouse.move(box["x"] + sx, box["y"] + sy)
    mouse.down()
    for k in range(1, 11):
        mouse.move(box["x"] + sx, box["y"] + sy - 8 * k)  # up the screen by 80 px
        time.sleep(0.05)
    time.sleep(1.0)
    moved = np.linalg.norm(live.positions()[node] - x0[node])
    mouse.up()  # let go: the node is free again, the sheet settles and is certified
    wait(live.page, "barhingeViewer.V.certificate !== null", 60)
    scale = live.page.evaluate("barhingeViewer.viewOf(document.getElementById('gl').width, "
                               "document.getElementById('gl').height).s")  # device pixels per pattern unit
    dpr = live.page.evaluate("window.devicePixelRatio || 1")
    assert moved > 0.5 * 80 * dpr / scale, (moved, 80 * dpr / scale)  # it followed the cursor
    with live.page.expect_download() as download:
        live.page.locator("#png").click()
    png = Path(download.value.path()).read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000
    assert live.errors == [] and live.outside == []


def test_another_host_is_bound_only_when_asked_and_with_a_warning():
    env = dict(os.environ, PYTHONPATH=str(ROOT), BROWSER="false")
    # 192.0.2.1 (TEST-NET-1) is no address of this machine: the warning, then the bind's clear error
    out = subprocess.run([sys.executable, "-m", "barhinge", "serve", str(VERTEX), "--no-open", "--host", "192.0.2.1"],
                         cwd=ROOT, capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 2 and out.stdout == "", out
    assert "warning: listening on 192.0.2.1: other machines can reach this server" in out.stderr, out.stderr
    assert "error: cannot listen on 192.0.2.1" in out.stderr and "Traceback" not in out.stderr, out.stderr


def test_the_page_sets_the_preset_parameters_damping_and_contact(live, server):
    def change(sel, value):  # as a user types a value and leaves the field
        live.page.locator(sel).fill(str(value))
        live.page.locator(sel).dispatch_event("change")

    def until(ok, timeout=30.0):
        t0 = time.time()
        while not ok():
            assert time.time() - t0 < timeout
            time.sleep(0.05)

    live.page.locator("#p-damping").fill("0.6")
    live.page.locator("#p-crease").fill("1.5")  # leaving the damping field: its change event
    live.page.locator("#p-face").fill("0.3")
    # leaving the crease field (its change sends the preset, and the status reads "folding") by a
    # click on the checkbox: the click lands, the controls did not move under it
    live.page.locator("#p-contact").check()
    stiffness = lambda: server.session.model.scene.stiffness  # noqa: E731
    until(lambda: stiffness().damping == 0.6 and stiffness().crease == 1.5 and stiffness().face == 0.3)
    thickness = float(live.page.locator("#p-thickness").input_value())
    assert thickness > 0
    until(lambda: server.session.model.contact is not None
          and server.session.model.scene.thickness == pytest.approx(thickness))
    assert stiffness().damping == 0.6  # contact on keeps the preset's parameters
    wait(live.page, "barhingeViewer.V.certificate !== null", 60)  # it settles with contact on
    # a value the preset refuses: the project's error in the page; the settings before are kept
    change("#p-axial", 0)
    wait(live.page, "barhingeLive.errors.length > 0")
    assert "axial" in live.page.locator("#live-error").inner_text()
    assert stiffness().damping == 0.6 and stiffness().axial == 20.0
    change("#p-axial", 20)
    live.page.locator("#p-contact").uncheck()
    until(lambda: server.session.model.contact is None)
    assert live.errors == [] and live.outside == []


def test_bound_to_every_interface_the_page_works_from_any_address_and_other_origins_are_refused():
    from aiohttp import web
    from aiohttp.test_utils import make_mocked_request

    mesh = bh.triangulate(bh.load(VERTEX))

    async def ok(request):
        return web.Response(text="ok")

    def status(server, origin, host):  # the guard's answer to a socket opened by a page at `host`
        req = make_mocked_request("GET", f"/ws?token={server.token}", headers={"Host": host, "Origin": origin})

        async def guard():
            return (await server._guard(req, ok)).status

        return _run(guard())

    every = LiveServer(mesh, host="0.0.0.0", port=8765)  # not started: the guard alone
    assert status(every, "http://192.168.1.5:8765", "192.168.1.5:8765") == 200  # the page opened by a LAN address
    assert status(every, "http://127.0.0.1:8765", "127.0.0.1:8765") == 200
    assert status(every, "http://evil.example", "192.168.1.5:8765") == 403
    loopback = LiveServer(mesh, port=8765)
    assert status(loopback, "http://127.0.0.1:8765", "127.0.0.1:8765") == 200
    assert status(loopback, "http://192.168.1.5:8765", "192.168.1.5:8765") == 403  # loopback: its own origin only
