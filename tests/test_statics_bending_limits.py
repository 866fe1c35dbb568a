"""Limits of the statics with bending: the clamped plate, the membrane (beta -> 0), the rigid plate."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import iv

from elastocap.statics import equilibria, fold_points
from elastocap.statics.bending import bending_equilibria, bending_fold_points, bending_structure
from elastocap.statics.bending import solution as so


def _loaded_plate(r, beta, q, edge="clamped", nu=0.5):
    """The kernel's solution with the load over the whole disc (``R_M = 1``): ``H(R) - H(1)``."""
    ell = math.sqrt(beta)
    c1 = so.noncontact_terms(1.0, ell, edge, nu)[0]
    coef = (0.0, 0.0, q * c1, 0.0)
    h = so.profile_derivatives(r, 0, ell=ell, r_m=1.0, c=0.0, log_xc=-math.inf, q=q, coef=coef)
    return h - so.profile_derivatives(np.array([1.0]), 0, ell=ell, r_m=1.0, c=0.0, log_xc=-math.inf, q=q, coef=coef)


@pytest.mark.parametrize("beta", [1e-3, 1e-2, 1e-1, 1.0, 10.0])
def test_clamped_plate_with_tension_closed_form(beta):
    """``lap H - beta lap^2 H = q``, ``H'(0) = H'(1) = 0``: ``q (R^2 - 1)/4 - q l (I0(R/l) - I0(1/l)) / (2 I1(1/l))``."""
    r = np.linspace(0.0, 1.0, 101)
    ell = math.sqrt(beta)
    exact = 0.25 * (r * r - 1.0) - ell * (iv(0, r / ell) - iv(0, 1.0 / ell)) / (2.0 * iv(1, 1.0 / ell))
    assert np.allclose(_loaded_plate(r, beta, 1.0), exact, rtol=1e-11, atol=1e-13)


def test_clamped_plate_pure_bending_limit():
    """Large beta: ``-beta lap^2 H = q`` clamped, ``w = p (a^2 - r^2)^2 / (64 B)``: ``beta (H - H(1)) = -q (1-R^2)^2/64``.

    The tension makes a relative correction of order ``1/beta``: the deviation must fall tenfold per decade
    (measured 6.9e-3, 6.9e-4, 6.9e-5 at beta = 10, 100, 1000; at 1e4 round-off of the Bessel forms,
    ~3e-6 of the deflection, is visible, beyond ``BETA_MAX``).
    """
    r = np.linspace(0.0, 0.95, 39)
    plate = -((1.0 - r * r) ** 2) / 64.0
    devs = []
    for beta in (1e1, 1e2, 1e3):
        h = beta * _loaded_plate(r, beta, 1.0)
        devs.append(np.max(np.abs(h - plate)) / np.max(np.abs(plate)))
    assert devs[-1] < 1e-4
    assert devs[0] == pytest.approx(6.9e-3, rel=0.02)
    for a, b in zip(devs, devs[1:]):
        assert 9.5 < a / b < 10.5


@pytest.mark.parametrize("gamma, hinf", [(100.0, 7.0), (10.0, 2.0), (1000.0, 10.0)])
def test_membrane_limit_converges_like_sqrt_beta(gamma, hinf):
    """As ``beta -> 0`` every equilibrium tends to the membrane's, with errors ``~ sqrt(beta)`` (clamp and contact layers)."""
    mem = equilibria(gamma, hinf)
    betas = [1e-9, 1e-8, 1e-7]
    errs = []
    for b in betas:
        eqs = bending_equilibria(gamma, hinf, bending=b)
        assert [e.contact for e in eqs] == [m.contact for m in mem]
        assert [e.stable for e in eqs] == [m.stable for m in mem]
        errs.append(
            [abs(e.force / m.force - 1.0) for e, m in zip(eqs, mem)] + [abs(e.r_m - m.r_m) for e, m in zip(eqs, mem)]
        )
    errs = np.array(errs)
    order = np.diff(np.log(errs), axis=0) / np.diff(np.log(betas))[:, None]
    assert np.all(np.abs(order - 0.5) < 0.01), order
    assert np.all(errs[0] < 1e-4)


def test_fold_heights_tend_to_the_membrane_folds():
    for g in (100.0, 1000.0):
        mem = fold_points(g)
        folds = bending_fold_points(g, bending=1e-9)
        assert [f.kind for f in folds] == [f.kind for f in mem]
        for f, m in zip(folds, mem):
            assert f.hinf == pytest.approx(m.hinf, rel=2e-4)


@pytest.mark.parametrize("gamma", [10.0, 100.0])
def test_rigid_plate_limit(gamma):
    """Large beta: ``F -> 2 / H_inf^2`` (``eq:RigidForce``), the excess falling like ``Gamma / beta``."""
    hinf = 3.0
    excess = []
    for b in (1.0, 10.0, 100.0):
        (e,) = bending_equilibria(gamma, hinf, bending=b)
        excess.append(e.force / (2.0 / hinf**2) - 1.0)
    assert all(x > 0.0 for x in excess)
    assert excess[-1] < 2e-2 * gamma / 100.0
    assert 8.0 < excess[1] / excess[2] < 12.0
    if gamma == 10.0:
        assert excess[1:] == pytest.approx([1.87e-3, 1.87e-4], rel=0.01)
    else:
        assert excess[2] == pytest.approx(1.88e-3, rel=0.01)  # ten times Gamma = 10's at beta = 100


def test_structure_moves_with_beta():
    """With bending the upper fold moves to the onset corner: at Gamma = 100, beta = 1e-2 the contact
    snaps off at the onset itself (an upper corner fold), while at 1e-3 it is a smooth fold on the contacting branch."""
    soft = bending_structure(100.0, bending=1e-3)
    stiff = bending_structure(100.0, bending=1e-2)
    assert [(f.kind, f.corner) for f in soft.folds] == [("lower", False), ("upper", False)]
    assert [(f.kind, f.corner) for f in stiff.folds] == [("lower", False), ("upper", True)]
    assert stiff.folds[-1].hinf == pytest.approx(stiff.onset_hinf, rel=1e-14)


def test_clamp_layer_moves_the_clamp_height_like_sqrt_beta():
    """At fixed ``R_M`` the clamp layer shifts ``H_inf`` by ``-1.51 sqrt(beta)`` (Gamma = 10, R_M = 0.5)."""
    from elastocap.statics import branches as membrane
    from elastocap.statics.bending import branches as bb

    h0 = membrane.noncontact_state(0.5, 10.0)[1]
    coef = [
        (bb.noncontact_state(0.5, 10.0, math.sqrt(b), "clamped", 0.5)[1] - h0) / math.sqrt(b) for b in (1e-10, 1e-8)
    ]
    assert coef[0] == pytest.approx(-1.51, abs=0.01)
    assert coef[1] == pytest.approx(coef[0], abs=0.01)


def test_docs_code_blocks_run():
    import os
    import re

    path = os.path.join(os.path.dirname(__file__), os.pardir, "docs", "bending.md")
    with open(path, encoding="utf-8") as fh:
        blocks = [
            b
            for b in re.findall(r"```python\n(.*?)```", fh.read(), flags=re.S)
            if "simulate(" not in b and "Protocol(" not in b
        ]  # the dynamics': test_dynamics_bending_runs
    assert blocks
    for code in blocks:
        exec(compile(code, "docs/bending.md", "exec"), {"__name__": "__bending_doc__"})
