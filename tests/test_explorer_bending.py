"""The explorer's bending menu: the sheet's tables (beta > 0, W = 0) against ``equilibria(...,
bending=beta)``, their stored profiles against ``BendingEquilibrium.profile``, and the menu in a
browser.

The sheet's tables are coarser than the membrane's (6 rows per decade, 20 nodes per piece, no
adaptive rows: ``page.BENDING_ROWS_PER_DECADE``, ``page.BENDING_NODES``); the page promises 2e-3
for them (``page.BENDING_ACCURACY``), checked here on random points and next to every fold, with
the same count, contact state and stability as the statics.  The window 20 <= Gamma <= 300 holds
the non-contacting fold pair, the contacting upper fold and the change where a fold crosses contact
onset.
"""

import math

import numpy as np
import pytest
from browser import chromium_page, needs_browser

from elastocap import Physics
from elastocap.explorer import data as payload
from elastocap.explorer.bending_rows import (
    bending_signature,
    node_profiles,
    profile_radii,
    sample_bending_row,
    sheet_curve,
)
from elastocap.explorer.landscape import build_landscape
from elastocap.explorer.lookup import equilibria_at, sheet_profile
from elastocap.explorer.page import BENDING_NODES, BENDING_ROWS_PER_DECADE, BENDINGS, explorer_data, explorer_html
from elastocap.statics import equilibria, fold_points

WINDOW = (20.0, 300.0)
BETA = 1e-4
#: the accuracy the page states for the sheet's tables (relative; C relative to R_M), and within
#: 1 % of a fold in H_inf (the states move like the square root of the error of the fold height)
TOL = 2e-3
NEAR_FOLD_TOL = 1e-2


@pytest.fixture(scope="module")
def sheet():
    land = build_landscape(
        bending=BETA, gamma_range=WINDOW, rows_per_decade=BENDING_ROWS_PER_DECADE, nodes=BENDING_NODES, refine=False
    )
    return payload.landscape_from_payload(payload.landscape_payload(land))  # the page's float32 numbers


def _check(land, beta, points, tol=TOL):
    n = 0
    for g, h in points:
        ref, got = equilibria(g, h, bending=beta), equilibria_at(land, g, h)
        assert len(ref) == len(got), (g, h, ref, got)
        for e, q in zip(ref, got):
            assert (e.contact, e.stable) == (q["contact"], q["stable"]), (g, h)
            for name in ("force", "r_m", "h_m"):
                assert abs(q[name] / getattr(e, name) - 1.0) < tol, (g, h, name, getattr(e, name), q[name])
            assert abs(q["c"] - e.c) < tol * e.r_m, (g, h, e.c, q["c"])
            n += 1
    return n


def test_sheet_tables_agree_with_the_bending_statics(sheet):
    rng = np.random.default_rng(18)
    points = [
        (float(g), float(h))
        for g, h in zip(
            np.exp(rng.uniform(*np.log(WINDOW), 60)), np.exp(rng.uniform(math.log(0.3), math.log(300.0), 60))
        )
    ]
    points += [(100.0, 8.0), (100.0, 7.5), (50.0, 5.0)]  # three equilibria (fig:Bifurcation's band)
    assert _check(sheet, BETA, points) > len(points) // 2  # some points flood
    assert len(equilibria_at(sheet, 100.0, 8.0)) == 3


def test_sheet_tables_count_changes_at_the_folds(sheet):
    rng = np.random.default_rng(19)
    for eps, tol in ((1e-2, NEAR_FOLD_TOL), (1e-3, NEAR_FOLD_TOL)):
        points = []
        for g in np.exp(rng.uniform(*np.log(WINDOW), 8)):
            for f in fold_points(float(g), physics=Physics(bending=BETA)):
                points += [(float(g), f.hinf * (1.0 + eps)), (float(g), f.hinf * (1.0 - eps))]
        assert points
        _check(sheet, BETA, points, tol)


def test_stored_profiles_are_the_sheet_profiles(sheet):
    """The heights the page draws, at the interpolated radii, against ``BendingEquilibrium.profile``
    there (absolute, relative to H_inf): at table rows and between them."""
    for g, h in ((100.0, 8.0), (37.0, 4.0), (250.0, 12.0)):
        ref = equilibria(g, h, bending=BETA)
        for e, q in zip(ref, equilibria_at(sheet, g, h)):
            r, got = sheet_profile(sheet, g, q)
            exact = e.profile(np.clip(r, 0.0, 1.0))
            assert np.max(np.abs(got - exact)) < TOL * h, (g, h, e)
            assert abs(got[-1] - h) < TOL * h  # the clamp
            if not e.contact:  # H(0), which the panel lists, is the first stored height
                assert abs(got[0] - e.profile(0.0)) < TOL * h


def test_sheet_row_nodes_are_exact_states():
    """Every node of a row is a state of the sheet's curve: at its own H_inf the statics find it."""
    row = sample_bending_row(100.0, BETA, nodes=8)
    for j, kind in enumerate(row.kinds):
        for k in (2, 5):
            h = math.exp(row.heights[j, k])
            r_m = row.values[j, 0, k]
            found = [e for e in equilibria(100.0, h, bending=BETA) if abs(e.r_m / r_m - 1) < 1e-9]
            assert len(found) == 1 and found[0].contact == kind.contact and found[0].stable == kind.stable
            prof = found[0].profile(
                np.clip(profile_radii(found[0].r_m, found[0].c, row.profiles.shape[1] // 2), 0.0, 1.0)
            )
            np.testing.assert_allclose(row.profiles[j, :, k], prof, rtol=0, atol=1e-12 * h)


@pytest.mark.parametrize("beta", BENDINGS)
def test_node_profiles_are_each_states_own_profile_to_the_last_bit(beta):
    """The rows' profiles, computed for all nodes at once (:func:`node_profiles`), are exactly
    ``BendingEquilibrium.profile`` at each state's radii: every piece (contact and not) of curves
    from below contact's existence to the large-Gamma end, interior points of each piece."""
    from elastocap.statics.bending.solve import bending_state, model_of

    physics = Physics(bending=beta)
    kinds = set()
    for gamma in (0.3, 3.0, 30.0, 300.0, 3000.0):
        g, st = sheet_curve(gamma, beta)
        model = model_of(g, beta, 0.0, physics.edge, physics.poisson_ratio)
        for piece in st.pieces:
            ps = np.linspace(piece.p_lo, piece.p_hi, 9)[1:-1]
            states = [bending_state(piece.branch, float(p), g, beta, modes=piece.modes, model=model) for p in ps]
            states = [e for e in states if e is not None]
            ref = np.array([e.profile(np.clip(profile_radii(e.r_m, e.c), 0.0, 1.0)) for e in states])
            assert np.array_equal(node_profiles(states, beta), ref), (gamma, piece)
            kinds.update(e.contact for e in states)
    assert kinds == {False, True}


def test_rows_where_the_sheets_structure_divides_by_zero():
    """At Gamma = 28.19481739790386 (beta = 1e-4, where a fold meets contact onset) the sheet's
    structure divided by zero; the row is then that of a neighbour within 1e-7 (or of Gamma
    itself once the structure no longer fails), and the bisection for changes of signature
    passes through it (it did not: the window test's tables failed to build)."""
    g = 28.19481739790386
    used, st = sheet_curve(g, BETA)
    assert abs(used / g - 1.0) <= 1e-7 and st.pieces
    row = sample_bending_row(g, BETA, nodes=6)
    assert row.gamma == used and row.kinds == bending_signature(g, BETA)


def test_payload_keeps_the_sheet(sheet):
    assert sheet.bending == BETA and sheet.segments[0].profiles is not None
    reg = payload.regime_payload(sheet)
    assert {"3 (1 C + 2 NC)", "3 (2 C + 1 NC)", "1 NC", "1 C", "flooded"} <= set(reg["quads"]["label"])
    # a membrane's payload carries no profiles
    membrane = build_landscape(gamma_range=(90.0, 110.0), rows_per_decade=2, refine=False)
    assert "profile_points" not in payload.landscape_payload(membrane)


def test_bad_bending_options():
    with pytest.raises(ValueError, match="adhesion"):
        build_landscape(bending=BETA, adhesion=0.1, gamma_range=(90.0, 110.0))
    with pytest.raises(ValueError, match="bendings"):
        explorer_data(adhesions=(0.0,), bendings=(0.0,), gamma_range=(90.0, 110.0), runs=())
    with pytest.raises(ValueError, match="bending"):
        sample_bending_row(100.0, -1.0)
    assert BENDINGS == (1e-5, 1e-4, 1e-3)


# --------------------------------------------------------------------------- in a browser
_PANEL = """Array.from(document.querySelectorAll('#eq-table tr.eq')).map(function (tr) {
  var d = {}; ['force', 'r_m', 'c', 'h_m'].forEach(function (k) { d[k] = parseFloat(tr.dataset[k]); });
  d.contact = tr.dataset.contact === 'true'; d.stable = tr.dataset.stable === 'true'; return d; })"""
_SELECT = "(function(s, v){s.value=v;s.dispatchEvent(new Event('change'));})(document.getElementById(%r), %r)"
_POINT = (
    "(function(){document.getElementById('gamma-input').value='%r';"
    "document.getElementById('hinf-input').value='%r';"
    "document.getElementById('point-form').requestSubmit();})()"
)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    data, report = explorer_data(adhesions=(0.0, 0.1), bendings=(BETA,), gamma_range=(60.0, 160.0), runs=())
    assert report.bendings == (BETA,) and [d["bending"] for d in data["landscapes"]] == [0.0, 0.0, BETA]
    html = explorer_html(data)
    assert 'id="b-select"' in html and "β = 0.0001" in html and "W = 0 only" in html
    path = tmp_path_factory.mktemp("explorer") / "explorer.html"
    path.write_text(html, encoding="utf-8")
    return str(path), data


@needs_browser
def test_bending_menu_switches_the_page(page):
    path, data = page
    sheet = payload.landscape_from_payload(data["landscapes"][2])
    g, h = 100.0, 8.0
    with chromium_page(width=1280, height=1500) as (b, errors):
        b.goto("file://" + path)
        b.wait_for_function("document.body.getAttribute('data-explorer-ready')", timeout=60000)
        b.evaluate(_SELECT % ("w-select", "1"))  # W = 0.1, then beta > 0: W goes back to 0
        b.evaluate(_SELECT % ("b-select", "2"))
        assert b.evaluate(
            "[document.getElementById('w-select').disabled, document.getElementById('w-select').value,"
            " elastocapExplorer.current()]"
        ) == [True, "0", 2]
        b.evaluate(_POINT % (g, h))
        b.wait_for_function("document.querySelectorAll('#eq-table tr.eq').length === 3")
        assert b.evaluate("Bokeh.documents[0].get_model_by_name('profile').title.text").startswith("Sheet (β = 0.0001")
        rows = b.evaluate(_PANEL)
        ref, tab = equilibria(g, h, bending=BETA), equilibria_at(sheet, g, h)
        for row, e, q in zip(rows, ref, tab):
            assert (row["contact"], row["stable"]) == (e.contact, e.stable)
            for k in ("force", "r_m", "h_m"):
                assert abs(row[k] / getattr(e, k) - 1) < TOL
                assert abs(row[k] - q[k]) <= 1e-9 * abs(q[k])  # the page runs explorer.lookup
        # the drawn profiles are the sheet's: the first one's heights at its stored radii
        drawn = b.evaluate(
            "(function(){var m=Bokeh.documents[0].get_model_by_name('profile_membrane');"
            "return [Array.from(m.data.xs[0]), Array.from(m.data.ys[0])];})()"
        )
        r0, h0 = sheet_profile(sheet, g, tab[0])
        xs, ys = np.array(drawn[0]), np.array(drawn[1])
        right = xs >= 0
        np.testing.assert_allclose(np.interp(r0, xs[right], ys[right]), ref[0].profile(r0), atol=TOL * h)
        assert (
            abs(
                b.evaluate("parseFloat(document.querySelector('#eq-table tr.eq td.h0').textContent)")
                - ref[0].profile(0.0)
            )
            < TOL * h
        )  # H(0) in the panel
        # the membrane's answer differs there: back to beta = 0 the W menu is enabled again
        b.evaluate(_SELECT % ("b-select", "0"))
        assert b.evaluate("[document.getElementById('w-select').disabled, elastocapExplorer.current()]") == [False, 0]
        rows = b.evaluate(_PANEL)
        membrane = equilibria(g, h)
        assert len(rows) == len(membrane)
        for row, e in zip(rows, membrane):
            assert abs(row["force"] / e.force - 1) < 1e-3
        assert any(abs(e.force / m.force - 1) > 10 * TOL for e, m in zip(ref, membrane))
        assert b.evaluate("Bokeh.documents[0].get_model_by_name('profile').title.text").startswith("Membrane")
        assert errors == []
