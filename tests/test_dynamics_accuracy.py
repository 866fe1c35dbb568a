"""Accuracy of the dynamic force at the edges of parameter space (no wrong number with 'completed').

The force is computed from the deflection (``dynamics.discretization``), so it keeps its digits
where ``H_M - H_inf`` cancels: a barely deformed membrane (Gamma -> 0) or a wide gap (H_inf large).
References: the statics (``elastocap.equilibria``), the rigid limit ``2/H_inf^2`` and a
tolerance-converged run.
"""

import numpy as np
import pytest

import elastocap as ec
from elastocap.dynamics.simulate import MAX_TIME

#: the settled force's error bound in units of the Newton stopping tolerance times rtol
NEWTON_BOUND = 3.0
#: error floor of the comparison itself: mesh error of the discrete equilibrium on the default
#: mesh and the statics' own accuracy (measured 2e-12 at (1, 50), 5e-12 at (1e-6, 5), any rtol)
SETTLED_FLOOR = 1e-11


def newton_tolerance(rtol: float) -> float:
    """The simplified Newton iteration's stopping tolerance in units of the error scale
    ``atol + rtol |d|``, as :mod:`elastocap.dynamics.bdf` sets it: scipy's ``min(0.03, rtol^(1/2))``,
    or a fixed share of the error test's bound (CVODE's ``nlscoef``) where the module has one."""
    from elastocap.dynamics import bdf

    fraction = getattr(bdf, "NEWTON_TOL_FRACTION", None)
    if fraction is not None:
        return fraction / float(np.min(bdf._ERROR_CONST[1 : bdf.MAX_ORDER + 1]))
    return min(0.03, rtol**0.5)


@pytest.mark.parametrize("rtol", [None, 1e-7])
@pytest.mark.parametrize(
    "gamma, hinf",
    [(1e-8, 5.0), (1e-6, 5.0), (1.0, 50.0), (1.0, 200.0), (1.0, 1e4), (1e-8, 1e6), (1.0, 1e6), (1e3, 1e3)],
)
def test_settled_force_equals_the_statics_to_the_newton_tolerance(gamma, hinf, rtol):
    """The settled force is the static one to ``3 newton_tol rtol`` (3e-9 at the default rtol).

    Once settled, the state changes by round-off per step, so the error left is the simplified
    Newton iteration's: it stops when the last increment times the contraction rate is below
    ``newton_tol`` in units of the error scale ``atol + rtol |d|`` (:mod:`elastocap.dynamics.bdf`,
    :func:`newton_tolerance`), i.e. at ``~newton_tol rtol`` relative to the deflection, which is
    the force (``eq:AdhesForce``).  With ``newton_tol = min(0.03, rtol^(1/2))`` the measured
    ``|F/F_static - 1|`` at t = 1e4: at rtol = 1e-6 the largest is 1.15e-9 at (1e-8, 1e6) (the same
    on another x86-64 machine), then 1.6e-10 at (1, 1e6), the others <= 2.7e-11; at rtol = 1e-7 the
    largest is 5.8e-11 at (1, 1e6), the others <= 2.3e-12.  The former claim "to 1e-9" sat on the
    bound itself (1.15e-9 failed it): the claim was wrong, not the dynamics.
    """
    r = ec.simulate(gamma, hinf, 1e4, film=0, rtol=rtol)
    eq = [e for e in ec.equilibria(gamma, hinf) if e.stable][-1]
    assert r.status == "completed"
    rt = r.params["rtol"]
    bound = NEWTON_BOUND * newton_tolerance(rt) * rt + SETTLED_FLOOR
    assert abs(r.force[-1] / eq.force - 1) < bound
    # rigid limit: deformation only adds adhesion, by O(Gamma / H_inf^2) (eq:RigidForce)
    rigid = 2.0 / hinf**2
    assert np.all(r.force[1:] > 0) and r.force[-1] / rigid - 1 > -bound
    assert abs(r.force[-1] / rigid - 1) < 10 * gamma / hinf**2 + bound


def test_default_tolerance_resolves_the_early_transient_to_1e4():
    """Every output t >= 1e-6 of a default run within 1e-4 of the tolerance-converged run."""
    times = np.geomspace(1e-6, 1e-2, 13)
    ref = ec.simulate(1.0, 5.0, 1e-2, times=times, rtol=1e-10, film=0)
    run = ec.simulate(1.0, 5.0, 1e-2, times=times, film=0)
    err = np.abs(run.force[1:] / ref.force[1:] - 1)
    assert err.max() < 1e-4, err
    # and the mesh: the same on twice the cells, against its own reference (mesh-converged to 1e-4)
    fine = ec.simulate(1.0, 5.0, 1e-2, times=times, mesh=640, rtol=1e-10, film=0)
    assert np.abs(fine.force[1:] / ref.force[1:] - 1).max() < 1e-4


def test_a_run_to_max_time_completes_and_the_limit_is_named():
    """Up to MAX_TIME (1e14) the float spacing of t allows steps of 0.2 t*: a settled run and a
    film-supported contacting one (whose slowest relaxation is ~1e7) both reach it."""
    r = ec.simulate(1.0, 5.0, MAX_TIME)
    assert r.status == "completed" and r.t[-1] == MAX_TIME  # identity: the last output is t_end
    assert r.force[-1] == pytest.approx(ec.equilibria(1.0, 5.0)[0].force, rel=1e-4)  # mesh error
    c = ec.simulate(100.0, 5.0, MAX_TIME, mesh=120)
    assert c.status == "completed" and c.t[-1] == MAX_TIME
    with pytest.raises(ValueError, match="t_end"):
        ec.simulate(1.0, 5.0, MAX_TIME * (1 + 1e-15))
    # a continued run ends by MAX_TIME too, and must last longer than the rounding of its start
    with pytest.raises(ValueError, match="t_end.*at most"):
        ec.simulate(1.0, 5.0, 1.0, initial=r)
    short = ec.simulate(1.0, 5.0, 1e6, times=[1e6])
    with pytest.raises(ValueError, match="t_end.*at least"):
        ec.simulate(1.0, 5.0, 1e-7, initial=short)


def test_the_dynamics_refuse_controls_they_cannot_represent():
    """Gamma >= 1e-100 and H_inf <= 1e10 (DYNAMICS_GAMMA_MIN, DYNAMICS_HINF_MAX: measured, the
    Jacobian's entries grow like H_inf^5/Gamma); Gamma = 5e-324 raised ZeroDivisionError."""
    from elastocap.dynamics.simulate import DYNAMICS_GAMMA_MIN, DYNAMICS_HINF_MAX

    for g, h, name in (
        (5e-324, 1.0, "gamma"),
        (1e-101, 1.0, "gamma"),
        (1.0, 1e11, "hinf"),
        (lambda t: 1e-200, 1.0, "gamma"),
    ):
        with pytest.raises(ValueError, match=name):
            ec.simulate(g, h, 1e-7)
    low = ec.simulate(DYNAMICS_GAMMA_MIN, 1.0, 1e-7, mesh=20)
    wide = ec.simulate(1.0, DYNAMICS_HINF_MAX, 1e-7, mesh=20)
    assert low.status == wide.status == "completed"
    assert low.force[-1] > 0 and wide.force[-1] > 0


def test_sharp_model_singularity_is_a_failed_status_naming_the_gap():
    r = ec.simulate(1000.0, 5.0, 1.0, mesh=120, film=0)
    assert r.status == "failed" and "min H" in r.message and "film" in r.message
    assert len(r.t) > 10 and np.all(np.isfinite(r.force)) and np.all(r.h > 0)
