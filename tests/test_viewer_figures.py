"""Static pictures of folded shapes (studies.figures) and the viewer page's size."""

import base64
import io
import os

import numpy as np
import pytest
from matplotlib.image import imread

import barhinge as bh
from barhinge import Model, Scene, patterns
from barhinge.frames import Frames
from barhinge.io.html import write_html
from studies.figures import project, shape_grid, thumbnail_png_b64


@pytest.fixture(scope="module")
def miura():
    model = Model(Scene(bh.triangulate(patterns.miura(2, 2)), percent=0.6))
    return bh.fold(model, solver="newton")


def test_projection_closed_form():
    """azim 0, elev 0 looks along +y: screen (x, z), depth -y; elev pi/2 looks down (screen (x, y), depth z)."""
    p = np.array([[1.0, 2.0, 3.0], [-1.0, -2.0, -3.0]])
    xy, depth = project(p, azim=0.0, elev=0.0)
    assert np.allclose(xy, p[:, [0, 2]]) and np.allclose(depth, -p[:, 1])
    xy, depth = project(p, azim=0.0, elev=np.pi / 2)
    assert np.allclose(xy, p[:, [0, 1]]) and np.allclose(depth, p[:, 2])


def test_thumbnail_fills_its_tile_with_crease_colours(miura):
    img = imread(io.BytesIO(base64.b64decode(thumbnail_png_b64(miura.mesh, miura.positions, 200))), format="png")
    assert img.shape[:2] == (200, 200)
    alpha = img[..., 3] > 0.5
    rows, cols = np.flatnonzero(alpha.any(axis=1)), np.flatnonzero(alpha.any(axis=0))
    # the shape spans at least 85 % of the tile along its longer side (the old 3D thumbnails: ~50 %)
    assert max(np.ptp(rows), np.ptp(cols)) > 0.85 * 200
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    assert np.count_nonzero(alpha & (r > 0.7) & (g < 0.35) & (b < 0.35)) > 10  # mountains
    assert np.count_nonzero(alpha & (b > 0.7) & (r < 0.35) & (g < 0.35)) > 10  # valleys


def test_shape_grid_one_shape_per_tile_with_legible_titles(miura):
    items = [(f"miura {k}", miura.mesh, miura.positions) for k in range(5)]
    fig = shape_grid(items, cols=3, title_pt=9.0, dpi=120)
    shown = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in shown] == [t for t, _, _ in items]
    assert len(fig.axes) == 6  # 2 rows x 3, the last tile empty
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    for ax in shown:
        h = ax.title.get_window_extent(renderer).height
        assert h >= 12  # pixels at the committed 120 dpi
        assert len(ax.collections) >= 2  # faces and creases


def test_page_size_for_10k_triangles_and_50_frames(tmp_path):
    """The stated size: a 10,080-triangle Miura sheet, 50 frames, two colour maps."""
    mesh = bh.triangulate(patterns.miura(36, 35))
    assert len(mesh.faces) == 10_080
    x0 = mesh.vertices_3d
    t = np.linspace(0.0, 1.0, 50)
    wave = np.sin(3.0 * x0[:, 0] / np.ptp(x0[:, 0]))
    frames = Frames("percent", t, x0[None] + t[:, None, None] * np.column_stack(
        [np.zeros_like(wave), np.zeros_like(wave), wave])[None], t)
    out = tmp_path / "big.html"
    write_html(mesh, frames, out, "size")
    size = os.path.getsize(out)
    n, nt, m = mesh.n_vertices, len(mesh.faces), mesh.n_edges
    # base64 (4/3) of 16-bit positions (6 bytes per vertex) and two one-byte maps per triangle per
    # frame, plus the topology (32-bit triangles, edges and the faces of each edge)
    expected = (50 * (6 * n + 2 * nt) + 12 * nt + 16 * m) * 4 / 3
    assert expected < size < expected + 40_000  # plus the script, the page and the labels
    assert size < 4_500_000
