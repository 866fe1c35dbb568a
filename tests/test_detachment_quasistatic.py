"""Quasi-static work of separation: checks against quadrature, limits and the paper."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from elastocap.detachment import (
    follow_path,
    gamma_to,
    hinf_to,
    optimal_detachment,
    peel_contact_loss,
    peel_then_yank,
    yank,
)
from elastocap.statics import equilibria, flooding_height, fold_points

G0, H0 = 100.0, 5.0


def _stable(g, h, which):
    st = [e for e in equilibria(g, h) if e.stable]
    return st[0] if which == "small" else st[-1]


def _upper(g):
    return next(f for f in fold_points(g) if f.kind == "upper")


def _lower(g):
    return next(f for f in fold_points(g) if f.kind == "lower")


def test_yank_work_equals_quadrature_of_force():
    """W from eq:QSEnergy energies equals int F dH_inf (eq:Wadh) on the followed branch, split at the snap."""
    y = yank(G0, H0)
    h_snap = _upper(G0).hinf
    assert len(y.path.snaps) == 1
    assert y.path.snaps[0].hinf == pytest.approx(h_snap, rel=1e-14)
    before, _ = quad(lambda h: _stable(G0, h, "large").force, H0, h_snap, epsabs=0, epsrel=1e-11, limit=200)
    after, _ = quad(lambda h: _stable(G0, h, "small").force, h_snap, math.inf, epsabs=0, epsrel=1e-11, limit=200)
    assert y.parts["before_snap"] == pytest.approx(before, rel=1e-6)
    assert y.parts["after_snap"] == pytest.approx(after, rel=1e-6)
    assert y.work == pytest.approx(before + after, rel=1e-6)
    assert y.parts["lost_in_snap"] > 0.0


def test_energy_tends_to_zero_like_rigid_tail():
    """U -> 0 as H_inf -> inf with U ~ -2/H_inf, the exact limit used for the final pull."""
    errs = []
    for h in (1e2, 1e3, 1e4):
        u = _stable(G0, h, "small").energy
        errs.append(abs(u * h + 2.0))
    assert errs[0] > errs[1] > errs[2]
    assert errs[-1] < 1e-3


def _dirichlet(eq):
    """int_0^1 R H'^2 dR by quadrature of the analytic slope."""
    pts = [p for p in (eq.c, eq.r_m) if 0 < p < 1]
    val, _ = quad(lambda r: r * float(eq.slope(r)) ** 2, 0.0, 1.0, points=pts, epsabs=0, epsrel=1e-12, limit=200)
    return val


def test_peel_segment_energy_equals_envelope_quadrature():
    """Along Gamma at fixed H_inf, dU/dGamma = -(pi/Gamma^2) int R H'^2 dR (envelope theorem)."""
    g1 = 20.0
    pw = follow_path(G0, H0, [gamma_to(g1)])
    gc = peel_contact_loss(G0, H0).gamma
    assert len(pw.snaps) == 1 and pw.snaps[0].gamma == pytest.approx(gc, rel=1e-12)

    def dudg(g, which):
        return -math.pi / g**2 * _dirichlet(_stable(g, H0, which))

    before, _ = quad(lambda g: dudg(g, "large"), G0, gc, epsabs=0, epsrel=1e-10, limit=100)
    after, _ = quad(lambda g: dudg(g, "small"), gc, g1, epsabs=0, epsrel=1e-10, limit=100)
    assert pw.parts["before_snap"] == pytest.approx(before, rel=1e-6)
    assert pw.parts["after_snap"] == pytest.approx(after, rel=1e-6)
    assert before > 0.0  # raising the tension costs energy


def test_closed_loop_without_snap_costs_nothing():
    pw = follow_path(G0, H0, [gamma_to(60.0), hinf_to(4.0), gamma_to(G0), hinf_to(H0)])
    assert not pw.snaps
    assert all(p.contact_start and p.contact_end for p in pw.pieces)
    assert abs(pw.work) < 1e-12


def test_hysteresis_loop_work_equals_snap_losses():
    """Up through the upper fold and back down through the lower fold: W = total dissipation > 0."""
    pw = follow_path(G0, H0, [hinf_to(9.0), hinf_to(H0)])
    assert [s.fold for s in pw.snaps] == ["upper", "lower"]
    assert pw.snaps[0].hinf == pytest.approx(_upper(G0).hinf, rel=1e-14)
    assert pw.snaps[1].hinf == pytest.approx(_lower(G0).hinf, rel=1e-14)
    assert pw.snaps[0].contact_before and not pw.snaps[0].contact_after
    assert pw.u_final == pytest.approx(pw.u_initial, abs=1e-13)
    assert pw.work == pytest.approx(pw.snap_loss, rel=1e-10)
    assert all(s.loss > 0 for s in pw.snaps)


def test_raising_gamma_snaps_into_contact_at_lower_fold_curve():
    pw = follow_path(20.0, H0, [gamma_to(G0)], start="small")
    assert len(pw.snaps) == 1
    s = pw.snaps[0]
    assert s.fold == "lower" and not s.contact_before and s.contact_after
    assert _lower(s.gamma).hinf == pytest.approx(H0, rel=1e-12)
    assert pw.pieces[-1].contact_end


def test_flooding_is_a_status_with_partial_work():
    pw = follow_path(G0, H0, [hinf_to(1.0)])
    assert pw.status == "flooded"
    assert pw.pieces and pw.pieces[-1].hinf_end == pytest.approx(flooding_height(G0), rel=1e-8)
    assert pw.work < 0.0  # pushing the plates together releases energy


def test_peeling_to_contact_loss_beats_yanking_and_work_decreases_until_then():
    loss = peel_contact_loss(G0, H0)
    assert loss.kind == "fold"
    assert _upper(loss.gamma).hinf == pytest.approx(H0, rel=1e-12)
    dgc = G0 - loss.gamma
    w_yank = yank(G0, H0).work
    ws = [peel_then_yank(G0, H0, f * dgc, yank_work=w_yank).work for f in (0.25, 0.5, 0.75, 1.0 + 1e-6)]
    assert all(a > b for a, b in zip([w_yank] + ws, ws))
    beyond = peel_then_yank(G0, H0, 0.5 * (dgc + G0), yank_work=w_yank)
    assert beyond.work == pytest.approx(ws[-1], rel=1e-9)  # no further gain once out of contact


def test_optimum_at_contact_loss_point_elsewhere_and_near_cusp():
    opt = optimal_detachment(1000.0, 20.0)
    assert opt.contact_loss.kind == "fold" and opt.plateau
    assert opt.delta_gamma == pytest.approx(1000.0 - opt.contact_loss.gamma, rel=1e-6)
    assert 0.0 < opt.saving_vs_yank < 0.1
    # near the cusp the upper fold is non-contacting: contact is lost continuously, and the
    # pull stops snapping only once Gamma is below the cusp, where the plateau starts
    from elastocap.statics.regime import cusp

    near = optimal_detachment(12.0, 2.0)
    assert near.contact_loss.kind == "onset"
    # the snap loss vanishes smoothly at the cusp, so the edge is where it drops below 1e-10 W
    assert 12.0 - near.delta_gamma == pytest.approx(cusp()["gamma"], abs=1e-3)
    assert near.work == pytest.approx(-follow_path(12.0, 2.0, [hinf_to(3.0)]).u_initial, rel=1e-9)
    assert near.path.snap_loss <= 1e-9 * near.work  # at most a vanishing snap just above the cusp


def test_optimum_at_contact_loss_point_and_paper_saving():
    opt = optimal_detachment(G0, H0)
    dgc = G0 - opt.contact_loss.gamma
    assert opt.plateau
    assert opt.delta_gamma == pytest.approx(dgc, rel=1e-6)
    # paper: 'typically in the region of 5-10 %'; here 4.98 %
    print(f"saving at Gamma=100, H_inf=5: {100 * opt.saving_vs_yank:.3f} %")
    assert 0.04 < opt.saving_vs_yank < 0.10
    scan = np.array(opt.scan)
    assert opt.work <= scan[:, 1].min() * (1 + 1e-9)
    d = opt.as_dict()
    assert {"work", "parts", "strategy", "saving_vs_yank"} <= set(d)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: peel_then_yank(G0, H0, G0), "delta_gamma"),
        (lambda: peel_then_yank(G0, H0, -1.0), "delta_gamma"),
        (lambda: yank(G0, 10.0), "hinf"),  # non-contacting start
        (lambda: yank(-1.0, H0), "gamma"),
        (lambda: optimal_detachment(G0, 1.0), "hinf"),  # flooded
        (lambda: follow_path(G0, H0, [hinf_to(math.inf), gamma_to(5.0)]), "segments"),
        (lambda: gamma_to(0.0), "gamma"),
    ],
)
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        call()
