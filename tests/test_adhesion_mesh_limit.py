"""The adhesive touchdown converges with the mesh once the mesh follows the adhered edge.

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
    [(0.5, 1e-3, (0.40697, 0.41044, 0.41102)), (1.0, 2e-3, (0.45308, 0.45370, 0.45378))],
)
def test_the_adhesive_touchdown_force_converges_with_the_mesh(adhesion, film, forces):
    """F(1e4) on 320/640/1280 cells: differences 3.5e-3, 5.7e-4 (ratio 6.1) at W = 0.5 and
    6.2e-4, 8.5e-5 (ratio 7.2) at W = 1 -- an observed order of 2.6-2.9."""
    got = [simulate(1000.0, 5.0, 1e4, times=[1e4], film=film, adhesion=adhesion, mesh=n) for n in (320, 640, 1280)]
    assert all(r.status == "completed" for r in got)
    f = [float(r.force[-1]) for r in got]
    assert f == pytest.approx(forces, abs=2e-4)  # the numbers quoted (the integrator's rtol moves them ~1e-5)
    d1, d2 = f[1] - f[0], f[2] - f[1]
    assert abs(d2) < 0.25 * abs(d1)  # converging at better than first order (old code: 0.061 then -0.133)
    assert abs(d2) < 2e-3 * f[2]  # 1280 against 640 cells: 1.4e-3, 1.9e-4 relative


@pytest.mark.slow
def test_the_adhesive_end_state_is_the_statics_with_the_same_adhesion_on_the_default_mesh():
    """Gamma = 100, H_inf = 5, W = 0.1, eps = 1e-3 to t = 1e7: the run ends at the regularised
    steady state (asymptotics) and so, up to O(eps), at the statics with W = 0.1.  Before the edge
    was followed the final contact edge stayed in 4e-3-wide cells and the run ended 4.3e-3 low
    (0.9755717) in a steady state pinned on the mesh; now 0.9797942, 6e-6 from the asymptotic
    0.9798002, -3.3e-4 from the statics (the asymptotics: -3.2e-4)."""
    model = Physics(film=1e-3, adhesion=0.1)
    r = simulate(100.0, 5.0, 1e7, times=[1e7], physics=model)
    assert r.status == "completed" and np.max(np.abs(r.volume_error)) < 1e-13
    asym = regularised_equilibrium_asymptotic(100.0, 5.0, model)
    assert r.force[-1] == pytest.approx(asym.force, rel=2e-5)
    statics = [e for e in ec.equilibria(100.0, 5.0, adhesion=0.1) if e.contact and e.stable][-1]
    assert abs(r.force[-1] / statics.force - 1) < 0.5 * model.film
