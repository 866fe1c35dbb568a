"""Property tests of the quasi-static path follower (hypothesis): energy bookkeeping on random paths."""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from elastocap.detachment import follow_path, gamma_to, hinf_to
from elastocap.statics import equilibria, flooding_height, fold_points


def _start(log_g, frac):
    g = 10.0**log_g
    h_max = fold_points(g)[-1].hinf  # the upper fold is the last along the curve
    h_fl = flooding_height(g)
    return g, h_fl + frac * (h_max - h_fl)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(log_g=st.floats(1.3, 3.5), frac=st.floats(0.15, 0.85), lg1=st.floats(-0.8, 0.5), hm=st.floats(0.5, 3.0))
def test_random_closed_loops_dissipate_what_snaps_lose(log_g, frac, lg1, hm):
    """Around any loop back to the start: W = U_end - U_start + losses, every snap loses energy, and
    if the loop ends on the starting state no work is gained (W = losses >= 0)."""
    g0, h0 = _start(log_g, frac)
    g1, h1 = g0 * 10.0**lg1, h0 * hm
    pw = follow_path(g0, h0, [gamma_to(g1), hinf_to(h1), gamma_to(g0), hinf_to(h0)])
    if pw.status == "flooded":
        return
    assert all(s.loss > 0.0 for s in pw.snaps)
    scale = 1.0 + abs(pw.u_initial)
    assert pw.work == pytest.approx(pw.u_final - pw.u_initial + pw.snap_loss, abs=1e-11 * scale)
    # pieces chain: each starts where the previous ended or where a snap landed
    landed = {(s.gamma, s.hinf): s.u_after for s in pw.snaps}
    for a, b in zip(pw.pieces, pw.pieces[1:]):
        assert (b.gamma_start, b.hinf_start) == (a.gamma_end, a.hinf_end)
        assert b.u_start == landed.get((a.gamma_end, a.hinf_end), a.u_end)
    # the end state is one of the stable equilibria at the start point
    stable = [e.energy for e in equilibria(g0, h0) if e.stable]
    assert min(abs(pw.u_final - u) for u in stable) < 1e-9 * scale
    if abs(pw.u_final - pw.u_initial) < 1e-9 * scale:
        assert pw.work == pytest.approx(pw.snap_loss, abs=1e-10 * scale)
        assert pw.work >= -1e-10 * scale
    if not pw.snaps:
        assert pw.u_final == pytest.approx(pw.u_initial, abs=1e-10 * scale)


@settings(max_examples=20, deadline=None)
@given(log_g=st.floats(1.3, 3.5), frac=st.floats(0.15, 0.85))
def test_yank_work_is_minus_start_energy_plus_loss(log_g, frac):
    g0, h0 = _start(log_g, frac)
    pw = follow_path(g0, h0, [hinf_to(math.inf)])
    assert pw.status == "detached" and len(pw.snaps) == 1 and pw.u_final == 0.0
    assert pw.work == pytest.approx(-pw.u_initial + pw.snaps[0].loss, rel=1e-12)


def test_upper_fold_at_contact_junction_regression():
    """At Gamma = 17.65271104331145 the upper fold sits at the contact-onset junction (C ~ 2e-9) and
    the statics labels it "lower"; the follower picks folds by position and passes through it."""
    g = 17.65271104331145
    folds = fold_points(g)
    assert folds[-1].hinf > folds[0].hinf
    pw = follow_path(
        39.34519788741004,
        3.2852657267584453,
        [gamma_to(11.465250471337855), hinf_to(3.7970554309420432), gamma_to(39.34519788741004)],
    )
    assert pw.status == "attached"
    assert all(s.loss > 0 for s in pw.snaps)
