"""The contact model: disjoining pressure, film energy and its link to the adhesion energy."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from elastocap.contact import SHARP, ContactModel


@pytest.mark.parametrize("w", [0.0, 1e-3, 0.1, 1.0, 10.0, 300.0])
def test_energy_depth_is_the_adhesion_energy(w):
    m = ContactModel(film=1e-3, adhesion=w)
    res = minimize_scalar(
        lambda lh: m.film_energy(math.exp(lh)),
        bounds=(math.log(1e-4), math.log(1e-1)),
        method="bounded",
        options={"xatol": 1e-12},
    )
    h0 = math.exp(res.x)
    depth = quad(m.disjoining_pressure, h0, np.inf, epsabs=0, epsrel=1e-12)[0]
    if w == 0.0:
        assert depth > 0 and abs(depth) < 1e-12  # purely repulsive: no minimum at finite H
    else:
        assert depth == pytest.approx(-w, rel=1e-9)
        assert m.film_energy(h0) == pytest.approx(-w, rel=1e-9)


@pytest.mark.parametrize("w", [0.0, 0.3, 5.0])
def test_contact_pressure_and_slope(w):
    m = ContactModel(film=2e-3, adhesion=w)
    assert m.disjoining_pressure(2e-3) == pytest.approx(2.0 / 2e-3, rel=1e-13)
    h = np.geomspace(1e-3, 1e-1, 7)
    d = 1e-6 * h
    fd = (m.disjoining_pressure(h + d) - m.disjoining_pressure(h - d)) / (2 * d)
    np.testing.assert_allclose(m.disjoining_slope(h), fd, rtol=1e-7, atol=1e-9)
    # complex step through the kernel (the dynamics differentiate it that way)
    cs = m.disjoining_pressure(h + 1e-30j).imag / 1e-30
    np.testing.assert_allclose(cs, m.disjoining_slope(h), rtol=1e-13)


@pytest.mark.parametrize("w", [0.0, 0.3, 5.0])
def test_film_thickness_balances_the_suction(w):
    m = ContactModel(film=1e-3, adhesion=w)
    for ps in (0.5, 20.0, 1e3):
        hf = m.film_thickness(ps)
        assert m.disjoining_pressure(hf) == pytest.approx(ps, rel=1e-10)
        assert m.disjoining_slope(hf) < 0  # the stable (repulsive) side


def test_sharp_model_is_zero_and_validation():
    assert SHARP.sharp and SHARP.disjoining_pressure(0.1) == 0.0 and SHARP.film_energy(0.1) == 0.0
    assert ContactModel(0, 0) == SHARP and hash(ContactModel(0.0, 0.0)) == hash(SHARP)
    for bad in (-1.0, math.nan, math.inf, "x", None):
        with pytest.raises(ValueError, match="film"):
            ContactModel(film=bad)
        with pytest.raises(ValueError, match="adhesion"):
            ContactModel(adhesion=bad)
