"""The explorer's regime map, legible at every solid-solid adhesion ``W`` it offers.

* each boundary line crosses a column of the map at most once and its points are the folds of
  :func:`elastocap.statics.fold_points` (to the page's accuracy), none missed: drawing the two
  folds of one piece as one line drew a vertical stroke per column, a solid black band at W > 0;
* in headless Chromium, per W: the pixels between the folds (the band of several equilibria) are
  not the lines' black, and the legend lies outside the data area (it covered its top-left corner).
"""

import io
import math

import numpy as np
import pytest
from browser import chromium_page, needs_browser

from elastocap.explorer.page import ADHESIONS, explorer_data, explorer_html
from elastocap.statics import fold_points

GAMMAS = (5.0, 1200.0)
RUNS = (("flat start, Γ = 10, H∞ = 5", 10.0, 5.0, None, None),)
#: the accuracy the page promises (relative)
TOL = 1e-3
#: a pixel darker than this in every channel is a line's (black), not a region's (light fills)
DARK = 90
#: most dark pixels allowed between the folds (the hatches are grey, the fold lines 1.8 px)
MAX_DARK_FRACTION = 0.15
#: pixel rows kept clear of each fold line when sampling between two folds
LINE_CLEARANCE = 3


@pytest.fixture(scope="module")
def data():
    data, _ = explorer_data(adhesions=ADHESIONS, gamma_range=GAMMAS, runs=RUNS, cells=40, bendings=())
    return data


def _lines(line):
    """The polylines of a boundary (``None`` separates them) as lists of ``(gamma, hinf)``."""
    out = [[]]
    for g, h in zip(line["gamma"], line["hinf"]):
        if g is None:
            out.append([])
        else:
            out[-1].append((g, h))
    return [x for x in out if x]


@pytest.mark.parametrize("k", range(len(ADHESIONS)))
def test_fold_lines_cross_each_column_once_and_are_the_folds(data, k):
    w = data["landscapes"][k]["adhesion"]
    lines = _lines(data["regimes"][k]["lines"]["fold"])
    for name in ("fold", "onset", "flood"):
        for line in _lines(data["regimes"][k]["lines"][name]):
            gammas = [g for g, _ in line]
            assert all(b > a for a, b in zip(gammas, gammas[1:])), (w, name)
    columns: dict = {}
    for line in lines:
        for g, h in line:
            columns.setdefault(g, []).append(h)
    rng = np.random.default_rng(20)
    for g in rng.choice(sorted(columns), 25, replace=False):
        exact = sorted(f.hinf for f in fold_points(float(g), adhesion=w))
        drawn = np.array(sorted(columns[g]))
        # each drawn point is a fold, and each fold is drawn (two folds closer than the page's
        # accuracy, a corner fold beside a smooth one, may be drawn as one point)
        near = np.abs(drawn[:, None] / np.array(exact)[None, :] - 1) < TOL
        assert near.any(axis=1).all() and near.any(axis=0).all(), (w, g, drawn, exact)


_GEOMETRY = """(function (points) {
  var doc = Bokeh.documents[0], m = doc.get_model_by_name('map'), view = null;
  Bokeh.index.roots.forEach(function (v) { if (v.model === m) view = v; });
  var r = view.el.getBoundingClientRect(), f = view.frame.bbox;
  var lv = view.renderer_views.get(doc.get_model_by_name('map_legend')), b = lv.bbox;
  return {frame: [f.x0, f.y0, f.x1, f.y1], legend: [b.x0, b.y0, b.x1, b.y1], origin: [r.left, r.top],
          pixels: points.map(function (p) { return [r.left + view.frame.x_scale.compute(p[0]),
                                                    r.top + view.frame.y_scale.compute(p[1])]; })};
})(%s)"""


def _between_folds(w: float, gammas):
    """Per column ``gamma``: the sorted fold heights there (at least two: a band between them)."""
    out = []
    for g in gammas:
        hs = sorted(f.hinf for f in fold_points(float(g), adhesion=w))
        if len(hs) >= 2:
            out.append((float(g), hs))
    return out


@needs_browser
def test_each_maps_band_is_not_black_and_its_legend_is_beside_the_data(data, tmp_path):
    from PIL import Image

    path = tmp_path / "explorer.html"
    path.write_text(explorer_html(data), encoding="utf-8")
    with chromium_page(width=1280, height=1500) as (b, errors):
        b.goto(path.as_uri())
        b.wait_for_function("document.body.getAttribute('data-explorer-ready')", timeout=60000)
        for k, w in enumerate(ADHESIONS):
            b.evaluate(
                f"(function(s){{s.value='{k}';s.dispatchEvent(new Event('change'));}})"
                "(document.getElementById('w-select'))"
            )
            b.wait_for_timeout(300)  # the map repaints on the next animation frames
            columns = _between_folds(w, np.geomspace(20.0, 1000.0, 60))
            points = [[g, h] for g, hs in columns for h in hs]
            geo = b.evaluate(_GEOMETRY % points)
            frame, legend = geo["frame"], geo["legend"]
            assert legend[0] >= frame[2] or legend[2] <= frame[0] or legend[1] >= frame[3] or legend[3] <= frame[1], (
                w,
                frame,
                legend,
            )
            image = np.asarray(Image.open(io.BytesIO(b.screenshot())).convert("RGB")).astype(int)
            band, at = [], 0
            for _g, hs in columns:
                xy = geo["pixels"][at : at + len(hs)]
                at += len(hs)
                x = int(round(xy[0][0]))
                ys = sorted(y for _, y in xy)
                for y0, y1 in zip(ys, ys[1:]):
                    rows = range(int(math.ceil(y0)) + LINE_CLEARANCE, int(math.floor(y1)) - LINE_CLEARANCE + 1)
                    band += [image[y, x] for y in rows]
            assert len(band) > 100, (w, len(band))  # the band is there, several pixels wide
            dark = np.mean([bool((p < DARK).all()) for p in band])
            assert dark < MAX_DARK_FRACTION, (w, dark)
        assert errors == []
