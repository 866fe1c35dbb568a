"""The peeling laws of elastocap.asymptotics.peeling (Lister, Peng & Neufeld 2013) and the front
measurement used to compare the sealed stage with them (benchmarks/bending_dynamics.py)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from elastocap.asymptotics.peeling import (
    bending_peeling_speed,
    bending_tip_constant,
    peeling_front,
    pulling_peeling_speed,
)


def test_bending_tip_constant_is_lister_peng_neufelds():
    """K of the bending tip (eta ~ K z^2/2 behind): 1.35 in Lister, Peng & Neufeld (PRL 2013);
    measured 1.35046 on the default extent 80."""
    assert bending_tip_constant() == pytest.approx(1.3505, abs=1e-4)


@pytest.mark.slow
def test_bending_tip_constant_converges_in_the_extent():
    """1.35019, 1.35033, 1.35043, 1.35046 for extents 30, 40, 60, 80 (differences ~1/extent^2)."""
    k = [bending_tip_constant(e) for e in (30.0, 40.0, 60.0, 80.0)]
    d = np.abs(np.diff(k))
    assert np.all(np.diff(k) > 0) and d[-1] < d[0] / 3


def test_laws_scale_as_derived():
    """U ~ (beta/Gamma) h_f^(1/2) kappa^(5/2); pulling is bending with kappa = theta/sqrt(beta)."""
    u = bending_peeling_speed(1e-4, 1e3, 1e-3, 200.0)
    assert bending_peeling_speed(2e-4, 1e3, 1e-3, 200.0) == pytest.approx(2 * u, rel=1e-14)
    assert bending_peeling_speed(1e-4, 1e3, 4e-3, 200.0) == pytest.approx(2 * u, rel=1e-14)
    assert bending_peeling_speed(1e-4, 1e3, 1e-3, 400.0) == pytest.approx(2**2.5 * u, rel=1e-14)
    theta = 200.0 * math.sqrt(1e-4)
    assert pulling_peeling_speed(1e-4, 1e3, 1e-3, theta) == pytest.approx(u, rel=1e-14)


def test_peeling_front_of_a_blister_on_a_film():
    """A quadratic blister edge H = h_f + kappa (R_f - R)^2/2 meeting a film h_f: the front where
    H = 2 h_f, the film, the curvature and the slope come back."""
    eps, h_f, kappa, r_edge, r_m = 1e-3, 1.1e-3, 150.0, 0.7, 0.85
    xi = np.linspace(0.0, 1.0, 4001)[:-1]
    R = xi * r_m
    H = np.where(R < r_edge, h_f + 0.5 * kappa * (r_edge - R) ** 2, h_f)
    res = SimpleNamespace(params={"film": eps}, h=H[None, :], nodes=xi[None, :], r_m=np.array([r_m]))
    front = peeling_front(res, 0)
    assert front.radius == pytest.approx(r_edge - math.sqrt(2 * h_f / kappa), abs=1e-4)
    assert front.film == pytest.approx(h_f, rel=1e-12)
    assert front.curvature == pytest.approx(kappa, rel=1e-6)
    assert front.slope == pytest.approx(kappa * r_edge, rel=1e-3)
    assert front.tip == pytest.approx(math.sqrt(bending_tip_constant() * h_f / kappa), rel=1e-6)
    # no film ring (a dry-looking state far above the film): no front
    res.h = (H + 1.0)[None, :]
    assert peeling_front(res, 0) is None
