"""The HTML viewer in a real browser: Debian's chromium driven by Playwright's Python driver.

The pages are the ones the command line writes: ``barhinge fold flappingBird.svg
--percent 0.6 -o bird.html`` and ``barhinge view bird.fold``.  Each must load
with no console error and no network request, draw with WebGL (SwiftShader's,
on the CPU) a canvas that is not blank, change its picture when the slider
moves and its legend when the colour map changes; without WebGL
(``--disable-webgl``) the page says so and draws on its 2D canvas.  The browser is skipped (with the reason) only where
chromium or playwright is not installed; under CI (``CI=true``, as .ci/run
sets) that is a failure, since .ci/run installs chromium itself.

``BARHINGE_SCREENSHOT=1`` also saves the screenshot of the bird page under
docs/viewer.png (the picture in the README).
"""

import io
import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import barhinge as bh
from barhinge.cli import main
from barhinge.errors import PatternError
from barhinge.result.frames import Frames
from barhinge.io.html import page_data, write_html
from barhinge.examples import PATTERNS

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# WebGL on the CPU (SwiftShader through ANGLE), composited on it too: no --disable-gpu, under which
# chromium reads every WebGL frame back (and says so on the console, "GPU stall due to ReadPixels")
ARGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic",
        "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"]
#: a browser without WebGL: the page falls back to its 2D canvas
NO_WEBGL = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-webgl", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync"]
BIRD = PATTERNS / "origami-simulator" / "assets" / "Origami" / "flappingBird.svg"
ROOT = Path(__file__).resolve().parent.parent


def _unavailable(reason):
    if os.environ.get("CI") == "true":
        pytest.fail(f"{reason}; .ci/run installs chromium (apt-get) and playwright (pip) before the tests")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def playwright():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("playwright is not installed (pip install playwright)")
    if not os.path.exists(CHROMIUM):
        _unavailable("chromium is not installed (apt-get install chromium)")
    with sync_playwright() as p:
        yield p


@pytest.fixture(scope="module")
def browser(playwright):
    b = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
    yield b
    b.close()


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """The bird page from ``barhinge fold`` and from ``barhinge view bird.fold``."""
    d = tmp_path_factory.mktemp("viewer")
    html, fold = d / "bird.html", d / "bird.fold"
    common = [str(BIRD), "--percent", "0.6", "--no-progress"]
    assert main(["fold", *common, "-o", str(html)]) == 0
    assert main(["fold", *common, "-o", str(fold)]) == 0
    viewed = d / "viewed.html"
    assert main(["view", str(fold), "-o", str(viewed)]) == 0
    return {"fold": html, "view": viewed}


class Page:
    """A page opened offline: every request that is not file: or data: is recorded and aborted."""

    def __init__(self, browser, path):
        self.page = browser.new_page(viewport={"width": 900, "height": 650})
        self.errors, self.requests, self.blocked = [], [], []
        self.page.on("console", lambda m: m.type in ("error", "warning") and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.route("**/*", self._route)
        self.page.goto(Path(path).resolve().as_uri())
        self.page.wait_for_function("window.barhingeViewer && window.barhingeViewer.ready")

    def _route(self, route):
        url = route.request.url
        if url.startswith(("file:", "data:")):
            route.continue_()
        else:
            self.blocked.append(url)
            route.abort()

    def canvas(self) -> np.ndarray:
        """Screenshot of the canvas, RGB array (h, w, 3)."""
        from PIL import Image

        png = self.page.locator("#view").screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)

    def close(self):
        self.page.close()


@pytest.fixture(params=["fold", "view"])
def page(request, browser, pages):
    p = Page(browser, pages[request.param])
    yield p
    p.close()


def test_page_loads_offline_without_console_errors(page):
    assert page.errors == []
    assert page.page.evaluate("barhingeViewer.V.renderer.kind") == "webgl"
    assert page.page.locator("#renderer-note").inner_text() == ""
    assert page.blocked == []
    assert all(u.startswith(("file:", "data:")) for u in page.requests), page.requests
    text = page.page.locator("#certificate").inner_text()
    assert "converged" in text and "residual" in text and "stable" in text


def test_canvas_is_not_blank(page):
    img = page.canvas()
    background = np.array([0xF4, 0xF4, 0xF2])
    drawn = np.any(np.abs(img - background) > 8, axis=2)
    assert 0.03 < drawn.mean() < 0.9  # the sheet covers part of the canvas
    assert img.reshape(-1, 3).std(axis=0).max() > 10
    # crease colours are drawn: some clearly red (mountain) and clearly blue (valley) pixels
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    assert np.count_nonzero((r > 180) & (g < 80) & (b < 80)) > 20
    assert np.count_nonzero((b > 180) & (r < 80) & (g < 80)) > 20


def test_slider_changes_the_picture(page):
    last = page.canvas()
    label = page.page.locator("#frame-label").inner_text()
    assert label.startswith("fold percent 60.0 %")
    page.page.locator("#frame").focus()
    page.page.keyboard.press("Home")  # to the flat sheet
    assert page.page.locator("#frame-label").inner_text().startswith("fold percent 0.0 %")
    first = page.canvas()
    assert np.abs(first - last).max(axis=2).astype(bool).mean() > 0.02
    page.page.keyboard.press("ArrowRight")
    assert page.page.locator("#frame-label").inner_text().startswith("fold percent 6.0 %")
    assert np.abs(page.canvas() - first).max(axis=2).astype(bool).mean() > 0.001


def test_colour_switch_changes_the_legend(page):
    legend = page.page.locator("#legend")
    before, img = legend.inner_text(), page.canvas()
    assert "mountain" in before and "valley" in before
    options = page.page.locator("#colour option").evaluate_all("os => os.map(o => o.value)")
    assert options == ["none", "bar_strain", "fold_angle_error_deg"]
    page.page.select_option("#colour", "bar_strain")
    strain = legend.inner_text()
    assert "bar strain" in strain and "%" in strain and strain != before
    hi = float(re.findall(r"([\d.eE+-]+) %", strain)[-1])
    assert hi > 0
    # one strain measure, one unit: the certificate's max |bar strain| is the map's largest value on
    # the frame shown (one byte per vertex over the map's range), both in percent
    cert = page.page.locator("#certificate").inner_text()
    shown = float(re.search(r"max \|bar strain\|\s*([\d.eE+-]+) %", cert).group(1))
    top, span = page.page.evaluate("""() => { const V = barhingeViewer.V, m = V.maps.bar_strain;
        return [Math.max(...V.values.bar_strain) * m.scale, (m.hi - m.lo) * m.scale]; }""")
    assert abs(shown - top) <= span / 255 + 5e-3 * shown, (shown, top, span)
    after = page.canvas()
    assert np.abs(after - img).max(axis=2).astype(bool).mean() > 0.02  # the faces took the colour map
    page.page.select_option("#colour", "fold_angle_error_deg")
    assert "fold-angle error" in legend.inner_text() and "deg" in legend.inner_text()
    assert page.errors == []


def test_readme_screenshot(browser, pages):
    """The README's picture: the bird page, strain colours off, taken here."""
    p = Page(browser, pages["fold"])
    png = p.page.screenshot()
    p.close()
    assert len(png) > 10_000
    if os.environ.get("BARHINGE_SCREENSHOT") == "1":
        (ROOT / "docs" / "viewer.png").write_bytes(png)


def test_an_extra_map_such_as_a_contact_gap_joins_the_switch(browser, tmp_path):
    mesh = bh.triangulate(bh.patterns.miura(2, 2))
    x = mesh.vertices_3d
    frames = Frames("percent", [0.0, 0.5], np.stack([x, x + [0.0, 0.0, 0.1]]), [0.0, 0.5])
    gap = np.stack([np.zeros(len(x)), np.linspace(0.0, 2.0, len(x))])
    out = tmp_path / "gap.html"
    title = "gap </script><!-- <b>"  # text that would end or change the script element if not escaped
    write_html(mesh, frames, out, title, maps={"contact_gap": ("contact gap", "mm", gap)})
    p = Page(browser, out)
    assert p.page.locator("#title").inner_text().startswith(title)
    assert p.page.locator("#certificate").inner_text().startswith("frame not certified")
    p.page.select_option("#colour", "contact_gap")
    text = p.page.locator("#legend").inner_text()
    # per vertex, smooth over the faces; the legend spans the values of all frames
    hi = gap.max()
    assert "contact gap" in text and float(re.findall(r"([\d.eE+-]+) mm", text)[-1]) == pytest.approx(hi, rel=5e-3)
    assert p.errors == [] and p.blocked == []
    p.close()
    with pytest.raises(PatternError, match="shape"):
        page_data(mesh, frames, maps={"contact_gap": ("contact gap", "mm", gap[:1])})


def test_page_has_no_external_reference(pages):
    text = pages["fold"].read_text(encoding="utf-8")
    # no element outside the inline scripts names a source or a link (three.js itself says ".src=")
    markup = re.sub(r"<script\b[^>]*>.*?</script>", "", text, flags=re.S)
    assert not re.search(r"""\b(src|href)\s*=""", markup)
    assert "default-src 'none'" in text and "connect-src" not in text  # the CSP forbids every fetch
    assert 'REVISION="97"' in text  # three.js, from the installed pythreejs, is in the page
    data = json.loads(re.search(r'<script type="application/json" id="barhinge-data">(.*?)</script>',
                                text, re.S).group(1))
    assert len(data["positions"]) == 11 and data["labels"][-1] == "fold percent 60.0 %"


def test_view_refuses_options_that_do_not_apply(pages, tmp_path, capsys):
    fold = pages["fold"].with_name("bird.fold")
    with pytest.raises(SystemExit) as exc:
        main(["view", str(fold), "--percent", "0.5", "-o", str(tmp_path / "x.html")])
    assert exc.value.code == 2 and "--percent" in capsys.readouterr().err
    assert main(["view", str(fold), "-o", str(tmp_path / "x.png")]) == 2
    assert ".html" in capsys.readouterr().err


def test_view_writes_name_html_in_the_current_folder(pages, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["view", str(pages["fold"].with_name("bird.fold"))]) == 0
    assert (tmp_path / "bird.html").stat().st_size > 10_000


def test_view_folds_a_pattern(tmp_path, capsys):
    out = tmp_path / "bird.html"
    assert main(["view", str(BIRD), "--frames", "3", "-o", str(out)]) == 0
    data = re.search(r'id="barhinge-data">(.*?)</script>', out.read_text(encoding="utf-8"), re.S).group(1)
    assert json.loads(data)["labels"] == ["fold percent 0.0 %", "fold percent 30.0 %", "fold percent 60.0 %"]
    assert "written" in capsys.readouterr().out


def test_a_self_intersecting_fold_is_not_shown_green_and_its_crossings_are_counted(browser, tmp_path):
    base = PATTERNS / "origami-simulator" / "assets" / "Bases" / "birdBase.svg"
    result = bh.fold(bh.Scene(bh.triangulate(bh.load(base)), percent=1.0), contact="off")
    assert result.status == "self-intersecting"
    out = tmp_path / "crossing.html"
    bh.save(result, out)
    p = Page(browser, out)  # the page opens on the final frame, which carries the certificate
    box = p.page.locator("#certificate")
    text = box.inner_text()
    assert "self-intersecting" in text, text
    assert f"crossing pairs\t{result.certificate.self_intersections}" in text.replace(" \t", "\t"), text
    colour = p.page.locator("#certificate .status").evaluate("e => getComputedStyle(e).color")
    assert colour != "rgb(26, 127, 55)", colour  # the green of "converged"
    for sel in (".crossings", ".invalid"):  # the crossing pairs and the validity line in red
        assert p.page.locator(f"#certificate td{sel}").evaluate("e => getComputedStyle(e).color") == "rgb(204, 17, 17)"
    assert p.errors == [] and p.blocked == []
    p.close()


def test_without_webgl_the_page_says_so_and_draws_in_2d(playwright, pages):
    b = playwright.chromium.launch(executable_path=CHROMIUM, args=NO_WEBGL)
    p = Page(b, pages["fold"])
    assert p.page.evaluate("barhingeViewer.V.renderer.kind") == "2d"
    assert "WebGL is not available" in p.page.locator("#renderer-note").inner_text()
    img = p.canvas()
    drawn = np.any(np.abs(img - np.array([0xF4, 0xF4, 0xF2])) > 8, axis=2)
    assert 0.03 < drawn.mean() < 0.9
    r, g, bl = img[..., 0], img[..., 1], img[..., 2]
    assert np.count_nonzero((r > 180) & (g < 80) & (bl < 80)) > 20  # the mountain creases
    assert p.errors == [] and p.blocked == []
    p.close()
    b.close()


def test_frames_asked_for_and_frames_written_are_told_apart(browser, tmp_path):
    from barhinge.io.html import frames_note

    mesh = bh.triangulate(bh.patterns.miura(2, 2))
    x = mesh.vertices_3d
    frames = Frames("percent", [0.3, 0.6], np.stack([x, x + [0.0, 0.0, 0.1]]), [0.3, 0.6])
    assert frames_note(frames, 2) == "" and frames_note(frames, None) == ""
    note = frames_note(frames, 11)
    assert note.startswith("2 of the 11 frames asked for were written") and "30.0 %" in note
    out = tmp_path / "short.html"
    write_html(mesh, frames, out, "short", note=note)
    p = Page(browser, out)
    assert p.page.locator("#note").inner_text() == note
    assert p.errors == []
    p.close()


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_stacked_layers_show_the_top_one_at_the_contact_thickness(browser, tmp_path, side):
    """A sheet folded flat onto itself, its layers 1e-3 of its size apart, seen from above.

    The right half is turned over, under (side -1) or over (side +1) the left half.  From
    above, the top layer alone must show over the sheet's middle (depth buffer, no
    interleaving, no z-fighting): the left half's front (yellow paper) when it is on
    top, else the turned half's back (white paper).
    """
    mesh = bh.triangulate(bh.patterns.single_crease())
    x = mesh.vertices_3d.copy()
    right = x[:, 0] > 0.5 + 1e-9
    x[right, 0] = 1.0 - x[right, 0]  # mirrored over the crease x = 0.5
    x[right, 2] = side * 1e-3
    frames = Frames("percent", [1.0], x[None], [1.0])
    out = tmp_path / "stack.html"
    write_html(mesh, frames, out, "stack")
    p = Page(browser, out)
    assert p.page.evaluate("barhingeViewer.V.renderer.kind") == "webgl"
    p.page.evaluate("Object.assign(barhingeViewer.state, {yaw: 0, pitch: Math.PI / 2}); barhingeViewer.fit()")
    img = p.canvas()
    h, w = img.shape[:2]
    # the folded sheet (0.5 x 1, fitted) covers about 280 x 560 px about the centre: its middle
    middle = img[h // 2 - 100:h // 2 + 100, w // 2 - 50:w // 2 + 50]
    r, g, b = middle[..., 0], middle[..., 1], middle[..., 2]
    front = (r - b > 40) & (g - b > 25)  # the yellow front paper (236, 214, 160), shaded
    back = (np.abs(r - b) < 15) & (r > 150)  # the white back paper (250, 250, 247), shaded
    top, hidden = (front, back) if side < 0 else (back, front)
    assert top.mean() > 0.99 and hidden.mean() == 0.0, (top.mean(), hidden.mean())
    assert p.errors == []
    p.close()


def _screen(page, i):
    """Vertex i's place on the screen (CSS pixels), as the page projects it."""
    return page.evaluate("""(i) => {
        const v = barhingeViewer.V, c = document.getElementById("gl"), dpr = window.devicePixelRatio || 1;
        const w = barhingeViewer.viewOf(c.width, c.height), R = w.R;
        const d = [0, 1, 2].map(a => v.X[3 * i + a] - w.center[a]);
        return [(w.ox + w.s * (R[0] * d[0] + R[1] * d[1] + R[2] * d[2])) / dpr,
                (w.oy - w.s * (R[6] * d[0] + R[7] * d[1] + R[8] * d[2])) / dpr]; }""", i)


def test_the_wheel_zooms_about_the_cursor_and_fit_frames_the_frame_shown(browser, pages):
    p = Page(browser, pages["fold"])
    n = p.page.evaluate("barhingeViewer.V.n")
    w, h = p.page.evaluate("[innerWidth, innerHeight]")
    where = np.array([_screen(p.page, i) for i in range(n)])
    # fitted to the frame shown (the folded bird, not the flat sheet of frame 0): it spans most of
    # the view's smaller side (the fit: 0.96 of it over the bounding box's diagonal)
    assert np.ptp(where, axis=0).max() > 0.5 * min(w, h), np.ptp(where, axis=0)
    # a vertex away from the centre (a zoom about the centre would move it by (f - 1) of its offset)
    off = np.linalg.norm(where - [w / 2, h / 2], axis=1)
    i = int(np.argmin(np.abs(off - 120)))
    far = int(np.argmax(off))
    x, y = where[i]
    p.page.mouse.move(x, y)
    p.page.mouse.wheel(0, -300)  # zoom in
    zoom = p.page.evaluate("barhingeViewer.state.zoom")
    assert zoom > 1.3
    assert np.hypot(*(np.array(_screen(p.page, i)) - [x, y])) < 1.0  # the point under the cursor stays
    assert np.hypot(*(np.array(_screen(p.page, far)) - where[far])) > 0.2 * off[far]  # the rest grows
    p.page.keyboard.press("f")  # fit again
    assert p.page.evaluate("barhingeViewer.state.zoom") == 1
    np.testing.assert_allclose([_screen(p.page, k) for k in (i, far)], where[[i, far]], atol=1e-6)
    assert p.errors == [] and p.blocked == []
    p.close()


def test_long_texts_wrap_inside_their_panels(browser, tmp_path):
    """A long file name and a long certificate reason (unbroken words too) stay inside their panels."""
    from barhinge.io.html import page

    mesh = bh.triangulate(bh.patterns.miura(2, 2))
    x = mesh.vertices_3d
    frames = Frames("percent", [0.5], x[None], [0.5])
    data = page_data(mesh, frames, "a_long_pattern_file_name_without_any_break_" * 6 + ".svg", "sub " * 60)
    data["certificates"] = [{"status": "not converged", "residual": 1e-3, "tol": 1e-8, "reaction": 0.0,
                             "stability": "not computed", "max_bar_strain": 0.01, "self_intersections": 0,
                             "intersection_kinds": {},
                             "reason": "Newton stopped: " + "x" * 400 + " " + "a long reason " * 40}]
    out = tmp_path / "long.html"
    out.write_text(page(data), encoding="utf-8")
    p = Page(browser, out)
    w = p.page.evaluate("innerWidth")
    boxes = {}
    for sel in ("#title", "#certificate", "#certificate .reason"):
        el = p.page.locator(sel)
        assert el.evaluate("e => e.scrollWidth <= e.clientWidth"), sel  # no text runs out sideways
        boxes[sel] = el.bounding_box()
    title, cert, reason = boxes["#title"], boxes["#certificate"], boxes["#certificate .reason"]
    assert title["x"] + title["width"] < cert["x"]  # the title and the certificate do not overlap
    assert cert["x"] <= reason["x"] and reason["x"] + reason["width"] <= cert["x"] + cert["width"]
    assert cert["x"] + cert["width"] <= w
    assert p.errors == [] and p.blocked == []
    p.close()


def test_a_colour_map_is_smooth_over_each_face(browser, tmp_path):
    """Per-vertex colours interpolated over the faces: a ramp over 4 triangles shows many colours, not 4."""
    mesh = bh.triangulate(bh.patterns.single_crease())
    x = mesh.vertices_3d
    assert len(mesh.faces) <= 4
    frames = Frames("percent", [0.0], x[None], [0.0])
    ramp = ((x[:, 0] - x[:, 0].min()) / np.ptp(x[:, 0]))[None]
    out = tmp_path / "ramp.html"
    write_html(mesh, frames, out, "ramp", maps={"ramp": ("ramp", "1", ramp)})
    p = Page(browser, out)
    p.page.evaluate("Object.assign(barhingeViewer.state, {yaw: 0, pitch: Math.PI / 2}); barhingeViewer.fit()")
    p.page.select_option("#colour", "ramp")
    img = p.canvas()
    h, w = img.shape[:2]
    row = img[h // 2 + 40, w // 2 - 200:w // 2 + 200]  # across the sheet, off the crease lines
    colours = np.unique(row, axis=0)
    assert len(colours) > 60, len(colours)  # a flat colour per face would give at most 4
    # blue (low) on the left to red (high) on the right, as the ramp
    assert row[0, 2] > 200 and row[0, 0] < 60 and row[-1, 0] > 200 and row[-1, 2] < 60, (row[0], row[-1])
    assert p.errors == [] and p.blocked == []
    p.close()
