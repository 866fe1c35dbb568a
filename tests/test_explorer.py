"""The explorer: tabulated landscape and lookup against equilibria(), the page, the CLI, a browser.

The page fixture tabulates 5 <= Gamma <= 1200: contact onset without folds, the cusp where the
folds are born, the fold that runs into contact onset (a corner of H_inf), the contacting fold --
every change of structure above Gamma = 8/pi^2 -- and the paper's experiments.  The full range is
checked by the slow test.  Lookups use the payload's float32 numbers, exactly what the page has.
With adhesion (W = 0.1) the tables of 0.3 <= Gamma <= 1000 hold every structure of the adhesive
curve (the island, the cusp, both corner kinds, five equilibria); every W of the page over the
full range is checked by the slow test.  The rows of W = 0, built from the statics' structure,
are checked against the same curve rediscovered from ``equilibria`` alone (``discovered_rows.py``).
"""

import inspect
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from browser import chromium_page, drag, needs_browser
from discovered_rows import discover_row

from elastocap.explorer import data as payload
from elastocap.explorer.interpolation import barycentric, barycentric_weights
from elastocap.explorer.landscape import build_landscape
from elastocap.explorer.lookup import equilibria_at, position, profile
from elastocap.explorer.page import explorer_data, explorer_html
from elastocap.explorer.rows import chebyshev_nodes, sample_row
from elastocap.statics import equilibria, fold_points
from elastocap.statics.regime import cusp

GAMMAS = (5.0, 1200.0)
#: the accuracy the page promises (relative); C is relative where C >= C_FLOOR R_M (below, C
#: ~ sqrt(H_inf - H_onset) near contact onset and is checked absolutely against R_M)
TOL = 1e-3
C_FLOOR = 0.1
C_ABS = 2e-4


def _rounded(land):
    return payload.landscape_from_payload(payload.landscape_payload(land))


RUNS = (("flat start, Γ = 10, H∞ = 5", 10.0, 5.0, None, None),)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    data, report = explorer_data(
        adhesions=(0.0, 0.1), gamma_range=GAMMAS, runs=RUNS, cells=40, bendings=()
    )  # the sheet's tables: test_explorer_bending.py
    path = tmp_path_factory.mktemp("explorer") / "explorer.html"
    path.write_text(explorer_html(data), encoding="utf-8")
    return str(path), data, report


@pytest.fixture(scope="module")
def land(page):
    return payload.landscape_from_payload(page[1]["landscapes"][0])


def _check(land, points, solve=equilibria):
    worst = 0.0
    for g, h in points:
        ref, got = solve(g, h), equilibria_at(land, g, h)
        assert len(ref) == len(got), (g, h, ref, got)
        for e, q in zip(ref, got):
            assert (e.contact, e.stable) == (q["contact"], q["stable"]), (g, h)
            for name in ("force", "r_m", "h_m"):
                err = abs(q[name] / getattr(e, name) - 1.0)
                assert err < TOL, (g, h, name, getattr(e, name), q[name])
                worst = max(worst, err)
            if e.c >= C_FLOOR * e.r_m:
                assert abs(q["c"] / e.c - 1.0) < TOL, (g, h, e.c, q["c"])
            else:
                assert abs(q["c"] - e.c) < C_ABS * e.r_m, (g, h, e.c, q["c"])
    return worst


def _points(rng, gamma_range, n):
    lg = rng.uniform(*np.log(gamma_range), n)
    return list(zip(np.exp(lg), np.exp(rng.uniform(np.log(0.3), np.log(300.0), n))))


def _near_folds(rng, gamma_range, n, eps):
    lo = max(gamma_range[0], 8.1)
    pts = []
    for g in np.exp(rng.uniform(np.log(lo), np.log(gamma_range[1]), n)):
        for f in fold_points(g):
            pts += [(g, f.hinf * (1 + eps)), (g, f.hinf * (1 - eps))]
    return pts


def _in_band(rng, gamma_range, n):
    pts = []
    for g in np.exp(rng.uniform(np.log(max(gamma_range[0], 8.1)), np.log(gamma_range[1]), n)):
        lo, hi = (f.hinf for f in fold_points(g))
        pts.append((g, lo + (hi - lo) * rng.uniform(0.001, 0.999)))
    return pts


def test_structure_changes_are_located(land):
    starts = [math.exp(s.log_gamma[0]) for s in land.segments[1:]]
    assert len(land.segments) == 4  # contact onset only, folds on NC, corner, contacting fold
    # the cusp (regime.cusp) is where the folds are born: the segment starts just above it (the
    # change of structure is bisected to 1e-9 in Gamma) and its square-root origin is there too
    c = cusp()["gamma"]
    assert 0 < starts[0] / c - 1 < 1e-8
    assert abs(math.exp(land.segments[1].origin) / c - 1) < 1e-8
    # the upper fold reaches contact onset, then leaves it onto the contacting branch
    assert fold_points(starts[1] * 0.999)[1].branch == "non-contact"
    assert fold_points(starts[2] * 1.001)[1].c > 0.0
    # fold heights are exact at the tabulated rows
    seg = land.segments[-1]
    g = math.exp(seg.log_gamma[3])
    ends = seg.heights[3][:, [0, -1]]
    for f in fold_points(g):
        assert np.min(np.abs(np.exp(ends) / f.hinf - 1)) < 1e-6


def test_lookup_matches_equilibria_at_random_points(land):
    rng = np.random.default_rng(12)
    worst = _check(land, _points(rng, GAMMAS, 400))
    assert worst < TOL


def test_lookup_matches_in_the_three_solution_band_and_next_to_folds(land):
    rng = np.random.default_rng(13)
    _check(land, _in_band(rng, GAMMAS, 150))
    for eps in (1e-2, 1e-3, 1e-4):
        _check(land, _near_folds(rng, GAMMAS, 60, eps))


def test_count_changes_exactly_at_the_tabulated_fold(land):
    g = 30.0
    f = fold_points(g)
    assert len(equilibria_at(land, g, f[0].hinf * (1 + 1e-6))) == 3
    assert len(equilibria_at(land, g, f[0].hinf * (1 - 1e-6))) == 1
    assert len(equilibria_at(land, g, f[1].hinf * (1 - 1e-6))) == 3
    assert len(equilibria_at(land, g, f[1].hinf * (1 + 1e-6))) == 1
    assert equilibria_at(land, g, 1.0) == []  # flooded


def test_profile_from_the_tabulated_numbers_is_the_equilibrium_profile():
    r = np.linspace(0.0, 1.0, 201)
    for e in equilibria(100.0, 8.0):
        got = profile(r, gamma=e.gamma, hinf=e.hinf, r_m=e.r_m, h_m=e.h_m, c=e.c)
        np.testing.assert_allclose(got, e.profile(r), rtol=1e-12, atol=1e-12)


def test_rows_refuse_bad_input():
    for kwargs, word in (({"adhesion": -1.0}, "adhesion"), ({"nodes": 3}, "nodes"), ({"hinf_max": 1.0}, "hinf_max")):
        with pytest.raises(ValueError, match=word):
            sample_row(100.0, **kwargs)
    with pytest.raises(ValueError, match="gamma"):
        sample_row(-1.0)


def _interpolated(row, j, log_h):
    """The values of piece ``j`` of ``row`` at ``log_h`` (the lookup's position and barycentric rule)."""
    m = row.heights.shape[1]
    nodes, weights = chebyshev_nodes(m), barycentric_weights(m)
    x = position(nodes, weights, row.heights[j], log_h, row.kinds[j].linear_height)
    return barycentric(nodes, weights, row.values[j], x)


#: one Gamma in every structure of the W = 0 curve: no contact, no folds, folds on the
#: non-contacting branch, the upper fold at contact onset, the contacting fold (small and large)
ORACLE_GAMMAS = (0.5, 3.0, 9.0, 12.0, 16.8, 30.0, 1e3, 5e4)


@pytest.mark.parametrize("gamma", ORACLE_GAMMAS)
def test_rows_from_the_structure_match_the_rediscovered_curve(gamma):
    """The rows built from the statics' structure against the curve found from equilibria() alone:
    the same pieces with the same stability, the same fold, onset and flooding heights (both to
    round-off: the oracle bisects them to 1e-15 in log H), and along each piece the same states
    (the oracle's nodes are equilibria; the row is interpolated there, to 1e-7)."""
    exact, found = sample_row(gamma), discover_row(gamma)
    assert [(k.contact, k.stable, k.start, k.end) for k in exact.kinds] == [
        (k.contact, k.stable, k.start, k.end) for k in found.kinds
    ]
    np.testing.assert_allclose(exact.heights[:, [0, -1]], found.heights[:, [0, -1]], rtol=0, atol=1e-10)
    for j, _kind in enumerate(exact.kinds):
        for k in range(1, found.heights.shape[1] - 1):
            got = _interpolated(exact, j, found.heights[j, k])
            want = found.values[j, :, k]
            scale = np.abs(want)
            scale[1] = want[0]  # C in units of R_M (it vanishes at contact onset)
            assert np.all(np.abs(got - want) <= 1e-7 * scale), (gamma, j, k, got, want)


def _away_from_changes_of_structure(gammas, margin=0.03):
    """``gammas`` not within ``margin`` (relative) of a change of the W = 0 structure: contact
    onset inside the clamp, the cusp, the upper fold reaching contact onset (at 8 e^3 / pi^2, where
    the contacting branch starts to fall) and leaving it (Gamma = 17.527, the start of the last
    segment of the W = 0 landscape)."""
    from elastocap.statics.structure import GAMMA_CORNER

    changes = (8 / math.pi**2, cusp()["gamma"], GAMMA_CORNER, 17.527)
    return [g for g in gammas if min(abs(g / c - 1) for c in changes) > margin]


@pytest.mark.slow
def test_rows_match_the_rediscovered_curve_across_the_page_window():
    """As the test above, at four Gammas per decade over the page's whole window."""
    for g in _away_from_changes_of_structure(np.geomspace(1e-2, 1e5, 29)):
        test_rows_from_the_structure_match_the_rediscovered_curve(float(g))


# --------------------------------------------------------------------------- with adhesion
#: W > 0: a range with every structure (the island below 8/pi^2, the cusp, both corner kinds,
#: the lower fold leaving s ~ 1e-12 above 17.26) and the fixed point of five equilibria
W_TEST = 0.1
W_GAMMAS = (0.3, 1e3)


@pytest.fixture(scope="module")
def adhesive_land():
    return _rounded(build_landscape(adhesion=W_TEST, gamma_range=W_GAMMAS, rows_per_decade=16))


def _solver(w):
    def solve(g, h):
        return equilibria(g, h, adhesion=w)

    return solve


def _near_every_fold(rng, gamma_range, n, eps, w):
    """Points just above and below every fold -- corner folds at contact onset included."""
    pts = []
    for g in np.exp(rng.uniform(*np.log(gamma_range), n)):
        for f in fold_points(g, adhesion=w):
            pts += [(g, f.hinf * (1 + eps)), (g, f.hinf * (1 - eps))]
    return pts


def test_adhesive_segments_follow_the_statics_structure(adhesive_land):
    from elastocap.statics.structure import GAMMA_CORNER, structure

    starts = [math.exp(s.log_gamma[0]) for s in adhesive_land.segments]
    for gt in (8 / math.pi**2, cusp()["gamma"], GAMMA_CORNER):
        assert min(abs(s / gt - 1) for s in starts) < 1e-8, gt
    for seg in adhesive_land.segments:
        g = math.exp(0.5 * (seg.log_gamma[0] + seg.log_gamma[-1]))
        pieces = structure(g, W_TEST).pieces
        assert [(k.contact, k.stable) for k in seg.kinds] == [(p.branch == "contact", p.stable) for p in pieces]
    kinds = {tuple((k.contact, k.stable, k.start, k.end) for k in s.kinds) for s in adhesive_land.segments}
    # the island (flooded at both ends) and the five pieces after an upper corner fold
    assert ((False, True, "top", "flood"), (True, False, "flood", "fold"), (True, True, "fold", "flood")) in kinds
    assert (
        (False, True, "top", "fold"),
        (False, False, "fold", "fold"),
        (True, False, "fold", "fold"),
        (True, False, "fold", "fold"),
        (True, True, "fold", "flood"),
    ) in kinds


def test_adhesive_lookup_matches_equilibria_at_random_points(adhesive_land):
    rng = np.random.default_rng(14)
    assert _check(adhesive_land, _points(rng, W_GAMMAS, 300), _solver(W_TEST)) < TOL
    # across the island: states from flooding to flooding, none at the flooding heights themselves
    g = 0.75
    _check(adhesive_land, [(g, h) for h in np.linspace(0.61, 0.66, 60)], _solver(W_TEST))


def test_adhesive_lookup_matches_next_to_folds_and_corners(adhesive_land):
    rng = np.random.default_rng(15)
    for eps in (1e-2, 1e-3, 1e-4):
        _check(adhesive_land, _near_every_fold(rng, W_GAMMAS, 30, eps, W_TEST), _solver(W_TEST))


def test_five_equilibria_and_the_count_at_an_upper_corner(adhesive_land):
    g = 100.0
    corner, lower, upper = fold_points(g, adhesion=W_TEST)[1:]
    assert corner.corner and corner.kind == "upper" and lower.kind == "lower" and upper.kind == "upper"
    inside = 0.5 * (lower.hinf + corner.hinf)
    got = equilibria_at(adhesive_land, g, inside)
    assert [(q["contact"], q["stable"]) for q in got] == [
        (e.contact, e.stable) for e in equilibria(g, inside, adhesion=W_TEST)
    ]
    assert sorted((q["contact"], q["stable"]) for q in got) == [
        (False, False),
        (False, True),
        (True, False),
        (True, False),
        (True, True),
    ]
    assert len(equilibria_at(adhesive_land, g, corner.hinf * (1 - 1e-6))) == 5
    assert len(equilibria_at(adhesive_land, g, corner.hinf * (1 + 1e-6))) == 3
    assert len(equilibria_at(adhesive_land, g, lower.hinf * (1 - 1e-6))) == 3


def test_explorer_data_builds_every_adhesion():
    data, report = explorer_data(
        adhesions=(0.01, 1.0), gamma_range=(20.0, 40.0), rows_per_decade=4, runs=(), bendings=()
    )
    assert report.adhesions == (0.01, 1.0)
    assert [d["adhesion"] for d in data["landscapes"]] == [0.01, 1.0]
    from elastocap.explorer.page import REGION_STYLE

    for reg in data["regimes"]:
        assert not reg["regions"][-1]["left"]  # every region has a colour of its own
        assert sum(len(r["left"]) for r in reg["regions"]) > 100
    five = list(REGION_STYLE).index("5 (3 C + 2 NC)")
    assert data["regimes"][0]["regions"][five]["left"]


@pytest.mark.slow
def test_every_adhesive_landscape_of_the_page_within_tolerance():
    from elastocap.explorer.page import ADHESIONS

    for w in (w for w in ADHESIONS if w > 0):
        land = _rounded(build_landscape(adhesion=w, rows_per_decade=16))
        rng = np.random.default_rng(16)
        _check(land, _points(rng, land.gamma_range, 2000), _solver(w))
        for eps in (1e-2, 1e-3, 1e-4):
            _check(land, _near_every_fold(rng, land.gamma_range, 200, eps, w), _solver(w))


def test_lookup_matches_next_to_folds_where_they_meet_the_cusp_and_contact_onset():
    """Just above the cusp (Gamma ~ 8.2-8.5) and where the upper fold meets contact onset
    (Gamma ~ 16.5-17) the folds move like the square root of the distance in Gamma: without the
    adaptive rows the tables were 5e-3 off within 1e-4 of a fold there (benchmarks/explorer.py)."""
    rng = np.random.default_rng(7)
    for window in ((8.15, 8.6), (16.3, 17.2)):
        land = _rounded(build_landscape(gamma_range=window))
        for eps in (1e-3, 1e-4):
            _check(land, _near_folds(rng, window, 40, eps))


@pytest.mark.slow
def test_full_landscape_within_tolerance():
    full = _rounded(build_landscape())
    rng = np.random.default_rng(15)
    _check(full, _points(rng, full.gamma_range, 3000))
    _check(full, _in_band(rng, full.gamma_range, 600))
    for eps in (1e-2, 1e-3, 1e-4):
        _check(full, _near_folds(rng, full.gamma_range, 300, eps))


# --------------------------------------------------------------------------- the page
def test_page_is_self_contained(page):
    path, data, report = page
    text = open(path, encoding="utf-8").read()
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=|@import|url\(http", text)
    assert "Bokeh" in text and "elastocapExplorer" in text
    assert report.adhesions == (0.0, 0.1)
    assert len(data["runs"]) == 1 and len(data["runs"][0]["t"]) == len(data["runs"][0]["lengths"])


def test_cli_rejects_bad_output(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    for args, msg in (
        (["-o", str(tmp_path / "x.txt")], ".html"),
        (["-o", str(tmp_path / "no" / "x.html")], "directory"),
        (["--cells", "3"], "--cells"),
    ):
        res = subprocess.run(
            [sys.executable, "-m", "elastocap.cli", "explore", *args],
            capture_output=True,
            text=True,
            env=env,
            cwd=tmp_path,
            timeout=60,
        )
        assert res.returncode == 2
        assert res.stderr.count("\n") == 1 and msg in res.stderr


def test_write_explorer_signature_documents_its_options():
    from elastocap.explorer import write_explorer

    assert "path" in inspect.signature(write_explorer).parameters


# --------------------------------------------------------------------------- in a browser
_PIXEL = """(function (name, x, y) {
  var m = Bokeh.documents[0].get_model_by_name(name), view = null;
  Bokeh.index.roots.forEach(function (v) { if (v.model === m) view = v; });
  var r = view.el.getBoundingClientRect();
  return [r.left + view.frame.x_scale.compute(x), r.top + view.frame.y_scale.compute(y)];
})(%r, %r, %r)"""
_PANEL = """Array.from(document.querySelectorAll('#eq-table tr.eq')).map(function (tr) {
  var d = {}; ['force', 'r_m', 'c', 'h_m'].forEach(function (k) {
    d[k] = parseFloat(tr.querySelector('td.' + k).textContent); d[k + '_data'] = parseFloat(tr.dataset[k]); });
  d.contact = tr.dataset.contact === 'true'; d.stable = tr.dataset.stable === 'true'; return d; })"""


def _panel_matches(rows, eqs, scale=None):
    assert len(rows) == len(eqs)
    for row, e in zip(rows, eqs):
        assert (row["contact"], row["stable"]) == (e.contact, e.stable)
        for k in ("force", "r_m", "h_m", "c"):
            ref = getattr(e, k)
            shown = row[k] / (scale[k] if scale else 1.0)
            if ref >= C_FLOOR * e.r_m:
                assert abs(shown / ref - 1) < TOL, (k, shown, ref)
                assert abs(row[k + "_data"] / ref - 1) < TOL
            else:
                assert abs(shown - ref) < C_ABS * e.r_m


@needs_browser
def test_page_in_headless_chromium(page):
    path, data, _ = page
    land = payload.landscape_from_payload(data["landscapes"][0])
    with chromium_page(width=1280, height=1500) as (b, errors):
        b.goto("file://" + path)
        b.wait_for_function("document.body.getAttribute('data-explorer-ready')", timeout=60000)
        # a click on the map, inside the three-solution band
        b.mouse.click(*b.evaluate(_PIXEL % ("map", 30.0, 4.4)))
        b.wait_for_function("window.elastocapExplorer.state.gamma !== 100")
        g, h = b.evaluate("[elastocapExplorer.state.gamma, elastocapExplorer.state.hinf]")
        assert abs(g / 30.0 - 1) < 0.02 and abs(h / 4.4 - 1) < 0.02
        rows = b.evaluate(_PANEL)
        assert len(rows) == 3
        _panel_matches(rows, equilibria(g, h))
        ref = equilibria_at(land, g, h)  # the page runs the algorithm of explorer.lookup
        for row, q in zip(rows, ref):
            for k in ("force", "r_m", "c", "h_m"):
                assert abs(row[k + "_data"] - q[k]) <= 1e-9 * max(abs(q[k]), 1e-9)
        # a drag ends where the mouse is released
        drag(b, b.evaluate(_PIXEL % ("map", 30.0, 4.4)), b.evaluate(_PIXEL % ("map", 12.0, 10.0)))
        g, h = b.evaluate("[elastocapExplorer.state.gamma, elastocapExplorer.state.hinf]")
        assert abs(g / 12.0 - 1) < 0.02 and abs(h / 10.0 - 1) < 0.02
        _panel_matches(b.evaluate(_PANEL), equilibria(g, h))
        # the dimensional view of a preset: its point, in mN and mm
        from elastocap.lab.presets import PRESETS

        names = [p["name"] for p in data["presets"]]
        k = names.index("experiment-1")
        b.evaluate(
            f"(function(s){{s.value='{k}';s.dispatchEvent(new Event('change'));}})"
            "(document.getElementById('units-select'))"
        )
        system = PRESETS["experiment-1"].system
        g, h = b.evaluate("[elastocapExplorer.state.gamma, elastocapExplorer.state.hinf]")
        assert abs(g / system.gamma - 1) < 1e-9 and abs(h / system.hinf - 1) < 1e-9
        si = system.equilibria()
        rows = b.evaluate(_PANEL)
        assert len(rows) == len(si)
        for row, e in zip(rows, si):
            assert abs(row["force"] / (e.force * 1e3) - 1) < TOL
            assert abs(row["r_m"] / (e.r_m * 1e3) - 1) < TOL
        # the animation advances
        b.evaluate("document.getElementById('play').click()")
        b.wait_for_function("elastocapExplorer.state.frame > 5", timeout=20000)
        if len(data["landscapes"]) > 1:  # with adhesion W = 0.1: a click, then five equilibria typed in
            w = data["landscapes"][1]["adhesion"]
            land_w = payload.landscape_from_payload(data["landscapes"][1])
            b.evaluate("document.getElementById('play').click()")  # pause
            b.evaluate(
                "(function(u, s){u.value='-1';u.dispatchEvent(new Event('change'));"
                "s.value='1';s.dispatchEvent(new Event('change'));})"
                "(document.getElementById('units-select'), document.getElementById('w-select'))"
            )
            b.mouse.click(*b.evaluate(_PIXEL % ("map", 100.0, 7.5)))
            b.wait_for_function("Math.abs(window.elastocapExplorer.state.hinf / 7.5 - 1) < 0.02")
            g, h = b.evaluate("[elastocapExplorer.state.gamma, elastocapExplorer.state.hinf]")
            rows = b.evaluate(_PANEL)
            assert len(rows) == 3  # stable and unstable without contact, the large contact
            _panel_matches(rows, equilibria(g, h, adhesion=w))
            for row, q in zip(rows, equilibria_at(land_w, g, h)):
                for k in ("force", "r_m", "c", "h_m"):
                    assert abs(row[k + "_data"] - q[k]) <= 1e-9 * max(abs(q[k]), 1e-9)
            b.evaluate(
                "(function(){document.getElementById('gamma-input').value='100';"
                "document.getElementById('hinf-input').value='8.22';"
                "document.getElementById('point-form').requestSubmit();})()"
            )
            b.wait_for_function("document.querySelectorAll('#eq-table tr.eq').length === 5")
            _panel_matches(b.evaluate(_PANEL), equilibria(100.0, 8.22, adhesion=w))
        assert errors == []
