"""Whole-run checks of the bending dynamics (simulate(..., bending=beta)).

References: the static equilibria of solve_bvp (tests/bending_statics_reference.py, cached in
test_dynamics_bending_scheme.STATICS), the membrane's runs (beta -> 0), the runs themselves on
refined meshes (order of convergence), the discrete growth rate against the decay of a run, and
exact invariants (volume, force control's load).  Numbers in the comments were measured with
these tests' settings.
"""

import json
import math

import numpy as np
import pytest
from test_dynamics_bending_scheme import STATICS

from elastocap.dynamics import Mesh, Ramp, discrete_equilibrium, discrete_growth_rate, simulate
from elastocap.dynamics.bending import BendingDiscretization
from elastocap.dynamics.discretization import ControlValues
from elastocap.dynamics.equilibrium import sheet_physics
from elastocap.dynamics.force_control import LoadDiscretization, load_growth_rate
from elastocap.physics import Physics
from elastocap.statics import equilibria


class SheetGuess:
    """A membrane equilibrium lent to a sheet with bending (the discrete equilibrium's first guess)."""

    def __init__(self, eq, bending, edge="clamped", poisson_ratio=0.5):
        self.eq, self.bending, self.edge, self.poisson_ratio = eq, bending, edge, poisson_ratio
        self.physics = Physics(film=0.0, bending=bending, edge=edge, poisson_ratio=poisson_ratio)

    def __getattr__(self, name):
        return getattr(self.eq, name)


def test_run_settles_on_the_static_bending_equilibrium():
    """Gamma = 1, H_inf = 5, beta = 1e-3 from the flat start to t = 1 (160 cells): F, R_M, H_M
    against solve_bvp (measured 9.7e-9 in F; 2.4e-9 on 320 cells: second order)."""
    r_ref, hm_ref, f_ref = STATICS[(1.0, 5.0, 1e-3, "clamped")]
    r = simulate(1.0, 5.0, 1.0, bending=1e-3, film=0, mesh=160)
    assert r.status == "completed" and r.params["bending"] == 1e-3
    assert abs(r.force[-1] / f_ref - 1) < 3e-8
    assert abs(r.r_m[-1] / r_ref - 1) < 3e-8 and abs(r.h_m[-1] / hm_ref - 1) < 3e-8
    assert np.max(np.abs(r.volume_error)) < 1e-14
    assert r.stats["nsteps"] < 400  # measured 266 (the membrane: 290 on 320 cells)
    # the bending sheet holds less than the membrane (statics 0.0806195 at beta = 0)
    assert f_ref < [e for e in equilibria(1.0, 5.0) if e.stable][0].force


def test_pinned_edge_run_settles_on_its_equilibrium():
    r_ref, hm_ref, f_ref = STATICS[(10.0, 5.0, 1e-3, "pinned")]
    r = simulate(10.0, 5.0, 0.1, physics=Physics(film=0.0, bending=1e-3, edge="pinned"), mesh=160)
    assert r.status == "completed" and abs(r.force[-1] / f_ref - 1) < 5e-7


def test_force_converges_at_second_order_in_the_mesh():
    """F(t) on 40, 80, 160 cells (Gamma = 100, H_inf = 5, beta = 1e-4, t <= 1e-3): measured
    orders 2.02 and 2.01 (also on 80/160/320, and at Gamma = 10, beta = 1e-3)."""
    times = [1e-4, 1e-3]
    F = np.array(
        [
            simulate(
                100.0,
                5.0,
                1e-3,
                bending=1e-4,
                film=0,
                mesh=Mesh.graded(n, smooth=True),
                times=times,
                rtol=1e-8,
                atol=1e-12,
            ).force[1:]
            for n in (40, 80, 160)
        ]
    )
    order = np.log2(np.abs(F[0] - F[1]) / np.abs(F[1] - F[2]))
    assert np.all((order > 1.9) & (order < 2.2)), (F, order)


def test_force_converges_to_the_membrane_like_sqrt_beta():
    """beta -> 0 at fixed t (Gamma = 100, H_inf = 5, no touchdown before 1e-2): F_beta/F_0 - 1
    shrinks by sqrt(10) = 3.16 per decade of beta (the clamp and meniscus layers of width
    sqrt(beta)); measured ratios 3.11-3.20 between 1e-6 and 1e-7 for t in [1e-5, 1e-2], the same
    on 320 and 640 cells.  Here 1e-5 -> 1e-6 at t in [1e-4, 1e-3] (ratios 2.98-3.29 measured)."""
    times = np.geomspace(1e-4, 1e-3, 4)
    kw = dict(film=0, times=times, rtol=1e-8, atol=1e-12)
    f0 = simulate(100.0, 5.0, 1e-3, mesh=Mesh.graded(160), **kw).force[1:]
    dev = [
        simulate(100.0, 5.0, 1e-3, bending=b, mesh=Mesh.graded(160, smooth=True), **kw).force[1:] / f0 - 1
        for b in (1e-5, 1e-6)
    ]
    assert np.all(dev[0] > 0) and np.all(dev[1] > 0)  # the sheet's extra stiffness here raises F
    ratio = dev[0] / dev[1]
    assert np.all(np.abs(ratio / math.sqrt(10.0) - 1) < 0.1), ratio


def test_touchdown_through_the_seal_conserves_volume_and_keeps_the_film():
    """Gamma = 1000, H_inf = 5, beta = 1e-4 with the default film: the meniscus seals onto the
    film at t ~ 1e-3 and the run continues; volume to round-off, gaps >= ~eps: at the impact
    (t = 1.2e-3) the meniscus dips to 0.89 eps (the membrane: 1.017 eps) -- the sheet's bending
    presses the film harder than the meniscus suction alone -- then stays above 1.008 eps."""
    eps = Physics().film
    times = np.geomspace(1e-5, 0.05, 40)
    r = simulate(1000.0, 5.0, 0.05, bending=1e-4, times=times)
    assert r.status == "completed"
    assert np.max(np.abs(r.volume_error)) <= 1e-13
    assert min(r.h.min(), r.h_min.min()) > 0.85 * eps
    assert min(r.h[r.t > 2e-3].min(), r.h_min[r.t > 2e-3].min()) > eps
    sealed = r.h_m < 3 * eps
    assert sealed[-1] and 5e-4 < r.t[np.argmax(sealed)] < 2e-3  # the seal (membrane: 0.98e-3)
    assert r.stats["nremesh"] >= 1  # the sealed grading of the bending seal layer


def test_discrete_growth_rate_signs_of_the_bending_equilibria():
    """Gamma = 100, H_inf = 7.5, beta = 1e-4: the stable and the unstable (middle) non-contacting
    equilibria (starting from the membrane's); sigma < 0 < sigma, under gap and force control
    (the dynamic stability check of the bending statics)."""
    eqs = [e for e in equilibria(100.0, 7.5) if not e.contact]
    assert [e.stable for e in eqs] == [True, False]
    sheets = [SheetGuess(e, 1e-4) for e in eqs]
    assert sheet_physics(sheets[0]) == Physics(film=0.0, bending=1e-4)
    s_stable, s_unstable = (discrete_growth_rate(s, 100) for s in sheets)
    assert s_stable < 0 < s_unstable
    # the membrane's rates are near (beta is small)
    m_stable, m_unstable = (discrete_growth_rate(e, 100) for e in eqs)
    assert abs(s_stable / m_stable - 1) < 0.1 and abs(s_unstable / m_unstable - 1) < 0.1
    assert s_stable != m_stable and s_unstable != m_unstable
    # an explicit closure picks the bending counterpart; force control shares the steady state
    assert discrete_growth_rate(sheets[0], 100, closure=BendingDiscretization) == s_stable
    assert discrete_growth_rate(sheets[0], 100, closure=LoadDiscretization) == load_growth_rate(sheets[0], 100)


def test_late_decay_matches_the_discrete_growth_rate():
    """F - F_inf ~ exp(sigma t) with sigma the leading eigenvalue of the linearised bending scheme
    (Gamma = 10, H_inf = 5, beta = 1e-3, 80 cells)."""
    g, h, beta = 10.0, 5.0, 1e-3
    mesh = Mesh.graded(80, smooth=True)
    guess = SheetGuess(equilibria(g, h)[0], beta)
    sigma = discrete_growth_rate(guess, mesh=mesh)
    disc = BendingDiscretization(mesh, g, Physics(film=0.0, bending=beta))
    at = ControlValues(g, h)
    y = discrete_equilibrium(disc, at, disc.state_from_profile(guess.r_m, guess.profile, at))
    f_inf = disc.diagnostics(y, at)["force"]
    r = simulate(g, h, 1e-3, bending=beta, film=0, mesh=mesh, times=np.linspace(2e-4, 1e-3, 60), rtol=1e-10, atol=1e-14)
    dF = np.abs(r.force - f_inf) / f_inf
    ok = (dF < 1e-4) & (dF > 1e-7)
    assert ok.sum() > 5
    rate = np.polyfit(r.t[ok], np.log(dF[ok]), 1)[0]
    assert abs(rate / sigma - 1) < 0.02, (rate, sigma)


def test_force_control_holds_the_equilibrium_and_reports_its_clamp():
    """A settled gap-controlled run continued under its own force as the load: H_inf stays (to
    the solver's tolerance) and F = L exactly; a load ramped up detaches.  (A load *jump* at
    t0 > 0 leaves a meniscus layer stiffer than the float spacing of t0 allows the first step
    to resolve: at 1.5 F the rhs is 1.6e11 on the last cell; ramp the load instead.)"""
    run = simulate(1.0, 5.0, 1e-2, bending=1e-3, film=0, mesh=80)  # settled (sigma ~ -2.7e5)
    load = float(run.force[-1])
    held = simulate(1.0, 5.0, 1.0, initial=run, controls={"load": load})
    assert held.status == "completed" and np.all(held.force == load)
    assert np.max(np.abs(held.hinf / 5.0 - 1)) < 1e-6
    assert held.physics.bending == 1e-3
    pulled = simulate(
        1.0, 5.0, 10.0, initial=run, stop_hinf=6.0, controls={"load": Ramp(load, 100.0 * load, float(run.t[-1]))}
    )
    assert pulled.status == "detached" and pulled.hinf[-1] == pytest.approx(6.0, abs=1e-9)


def test_profile_includes_the_dry_bending_sheet():
    """Result.profile's dry part is the bending sheet with the run's H_M - H_inf and force: it
    reaches H_inf with zero slope at the clamp and joins the wet profile at R_M with the slope of
    the boundary condition (one-sided differences of the sampled profile, O(spacing))."""
    r = simulate(1.0, 5.0, 1e-2, bending=1e-3, film=0, mesh=80)
    R, H = r.profile()
    wet, dry = R <= r.r_m[-1], R >= r.r_m[-1]
    assert H[-1] == pytest.approx(5.0, abs=1e-12)
    rd, hd = R[dry], H[dry]
    slope_m = (hd[1] - hd[0]) / (rd[1] - rd[0])
    assert abs((hd[-1] - hd[-2]) / (rd[-1] - rd[-2])) < 0.02 * slope_m  # clamped: H'(1) = 0
    rw, hw = R[wet], H[wet]
    assert (hw[-1] - hw[-2]) / (rw[-1] - rw[-2]) == pytest.approx(slope_m, rel=0.05)
    assert np.all(np.diff(hd) > 0)


def test_cli_simulate_with_bending(capsys):
    from elastocap.cli import main

    assert (
        main(
            [
                "simulate",
                "--gamma",
                "1",
                "--hinf",
                "5",
                "--t-end",
                "1e-3",
                "--cells",
                "40",
                "--bending",
                "1e-3",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "completed" and out["bending"] == 1e-3
    assert main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-3", "--bending", "1e-11"]) == 2
    assert "bending" in capsys.readouterr().err


@pytest.mark.slow
def test_touchdown_to_late_times():
    """Gamma = 1000, H_inf = 5, beta = 1e-4, default film, to t = 1e4: seal, sealed stage,
    reopening, dimple; completed with |volume error| <= 1e-13 and H >= ~eps at 282 outputs."""
    eps = Physics().film
    r = simulate(1000.0, 5.0, 1e4, bending=1e-4)
    assert r.status == "completed"
    assert np.max(np.abs(r.volume_error)) <= 1e-13
    # the wet cells >= 0.875 eps, the meniscus >= 0.80 eps at the impact (mesh-converged minima)
    assert r.h.min() > 0.85 * eps and r.h_min.min() > 0.75 * eps
    assert r.h_m[-1] > 30 * eps  # reopened
    assert 0.35 < r.force[-1] < 0.37  # membrane: 0.3699


@pytest.mark.slow
def test_force_converges_to_the_membrane_like_sqrt_beta_to_1e7():
    times = np.geomspace(1e-5, 1e-2, 13)
    kw = dict(film=0, times=times, rtol=1e-9, atol=1e-13)
    f0 = simulate(100.0, 5.0, 1e-2, mesh=Mesh.graded(320), **kw).force[1:]
    dev = np.array(
        [
            simulate(100.0, 5.0, 1e-2, bending=b, mesh=Mesh.graded(320, smooth=True), **kw).force[1:] / f0 - 1
            for b in (1e-4, 1e-5, 1e-6, 1e-7)
        ]
    )
    ratio = dev[-2] / dev[-1]
    assert np.all(np.abs(ratio / math.sqrt(10.0) - 1) < 0.05), ratio


def test_stiff_sheet_tends_to_the_rigid_plate():
    """beta >> Gamma: the sheet barely bends, F -> 2/H_inf^2 (eq:RigidForce) with a correction
    ~ Gamma/beta: measured (F/F_rigid - 1) beta/Gamma = 4.69e-4 .. 4.72e-4 for beta/Gamma from 10
    to 1e4 (beta up to BENDING_RANGE's 1e2)."""
    rigid = 2.0 / 25.0
    scaled = []
    for g, b in ((1.0, 10.0), (1.0, 100.0), (0.01, 100.0)):
        r = simulate(g, 5.0, 1.0, bending=b, film=0, mesh=80)
        assert r.status == "completed" and np.max(np.abs(r.volume_error)) < 1e-14
        scaled.append((r.force[-1] / rigid - 1) * b / g)
    assert np.all(np.array(scaled) > 0)
    np.testing.assert_allclose(scaled, scaled[-1], rtol=0.02)


def test_docs_code_blocks_run():
    """Every ```python block of docs/bending.md that runs the dynamics (a simulation or a protocol)
    runs (each in a fresh namespace; the statics blocks: tests/test_statics_bending_limits.py)."""
    import os
    import re

    path = os.path.join(os.path.dirname(__file__), os.pardir, "docs", "bending.md")
    with open(path, encoding="utf-8") as fh:
        blocks = [
            b for b in re.findall(r"```python\n(.*?)```", fh.read(), flags=re.S) if "simulate(" in b or "Protocol(" in b
        ]
    assert len(blocks) == 2
    for code in blocks:
        exec(compile(code, "docs/bending.md", "exec"), {"__name__": "__doc__"})
