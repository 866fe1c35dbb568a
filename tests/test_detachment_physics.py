"""Quasi-static detachment with adhesion and bending: bookkeeping, virtual work, envelope, limits, strategies.

Independent checks: energies of the end states from ``equilibria`` (not from the follower), the
force integrated over ``H_inf`` against ``Delta U`` (virtual work ``dU/dH_inf = F``), the envelope
theorem ``dU/dGamma = -(pi/Gamma^2) int R H'^2 dR`` along peels, the numbers of version 0.2 for the
paper's membrane, and the limits ``W -> 0``, ``beta -> 0``.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from elastocap.cli import main
from elastocap.detachment import (
    follow_path,
    gamma_to,
    hinf_to,
    optimal_detachment,
    peel_contact_loss,
    peel_then_yank,
    yank,
)
from elastocap.detachment.quasistatic import tension_physics
from elastocap.physics import PAPER, Physics
from elastocap.statics import equilibria

G0, H0 = 100.0, 5.0
ADHESIVE = (Physics(film=0.0, adhesion=0.01), Physics(film=0.0, adhesion=0.1))
SHEETS = (
    Physics(film=0.0, bending=1e-4),
    Physics(film=0.0, bending=1e-3),
    Physics(film=0.0, bending=1e-3, adhesion=0.01, edge="pinned", poisson_ratio=0.3),
)
ALL = ADHESIVE + SHEETS
IDS = ["W=0.01", "W=0.1", "beta=1e-4", "beta=1e-3", "beta=1e-3,W=0.01,pinned"]
GL_NODES, GL_WEIGHTS = np.polynomial.legendre.leggauss(64)


def _stable(g, h, physics):
    return [e for e in equilibria(g, h, physics=physics) if e.stable]


def _closest(states, ref):
    return min(states, key=lambda e: abs(e.r_m - ref.r_m) + abs(e.c - ref.c))


def _tracked(g, hs, physics, start):
    """The stable states at ``hs`` (in order) continued from ``start`` by nearness in (R_M, C)."""
    out, ref = [], start
    for h in hs:
        ref = _closest(_stable(g, h, physics), ref)
        out.append(ref)
    return out


# --------------------------------------------------------------------------- the paper's membrane
def test_paper_membrane_reproduces_version_0_2():
    """W = 0, beta = 0: the numbers of the version-0.2 follower (two pieces, W = 0 cusp), to 1e-11
    (delta_gamma to 1e-9: Brent's tolerance on the plateau edge is 1e-10 Gamma)."""
    y = yank(G0, H0)
    assert [y.work, *y.parts.values()] == pytest.approx(
        [2.843530235785809, 2.5883530922503053, 0.35761860258326883, 0.2551771435355037], rel=1e-11
    )
    o = optimal_detachment(G0, H0)
    assert o.work == pytest.approx(2.701969623989725, rel=1e-11)
    assert o.saving_vs_yank == pytest.approx(0.04978340304405587, rel=1e-9)
    assert o.delta_gamma == pytest.approx(65.55300961497626, rel=1e-9)
    assert o.contact_loss.gamma == pytest.approx(34.44699132470688, rel=1e-12)
    p = peel_then_yank(G0, H0, 30)
    assert [p.work, *p.parts.values()] == pytest.approx(
        [2.8005852220358394, 2.4950975145726426, 0.31467358883329943, 0.30548770746319676], rel=1e-11
    )
    up = follow_path(20.0, H0, [gamma_to(G0)], start="small")
    assert up.work == pytest.approx(-1.6913072667884232, rel=1e-11)
    assert up.snaps[0].gamma == pytest.approx(46.47768083964214, rel=1e-11)
    down = follow_path(G0, H0, [gamma_to(20.0)])
    assert down.work == pytest.approx(2.282445434509606, rel=1e-11)
    assert down.snaps[0].gamma == pytest.approx(34.44699132470516, rel=1e-11)
    reg = follow_path(
        39.34519788741004,
        3.2852657267584453,
        [gamma_to(11.465250471337855), hinf_to(3.7970554309420432), gamma_to(39.34519788741004)],
    )
    assert reg.work == pytest.approx(0.9795094094665133, rel=1e-11)
    assert [s.gamma for s in reg.snaps] == pytest.approx([14.664497828050816, 23.047764763964107], rel=1e-11)
    # the default, the paper's physics and the zero shorthands are one call
    assert yank(G0, H0, physics=PAPER) == y == yank(G0, H0, adhesion=0.0, bending=0.0)
    assert y.as_dict()["physics"] == PAPER.as_dict()


# --------------------------------------------------------------------------- bookkeeping and snaps
LOOPS = (
    [gamma_to(60.0), hinf_to(9.0), gamma_to(G0), hinf_to(H0)],
    [hinf_to(9.0), hinf_to(H0)],
    [gamma_to(30.0), hinf_to(3.0), gamma_to(G0), hinf_to(H0)],
)


@pytest.mark.parametrize("physics", ALL, ids=IDS)
def test_path_work_is_energy_change_plus_snap_losses(physics):
    """W = U_final - U_initial + losses, with U_initial and U_final from ``equilibria`` at the two ends;
    around loops the end state is a stable state of the start point and no work is gained."""
    for segs in LOOPS if physics.membrane else LOOPS[:2]:  # a sheet's structure costs ~20 ms per Gamma
        pw = follow_path(G0, H0, segs, physics=physics)
        assert pw.status == "attached"
        start = _stable(G0, H0, physics)[-1]
        assert pw.u_initial == start.energy
        ends = [e.energy for e in _stable(G0, H0, physics)]
        u_end = min(ends, key=lambda u: abs(u - pw.u_final))
        assert pw.u_final == pytest.approx(u_end, abs=1e-12)
        assert pw.work == pytest.approx(u_end - start.energy + pw.snap_loss, abs=1e-11)
        assert pw.snaps and all(s.loss > 0.0 for s in pw.snaps)
        if abs(u_end - start.energy) < 1e-12:
            assert pw.work == pytest.approx(pw.snap_loss, abs=1e-11) and pw.work > 0.0


def _snap_paths(physics):
    return [follow_path(G0, H0, segs, physics=physics) for segs in LOOPS] + [yank(G0, H0, physics=physics).path]


@pytest.mark.parametrize("physics", ALL, ids=IDS)
def test_snaps_land_on_stable_states_existing_at_the_snap_point(physics):
    """Every snap lands on a stable equilibrium of (Gamma, H_inf) at the snap (physics at that Gamma);
    the state it leaves is gone just past the fold, and the snap dissipates energy."""
    for pw in _snap_paths(physics):
        for s in pw.snaps:
            ph = tension_physics(pw.physics, pw.gamma0, s.gamma)
            landing = _closest(_stable(s.gamma, s.hinf, ph), s.state_after)
            assert landing.energy == pytest.approx(s.u_after, abs=1e-9)
            assert landing.r_m == pytest.approx(s.r_m_after, abs=1e-7)
            assert s.loss > 0.0
            # the state before the snap has no stable continuation a little past the fold
            piece = pw.pieces[s.pieces_before - 1]
            if piece.variable == "hinf":
                g, h = s.gamma, s.hinf * (1.0 + 1e-7 * math.copysign(1.0, piece.hinf_end - piece.hinf_start))
            else:
                g, h = s.gamma * (1.0 + 1e-7 * math.copysign(1.0, piece.gamma_end - piece.gamma_start)), s.hinf
            past = _stable(g, h, tension_physics(pw.physics, pw.gamma0, g))
            assert min(abs(e.r_m - s.r_m_before) + abs(e.c - s.state_before.c) for e in past) > 1e-3


def test_five_equilibria_the_contact_snaps_to_the_small_drop():
    """Gamma = 100, W = 0.01: up to five equilibria (two stable); raising the clamp the contact ends at
    its upper fold and, the states in between being unstable, lands on the small drop."""
    ph = ADHESIVE[0]
    assert len(equilibria(G0, 8.25, physics=ph)) == 5
    y = yank(G0, H0, physics=ph)
    (s,) = y.path.snaps
    assert s.fold == "upper" and s.contact_before and not s.contact_after
    assert s.hinf == pytest.approx(8.35215741300339, rel=1e-12)
    assert s.r_m_after == pytest.approx(_stable(G0, s.hinf, ph)[0].r_m, rel=1e-12)  # the small drop


def test_three_stable_states_the_contact_snaps_to_the_drop_beside_it():
    """Gamma = 10, W = 0.01, H_inf = 2.705: three stable states (small drop, large drop about to
    touch, contact).  The pull loses contact at the contact's upper fold onto the large drop next to
    it along the curve (not the small drop), which then snaps over its own upper fold."""
    ph = ADHESIVE[0]
    stable = _stable(10.0, 2.705, ph)
    assert [e.contact for e in stable] == [False, False, True]
    pw = follow_path(10.0, 2.705, [hinf_to(math.inf)], physics=ph)
    assert pw.status == "detached" and len(pw.snaps) == 2
    first, second = pw.snaps
    at_first = _stable(10.0, first.hinf, ph)
    assert len(at_first) == 2 and not any(e.contact for e in at_first)  # the contact has just gone
    assert first.contact_before and not first.contact_after
    assert first.r_m_after == pytest.approx(at_first[-1].r_m, rel=1e-12)  # the larger drop
    assert not second.contact_before and second.r_m_after < second.r_m_before
    assert pw.work == pytest.approx(-pw.u_initial + first.loss + second.loss, rel=1e-12)


# --------------------------------------------------------------------------- virtual work
def _force_integral(g, physics, a, b, start, fold_end):
    """int_a^b F dH_inf on the state followed from ``start`` (a fold at ``b``: h = b - (b - a) u^2)."""
    u = 0.5 * (GL_NODES + 1.0)
    w = 0.5 * GL_WEIGHTS
    if math.isinf(b):  # h = a / t
        hs, jac = a / u, a / u**2
    elif fold_end:
        hs, jac = b - (b - a) * u**2, 2.0 * (b - a) * u
    else:
        hs, jac = a + (b - a) * u, np.full_like(u, b - a)
    order = np.argsort(np.abs(hs - a))
    states = _tracked(g, hs[order], physics, start)
    forces = np.empty_like(hs)
    forces[order] = [e.force for e in states]
    return float(np.sum(w * jac * forces))


@pytest.mark.parametrize("physics", ALL, ids=IDS)
def test_virtual_work_along_every_piece_of_the_yank(physics):
    """dU/dH_inf = F: the quadrature of F over every piece of the yank (to the fold, after the snap,
    to infinity where U -> 0) equals its Delta U to 1e-8."""
    y = yank(G0, H0, physics=physics)
    starts = [_stable(G0, H0, physics)[-1]] + [s.state_after for s in y.path.snaps]
    assert len(y.path.pieces) == len(starts)
    for piece, start in zip(y.path.pieces, starts):
        fold_end = math.isfinite(piece.hinf_end)
        integral = _force_integral(G0, physics, piece.hinf_start, piece.hinf_end, start, fold_end)
        assert integral == pytest.approx(piece.work, rel=1e-8)
    assert y.path.u_final == 0.0


@pytest.mark.parametrize("physics", [ADHESIVE[0], SHEETS[0]], ids=["W=0.01", "beta=1e-4"])
def test_energy_of_small_drops_tends_to_zero(physics):
    """U -> 0 as H_inf -> inf on the small-drop branch, like the rigid tail -2/H_inf."""
    errs = [abs(_stable(G0, h, physics)[0].energy * h + 2.0) for h in (1e2, 1e3, 1e4)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-3


def _dirichlet(eq):
    """int_0^1 R H'^2 dR by quadrature of the analytic slope."""
    pts = [p for p in (eq.c, eq.r_m) if 0.0 < p < 1.0]
    val, _ = quad(lambda r: r * float(eq.slope(r)) ** 2, 0.0, 1.0, points=pts, epsabs=0.0, epsrel=1e-12, limit=200)
    return val


@pytest.mark.parametrize("physics", [ADHESIVE[0], SHEETS[1]], ids=["W=0.01", "beta=1e-3"])
def test_peel_work_is_the_envelope_integral(physics):
    """Along Gamma at fixed H_inf (the tension changes): dU/dGamma = -(pi/Gamma^2) int R H'^2 dR, for the
    adhesive membrane and for the sheet -- whose beta/Gamma is fixed, so that its bending energy
    (pi beta/Gamma) int R (lap H)^2 dR has no explicit Gamma.  Quadrature to the peel's snap, 1e-8."""
    pw = follow_path(G0, H0, [gamma_to(20.0)], physics=physics)
    s = pw.snaps[0]
    assert s.contact_before and not s.contact_after
    piece = pw.pieces[0]
    a, b = G0, s.gamma
    nodes, weights = np.polynomial.legendre.leggauss(24)
    u = 0.5 * (nodes[::-1] + 1.0)  # from the start (u = 1 ... 0: towards the fold)
    gs, jac = b - (b - a) * u**2, 2.0 * (b - a) * u
    ref, vals = _stable(G0, H0, physics)[-1], []
    for g in gs:
        ref = _closest(_stable(g, H0, tension_physics(physics, G0, g)), ref)
        vals.append(-math.pi / g**2 * _dirichlet(ref))
    integral = float(np.sum(0.5 * weights[::-1] * jac * np.array(vals)))
    assert integral == pytest.approx(piece.work, rel=1e-8)
    assert piece.work > 0.0  # raising the tension costs energy


def test_a_sheet_peel_scales_beta_with_gamma():
    ph = SHEETS[1]
    assert tension_physics(ph, 100.0, 25.0).bending == pytest.approx(2.5e-4, rel=1e-15)
    assert tension_physics(ADHESIVE[0], 100.0, 25.0) is ADHESIVE[0]
    with pytest.raises(ValueError, match="`segments`"):
        follow_path(G0, H0, [gamma_to(1e-6)], physics=ph)  # beta would fall below 1e-10
    with pytest.raises(ValueError, match="`delta_gamma`"):
        peel_then_yank(G0, H0, G0 * (1 - 1e-8), physics=ph)


# --------------------------------------------------------------------------- limits
def _rate(ws, ref, ratio):
    errs = [abs(w - ref) for w in ws]
    return [math.log(e0 / e1) / math.log(ratio) for e0, e1 in zip(errs, errs[1:])], errs


def test_adhesion_to_zero_converges_to_the_membrane_at_first_order():
    """W -> 0: the yank work approaches the membrane's like W (dU/dW = -pi C^2 at the start)."""
    ref = yank(G0, H0).work
    ws = [yank(G0, H0, adhesion=w).work for w in (1e-2, 1e-3, 1e-4, 1e-5)]
    rates, errs = _rate(ws, ref, 10.0)
    print("W -> 0: |W_sep - W_sep(0)| =", errs, "orders", rates)
    assert all(0.9 < r < 1.1 for r in rates)
    assert errs[-1] < 2e-5


def test_bending_to_zero_converges_to_the_membrane_like_sqrt_beta():
    """beta -> 0: the yank and peel works approach the membrane's like sqrt(beta) (the bending layers
    at the clamp and the contact edge have width sqrt(beta))."""
    betas = (1e-4, 1e-5, 1e-6, 1e-7)
    for work in (lambda **kw: yank(G0, H0, **kw).work, lambda **kw: peel_then_yank(G0, H0, 30.0, **kw).work):
        ref = work()
        rates, errs = _rate([work(bending=b) for b in betas], ref, 10.0)
        print("beta -> 0: |W_sep - W_sep(0)| =", errs, "orders", rates)
        assert all(0.4 < r < 0.6 for r in rates)
        assert errs[-1] < 3e-3


# --------------------------------------------------------------------------- strategies
def _check_optimum(physics):
    opt = optimal_detachment(G0, H0, physics=physics)
    loss = peel_contact_loss(G0, H0, physics=physics)
    assert opt.contact_loss == loss and loss.kind == "fold"
    assert opt.plateau and opt.delta_gamma == pytest.approx(G0 - loss.gamma, rel=1e-6)
    scan = np.array(opt.scan)
    assert opt.work <= scan[:, 1].min() * (1.0 + 1e-9)
    # the optimum loses contact in the peel and pulls off without a further snap
    assert len(opt.path.snaps) == 1 and opt.path.snaps[0].segment == 0
    assert opt.work == pytest.approx(-opt.path.u_initial + opt.path.snap_loss, rel=1e-12)
    beyond = follow_path(G0, H0, [gamma_to(0.9 * loss.gamma), hinf_to(math.inf)], physics=physics)
    assert opt.work == pytest.approx(beyond.work, rel=1e-9)  # the plateau
    assert opt.as_dict()["physics"] == physics.statics.as_dict()
    print(
        f"{physics}: W_yank = {opt.yank_work:.6f}, W_opt = {opt.work:.6f}, "
        f"saving {100 * opt.saving_vs_yank:.3f} %, contact lost at Gamma = {loss.gamma:.6f}"
    )
    return opt


@pytest.mark.parametrize("physics", ADHESIVE, ids=IDS[:2])
def test_optimal_detachment_with_adhesion(physics):
    opt = _check_optimum(physics)
    assert 0.045 < opt.saving_vs_yank < 0.055  # peeling still helps: 4.99 % (W = 0.01), 4.92 % (W = 0.1)
    assert opt.yank_work > yank(G0, H0).work  # adhesion costs work


@pytest.mark.parametrize(
    "physics", [SHEETS[1], pytest.param(SHEETS[0], marks=pytest.mark.slow)], ids=["beta=1e-3", "beta=1e-4"]
)
def test_optimal_detachment_with_bending(physics):
    opt = _check_optimum(physics)
    assert 0.04 < opt.saving_vs_yank < 0.055  # 4.56 % (beta = 1e-3), 4.85 % (beta = 1e-4)
    assert opt.yank_work < yank(G0, H0).work  # a stiffer sheet holds less


# --------------------------------------------------------------------------- public boundary
def test_shorthands_and_physics_are_the_same_call():
    ph = Physics(film=1e-3, adhesion=0.01)  # the film does not enter the statics
    assert yank(G0, H0, adhesion=0.01) == yank(G0, H0, physics=ph)
    d = peel_then_yank(G0, H0, 30.0, bending=1e-3).as_dict()
    assert d["physics"]["bending"] == 1e-3 and d["path"]["physics"]["bending"] == 1e-3


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: yank(G0, H0, adhesion=-1.0), "adhesion"),
        (lambda: yank(G0, H0, bending=1e-12), "bending"),
        (lambda: yank(G0, H0, physics="sheet"), "physics"),
        (lambda: optimal_detachment(G0, H0, bending=float("nan")), "bending"),
        (lambda: follow_path(G0, 12.0, [hinf_to(20.0)], adhesion=0.01), "hinf"),  # not in contact
    ],
)
def test_bad_physics_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        call()


def test_cli_detach_with_adhesion_and_bending(capsys):
    import json

    assert main(["detach", "--gamma", "100", "--hinf", "5", "--adhesion", "0.01", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["work"] == pytest.approx(yank(G0, H0, adhesion=0.01).work, rel=1e-12)
    assert out["physics"]["adhesion"] == 0.01
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--bending", "1e-3"]) == 0
    text = capsys.readouterr().out
    assert "bending 0.001" in text and f"{yank(G0, H0, bending=1e-3).work:.8g}" in text
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--bending", "-1"]) == 2
    assert "--bending" in capsys.readouterr().err
    argv = ["detach", "--gamma", "100", "--hinf", "5", "--bending", "1e-3", "--strategy", "dynamic", "--rate", "1"]
    assert main([*argv, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "detached" and out["physics"]["bending"] == 1e-3
    assert out["yank_work"] == pytest.approx(yank(G0, H0, bending=1e-3).work, rel=1e-12)


# --------------------------------------------------------------------------- dynamic yank
def test_dynamic_yank_refuses_sharp_adhesion_and_a_bad_bending():
    from elastocap.detachment import dynamic_yank

    with pytest.raises(ValueError, match="`adhesion`"):
        dynamic_yank(G0, H0, 1.0, adhesion=0.01, film=0.0)  # sharp contact cannot carry adhesion
    with pytest.raises(ValueError, match="`bending`"):
        dynamic_yank(G0, H0, 1.0, bending=-1e-3)


def test_dynamic_yank_of_a_sheet_compares_with_the_sheets_yank():
    """beta = 1e-3: the sheet's dynamics pull it off; the criteria are met against the sheet's own
    quasi-static yank (5 % below the membrane's), the tail is exact, and the viscous pull costs more."""
    from elastocap.detachment import dynamic_yank

    d = dynamic_yank(G0, H0, 1.0, cells=100, bending=1e-3)
    assert d.status == "detached", d.message
    qs = yank(G0, H0, bending=1e-3)
    assert d.quasi_static_work == pytest.approx(qs.work, rel=1e-12) and d.physics.bending == 1e-3
    assert qs.work < 0.95 * yank(G0, H0).work  # the comparison is the sheet's, not the membrane's
    assert d.force_error <= 0.01 and d.work_error <= 0.01
    small = _stable(G0, d.h_star, d.physics)[0]  # past the snap the followed state is the small drop
    assert d.work_tail == pytest.approx(-small.energy, rel=1e-12)
    assert d.work / qs.work - 1 == pytest.approx(0.020, abs=0.002)  # rate 1: 2.0 % of viscous work (docs/guide.md)


@pytest.mark.slow
def test_dynamic_yank_of_a_nearly_flexible_sheet_is_the_membranes():
    """beta -> 0: the sheet's dynamic yank tends to the membrane's (beta = 1e-7: bending length
    3e-4 of the radius, below the meniscus cells)."""
    from elastocap.detachment import dynamic_yank

    sheet = dynamic_yank(G0, H0, 1.0, cells=100, bending=1e-7)
    membrane = dynamic_yank(G0, H0, 1.0, cells=100)
    assert sheet.status == membrane.status == "detached"
    assert sheet.work == pytest.approx(membrane.work, rel=2e-3)
    assert sheet.peak_force == pytest.approx(membrane.peak_force, rel=2e-3)


def test_dynamic_yank_with_adhesion_compares_with_the_adhesive_yank():
    """W = 0.01 through the film: criteria met against the adhesive quasi-static yank, exact tail."""
    from elastocap.detachment import dynamic_yank

    ph = ADHESIVE[0]
    d = dynamic_yank(G0, H0, 1.0, cells=100, adhesion=0.01)
    assert d.status == "detached", d.message
    qs = yank(G0, H0, physics=ph)
    assert d.quasi_static_work == qs.work and d.physics.adhesion == 0.01
    assert d.force_error <= 0.01 and d.work_error <= 0.01
    small = _stable(G0, d.h_star, ph)[0]  # past the snap the followed state is the small drop
    assert d.work_tail == pytest.approx(-small.energy, rel=1e-12)
    assert d.work_dynamic == pytest.approx(np.trapezoid(d.pull_force, d.pull_hinf), rel=1e-12)
    assert d.stats["lifted_at"] > qs.path.snaps[0].hinf  # lift-off after the quasi-static snap
    assert 0.0 < d.gap_vs_quasi_static < 0.1  # viscous resistance adds work (1.8 % measured)
    assert d.as_dict()["physics"]["adhesion"] == 0.01


def test_a_sheet_loses_contact_continuously_near_the_cusp():
    """Gamma = 12, H_inf = 2, beta = 1e-4 (falling with Gamma): the contact disc shrinks to C = 0 without
    a snap (kind "onset"); just above the located Gamma the followed state touches, just below not."""
    ph = SHEETS[0]
    loss = peel_contact_loss(12.0, 2.0, physics=ph)
    assert loss.kind == "onset"
    above = _stable(loss.gamma * (1 + 1e-6), 2.0, tension_physics(ph, 12.0, loss.gamma * (1 + 1e-6)))
    below = _stable(loss.gamma * (1 - 1e-6), 2.0, tension_physics(ph, 12.0, loss.gamma * (1 - 1e-6)))
    assert len(above) == len(below) == 1
    # C = sqrt(beta) exp(theta - 1/theta) is exponentially small next to the onset (here exp(-773))
    assert above[0].contact and math.isfinite(above[0].log_contact_ratio) and not below[0].contact
    assert not follow_path(12.0, 2.0, [gamma_to(0.9 * loss.gamma)], physics=ph).snaps


def _random_loops(physics, n, seed):
    """``n`` loops Gamma -> Gamma_1, H_inf -> H_1, back, from states on the last stable piece (seeded)."""
    from elastocap.statics.solve import curve

    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        g0 = float(10.0 ** rng.uniform(0.3, 3.5))
        last = [p for p in curve(g0, physics.statics).pieces if p.stable][-1]
        lo, hi = sorted((last.h_lo, last.h_hi))
        h0 = float(lo + rng.uniform(0.15, 0.85) * ((3.0 * lo if math.isinf(hi) else hi) - lo))
        g1, h1 = g0 * float(10.0 ** rng.uniform(-0.8, 0.5)), h0 * float(rng.uniform(0.5, 3.0))
        out.append(
            (
                g0,
                h0,
                follow_path(
                    g0, h0, [gamma_to(g1), hinf_to(h1), gamma_to(g0), hinf_to(h0)], physics=physics, start="large"
                ),
            )
        )
    return out


@pytest.mark.parametrize(
    "physics",
    [ADHESIVE[1], Physics(film=0.0, adhesion=1.0), pytest.param(SHEETS[2], marks=pytest.mark.slow)],
    ids=["W=0.1", "W=1", "beta=1e-3,W=0.01,pinned"],
)
def test_random_loops_dissipate_what_their_snaps_lose(physics):
    """Seeded loops: every snap loses energy, the books balance, a loop ends on a stable state of its start."""
    loops = _random_loops(physics, 20 if physics.membrane else 12, seed=17)
    attached = 0
    for g0, h0, pw in loops:
        assert all(s.loss > 0.0 for s in pw.snaps)
        scale = 1.0 + abs(pw.u_initial)
        assert pw.work == pytest.approx(pw.u_final - pw.u_initial + pw.snap_loss, abs=1e-11 * scale)
        if pw.status == "attached":
            attached += 1
            ends = [e.energy for e in _stable(g0, h0, physics)]
            assert min(abs(pw.u_final - u) for u in ends) < 1e-9 * scale
    assert attached >= 0.8 * len(loops)
