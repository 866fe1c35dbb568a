"""The adhesive touchdown force agrees across meshes once the mesh follows the adhered edge.

With solid-solid adhesion W the membrane leaves the film at slope sqrt(2 Gamma W), so the edge of
the adhered region is eps / sqrt(2 Gamma W) wide -- 3e-5 of the radius at Gamma = 1000, W = 0.5,
eps = 1e-3.  On the default cells the front advanced one cell at a time and F(1e4) moved by 10-20 %
with the mesh (0.666, 0.727, 0.594 on 320/640/1280 cells at W = 0.5; 0.524, 0.628, 0.562 at
W = 1, eps = 2e-3).  The refinement of :mod:`elastocap.dynamics.edge_remesh` follows the edge
after the reopening; the README ("Known limitations") and ``docs/film.md`` quote these numbers.
"""

import numpy as np
import pytest

import elastocap as ec
from elastocap import Physics
from elastocap.asymptotics import regularised_equilibrium_asymptotic
from elastocap.dynamics import simulate


@pytest.mark.slow
@pytest.mark.parametrize(
    "adhesion, film, forces",
    [(0.5, 1e-3, (0.41136, 0.41128, 0.41116)), (1.0, 2e-3, (0.45405, 0.45396, 0.45387))],
)
def test_the_adhesive_touchdown_force_agrees_across_meshes(adhesion, film, forces):
    """F(1e4) on 320/640/1280 cells agrees to 2.0e-4 (W = 0.5) and 1.8e-4 (W = 1), against
    spreads of 0.13 and 0.10 before.  The differences left (8.2e-5 then 1.2e-4; 9.6e-5 then
    8.8e-5) do not shrink: they come from the sealed stage, whose inner front (the edge of the
    blister, swept from xi = 0.99 to 0.77 for t < 40) is not followed (README, "Known
    limitations"; F(100) = 0.40740, 0.40662, 0.40495 at W = 0.5)."""
    got = [simulate(1000.0, 5.0, 1e4, times=[1e4], film=film, adhesion=adhesion, mesh=n) for n in (320, 640, 1280)]
    assert all(r.status == "completed" for r in got)
    f = np.array([float(r.force[-1]) for r in got])
    assert f == pytest.approx(forces, abs=5e-5)  # the numbers quoted (the integrator's rtol moves them ~1e-5)
    assert np.ptp(f) < 1e-3 * f[-1]  # old code: 0.666, 0.727, 0.594 and 0.524, 0.628, 0.562


@pytest.mark.slow
def test_the_adhesive_end_state_is_the_statics_with_the_same_adhesion_on_the_default_mesh():
    """Gamma = 100, H_inf = 5, W = 0.1, eps = 1e-3 to t = 1e7: the run ends at the regularised
    steady state (asymptotics) and so, up to O(eps), at the statics with W = 0.1.  Before the edge
    was followed the final contact edge stayed in 4e-3-wide cells and the run ended 4.3e-3 low
    (0.9755717) in a steady state pinned on the mesh; now 0.9797989, 1.3e-6 from the asymptotic
    0.9798002, -3.24e-4 from the statics (the asymptotics: -3.22e-4)."""
    model = Physics(film=1e-3, adhesion=0.1)
    r = simulate(100.0, 5.0, 1e7, times=[1e7], physics=model)
    assert r.status == "completed" and np.max(np.abs(r.volume_error)) < 1e-13
    asym = regularised_equilibrium_asymptotic(100.0, 5.0, model)
    assert r.force[-1] == pytest.approx(asym.force, rel=2e-5)
    statics = [e for e in ec.equilibria(100.0, 5.0, adhesion=0.1) if e.contact and e.stable][-1]
    assert abs(r.force[-1] / statics.force - 1) < 0.5 * model.film
