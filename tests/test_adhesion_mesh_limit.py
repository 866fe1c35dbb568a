"""A limitation the README states: the adhesive touchdown of a membrane is not mesh-converged.

With solid-solid adhesion W the membrane leaves the film at slope sqrt(2 Gamma W), so the edge of
the adhered region is eps / sqrt(2 Gamma W) wide -- 3e-5 of the radius at Gamma = 1000, W = 0.5,
eps = 1e-3 -- against cells of ~6e-4 there: the front advances one cell at a time and the force
at a given time depends on the mesh by several per cent (README, "Known limitations").  The test
keeps the README's numbers honest; it is to be replaced by a convergence test once the mesh
follows that edge.
"""

import pytest

from elastocap.dynamics import simulate


@pytest.mark.slow
@pytest.mark.parametrize(
    "adhesion, film, forces",
    [(0.5, 1e-3, (0.666, 0.727, 0.594)), (1.0, 2e-3, (0.524, 0.628, 0.562))],
)
def test_the_adhesive_touchdown_force_moves_with_the_mesh(adhesion, film, forces):
    got = [simulate(1000.0, 5.0, 1e4, times=[1e4], film=film, adhesion=adhesion, mesh=n) for n in (320, 640, 1280)]
    assert all(r.status == "completed" for r in got)
    f = [float(r.force[-1]) for r in got]
    assert f == pytest.approx(forces, abs=6e-3)  # the README's three digits (the integrator's rtol moves them < 1e-4)
    assert abs(f[1] / f[0] - 1) > 0.05 and abs(f[2] / f[1] - 1) > 0.05  # not converging
