"""The dynamics with a thin film: limits in eps, touchdown, steady state, events and their scaling.

Independent references: the paper's sharp model (``film=0``) and statics, the matched
asymptotics of :mod:`elastocap.asymptotics.film` (an algebraic 3x3 system, no PDE), the neck law
``eq:DimpleScaling`` and exact identities (volume).  Numbers quoted in the comments were measured
with ``benchmarks/film.py`` on the meshes named.
"""

import math

import numpy as np
import pytest

import elastocap as ec
from elastocap.asymptotics import film as af
from elastocap.asymptotics import film_study as fs
from elastocap.dynamics import Mesh, default_mesh, simulate
from elastocap.physics import Physics


# ----------------------------------------------------------------------------- film -> 0
def test_force_converges_to_the_sharp_model_at_the_eighth_power():
    """Without touchdown the film only adds Pi = 2 eps^8/H^9: dF ~ eps^8 (ratio 2^8 per halving).

    Gamma = 10, H_inf = 2.5 to t = 10 (the neck is at H_min = 0.017, far above eps); 80 cells,
    t >= 1: max|dF/F| = 7.4e-7 (eps 4e-3) and 2.9e-9 (2e-3), ratio 256.0.  The integrator's noise
    floor (the sharp run against tenfold tighter tolerances, t >= 1) is 1.8e-10 at rtol = 1e-10,
    atol = 1e-11, 16x below dev(2e-3); at rtol = 1e-9 with the default atol it is 1.5e-7 and the
    ratio held only because the film and sharp runs happened to take the same steps.
    """
    kw = dict(mesh=80, rtol=1e-10, atol=1e-11)
    sharp = simulate(10.0, 2.5, 10.0, film=0, **kw)
    dev = [fs.max_relative_deviation(simulate(10.0, 2.5, 10.0, film=e, **kw), sharp, t_min=1.0) for e in (4e-3, 2e-3)]
    assert 1e-8 < dev[0] < 1e-5
    assert dev[0] / dev[1] == pytest.approx(2.0**8, rel=0.15)


def test_film_far_from_the_plate_changes_nothing():
    """Gamma = 1, H_inf = 5: (eps/H)^8 ~ 1e-30 -- the runs agree to round-off."""
    a = simulate(1.0, 5.0, 1.0, film=0, mesh=40)
    b = simulate(1.0, 5.0, 1.0, film=1e-3, mesh=40)
    assert fs.max_relative_deviation(b, a) < 1e-11  # two step sequences: round-off, measured 4.4e-13


# ----------------------------------------------------------------------------- touchdown
@pytest.fixture(scope="module")
def touchdown():
    """Gamma = 1000, H_inf = 5 through the meniscus seal (the sharp model fails at t ~ 1e-3)."""
    return simulate(1000.0, 5.0, 0.05, film=1e-3, mesh=160)


def test_touchdown_completes_conserves_volume_and_keeps_the_film(touchdown):
    r, eps = touchdown, 1e-3
    assert r.status == "completed"
    assert np.max(np.abs(r.volume_error)) < 1e-14  # measured 2.2e-16
    # the seal: the meniscus comes down onto the film at the sharp model's seal time
    assert 8e-4 < fs.seal_time(r) < 1.2e-3
    # H >= eps: a sealed meniscus sits at H_M > eps (sealed_meniscus_height) and the film under
    # its suction 2/H_M is (H_M/eps)^(1/9) eps > eps; measured min H/eps = 1.0174 on meshes
    # resolving the meniscus, 1.06 on this one
    assert min(r.h.min(), r.h_min.min()) > 1.0 * eps


def test_sealed_meniscus_height_and_ring_law():
    """On a mesh resolving the meniscus edge layer (last cells 1e-5 wide) H_M follows the first
    integral of :func:`sealed_meniscus_height` (measured within 0.6 % to t = 1), and the ring of
    film next to it obeys U l = Q l / H_M with the flat-film flux while it is quasi-steady
    (measured 0.97-1.01 of it for t < 0.1; up to 1.24 at t = 1 as the ring widens)."""
    g, h, eps = 1000.0, 5.0, 1e-3
    mesh = Mesh.graded(320, refinement=1350.0, width=2e-3, neck=default_mesh(g, h).spec["neck"])
    model = Physics(film=eps)
    r = simulate(g, h, 1.0, physics=model, mesh=mesh, times=np.geomspace(3e-3, 1.0, 16))
    assert r.status == "completed"
    for k in range(1, len(r.t)):
        pred = af.sealed_meniscus_height(g, h, r.r_m[k], model)
        assert r.h_m[k] == pytest.approx(pred, rel=0.01)
    for k in np.nonzero((r.t > 4e-3) & (r.t < 0.1))[0]:
        ring = fs.meniscus_ring(r, int(k))
        law = af.ring_flux(ring.h_m, model) / ring.h_m
        assert ring.speed * ring.width == pytest.approx(law, rel=0.1)


# ----------------------------------------------------------------------------- steady state
def test_steady_state_matches_matched_asymptotics():
    """The discrete steady state (Newton, Richardson over 160/320 cells) equals the leading-order
    asymptotic equilibrium: measured 0.37327698 both (the sharp statics: 0.37343662)."""
    model = Physics(film=1e-3)
    f = [fs.regularised_steady_state(1000.0, 5.0, model, n).force for n in (160, 320)]
    extrapolated = fs.richardson(*f)
    asym = af.regularised_equilibrium_asymptotic(1000.0, 5.0, model)
    sharp = [e for e in ec.equilibria(1000.0, 5.0) if e.contact and e.stable][-1]
    assert extrapolated == pytest.approx(asym.force, rel=1e-6)
    assert abs(asym.force - sharp.force) > 100 * abs(extrapolated - asym.force)


@pytest.mark.parametrize("adhesion,exponent", [(0.0, 8.0 / 9.0), (0.1, 1.0)])
def test_steady_state_converges_to_the_statics_at_the_predicted_rate(adhesion, exponent):
    """F(eps) - F_statics ~ eps^(8/9) without adhesion (film (2 eps^8/P_s)^(1/9) thick), ~ eps
    with it (film at the energy minimum)."""
    sharp = [e for e in ec.equilibria(100.0, 5.0, adhesion=adhesion) if e.contact and e.stable][-1]
    epss = np.array([4e-4, 2e-4, 1e-4])
    d = [
        af.regularised_equilibrium_asymptotic(100.0, 5.0, Physics(film=e, adhesion=adhesion)).force - sharp.force
        for e in epss
    ]
    assert np.all(np.array(d) < 0)
    np.testing.assert_allclose(fs.local_exponents(epss, d), exponent, atol=0.01)


@pytest.mark.parametrize("adhesion", [0.0, 0.01, 0.1])
def test_asymptotic_residuals_reduce_to_the_statics(adhesion):
    """At eps = 0 the three residuals are the sharp statics with adhesion W (an independent
    check of the adhesive contacting branch)."""
    for g, h in ((100.0, 5.0), (1000.0, 5.0), (10.0, 2.5)):
        eq = [e for e in ec.equilibria(g, h, adhesion=adhesion) if e.contact and e.stable][-1]
        res = af.film_residuals((eq.r_m, eq.h_m, eq.c), g, h, Physics(film=0.0, adhesion=adhesion))
        assert np.max(np.abs(res)) < 1e-11


def test_adhesive_steady_state_is_the_statics_with_the_same_adhesion():
    """Gamma = 100, H_inf = 5, W = 0.01, eps = 1e-3: the regularised steady state is the statics
    with W = 0.01 up to O(eps), and its eps-correction is the matched asymptotics' one."""
    model = Physics(film=1e-3, adhesion=0.01)
    steady = fs.regularised_steady_state(100.0, 5.0, model, 320).force
    statics = [e for e in ec.equilibria(100.0, 5.0, adhesion=0.01) if e.contact and e.stable][-1]
    asym = af.regularised_equilibrium_asymptotic(100.0, 5.0, model)
    assert abs(steady / statics.force - 1) < 1.0 * model.film  # measured -4.7e-4
    # the asymptotic correction, including the edge layer's curvature term K (-1.9 % of h_f):
    # measured agreement 1.1e-7 (without K: 7.6e-6)
    assert steady == pytest.approx(asym.force, rel=1e-6)


# ----------------------------------------------------------------------------- contact time
@pytest.fixture(scope="module")
def dimple_runs():
    """Gamma = 10, H_inf = 2.5: the sharp run and eps = 1e-3 to t = 1e4 (160 cells)."""
    times = np.geomspace(1e-2, 1e4, 121)
    sharp = simulate(10.0, 2.5, 1e4, film=0, mesh=160, times=times)
    film = simulate(10.0, 2.5, 1e4, film=1e-3, mesh=160, times=times)
    return sharp, film


def test_neck_reaches_the_film_when_the_sharp_neck_law_says(dimple_runs):
    """t_c (H_min = 2 h_f): the film run, the sharp run and (hmin_coef/(2 h_f))^2 of
    eq:DimpleScaling agree (measured 91.3, 91.1, 84.4): the film does not act before."""
    sharp, film = dimple_runs
    model = Physics(film=1e-3)
    t_c = fs.contact_time(film)
    level = 2.0 * model.contact.film_thickness(fs.equilibrium_suction(film))
    assert t_c == pytest.approx(fs.crossing_time(sharp.t, sharp.h_min, level, falling=True), rel=0.01)
    assert t_c == pytest.approx(af.contact_time_prediction(10.0, 2.5, model).t_film, rel=0.15)


def test_dimple_drains_in_finite_time_to_the_regularised_steady_state(dimple_runs):
    """With a film the dimple drains completely (measured t_d = 1820; the sharp dimple still
    holds H(0) = 6e-3 at t = 1e4), and the run ends at the regularised steady state."""
    sharp, film = dimple_runs
    t_d = fs.drain_time(film)
    assert 1e3 < t_d < 3e3 and sharp.h_center[-1] > 2e-3
    steady = fs.regularised_steady_state(10.0, 2.5, Physics(film=1e-3), start=film)
    assert steady.start == "run"
    assert film.force[-1] == pytest.approx(steady.force, rel=1e-8)
    asym = af.regularised_equilibrium_asymptotic(10.0, 2.5, Physics(film=1e-3))
    assert film.force[-1] == pytest.approx(asym.force, rel=2e-5)  # 160-cell error: 8e-6


# ----------------------------------------------------------------------------- helpers
def test_crossing_time_interpolates_in_log_time():
    t = np.array([1.0, 10.0, 100.0])
    y = np.array([1.0, 1e-1, 1e-2])  # y = 1/t
    assert fs.crossing_time(t, y, 0.03, falling=True) == pytest.approx(1 / 0.03, rel=1e-12)
    assert math.isnan(fs.crossing_time(t, y, 1e-3, falling=True))
    assert fs.crossing_time(t, 1 / y, 50.0, after=20.0) == pytest.approx(50.0, rel=1e-12)


def test_reopening_radius_and_meniscus_law_limits():
    r_open, f_open = af.reopening_radius(1000.0, 5.0)
    assert 5.0 / (r_open * abs(math.log(r_open))) == pytest.approx(math.sqrt(4000.0), rel=1e-12)
    assert f_open == pytest.approx(2 * math.pi * 5.0 / (1000.0 * abs(math.log(r_open))), rel=1e-14)
    model = Physics(film=1e-6)
    # small dry slope s: H_M/eps - 1 -> (3/8) s/sqrt(2 Gamma); near R_open the meniscus lifts off
    s = 5.0 / (0.4 * abs(math.log(0.4)))
    u = af.sealed_meniscus_height(1e8, 5.0, 0.4, model) / 1e-6
    assert u - 1 == pytest.approx(3 / 8 * s / math.sqrt(2e8), rel=0.01)
    u = [af.sealed_meniscus_height(1000.0, 5.0, f * r_open, model) / 1e-6 for f in (0.9, 0.99, 0.999)]
    assert 1 < u[0] < u[1] < u[2] and u[2] > 20
    # W = 0 ring flux: closed form 3 eps^(8/3) H_M^(-2/3)
    m = Physics(film=1e-3)
    assert af.ring_flux(1.2e-3, m) == pytest.approx(3e-6 * 1.2 ** (-2 / 3), rel=1e-9)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="film"):
        fs.regularised_steady_state(100.0, 5.0, Physics(film=0.0))
    with pytest.raises(ValueError, match="`physics` must be an elastocap.Physics"):
        fs.regularised_steady_state(100.0, 5.0, 1e-3)
    with pytest.raises(ValueError, match="r_m"):
        af.sealed_meniscus_height(100.0, 5.0, 1.2, Physics(film=1e-3))
    with pytest.raises(ValueError, match="adhesion"):
        af.contact_time_prediction(10.0, 2.5, Physics(film=1e-3, adhesion=0.1))
    sharp = simulate(1.0, 5.0, 1e-3, film=0, mesh=20)
    with pytest.raises(ValueError, match="film"):
        fs.seal_time(sharp)


# ----------------------------------------------------------------------------- slow checks
#: a film's deviation from the sharp model is compared only above this multiple of the noise floor
NOISE_MARGIN = 30.0


@pytest.mark.slow
def test_force_converges_to_the_sharp_model_before_contact_at_gamma_100():
    """Gamma = 100, H_inf = 5 to t = 300 (t_c = 317 for eps = 2e-3): dF ~ eps^8, so the deviations
    at t >= 30 fall by (sqrt 2)^8 = 16 per step eps -> eps / sqrt 2.

    The deviations are compared only where they stand NOISE_MARGIN above the integrator's noise
    floor, measured in the test as the change of the sharp run when both tolerances shrink tenfold.
    That floor is set by atol (rtol alone does not lower it): at rtol = 1e-9 and the default atol
    it is 1.3e-8 at t >= 1, above dev(eps = 1e-3) = 8.9e-9 and dev(5e-4) = 3.5e-11 (which is why
    the ratios came out [239.7, 0.29] instead of 256); at rtol = 1e-10, atol = 1e-11 it is
    7e-11.  Measured devs at t = 300: 2.25e-6, 1.41e-7, 8.86e-9, 5.5e-10 for eps = 2e-3 / 2^(k/2).
    """
    kw = dict(mesh=160, rtol=1e-10, atol=1e-11)
    sharp = simulate(100.0, 5.0, 300.0, film=0, **kw)
    finer = simulate(100.0, 5.0, 300.0, film=0, mesh=160, rtol=1e-11, atol=1e-12)
    noise = fs.max_relative_deviation(sharp, finer, t_min=1.0)
    films = 2e-3 / np.sqrt(2.0) ** np.arange(4)
    dev = np.array(
        [fs.max_relative_deviation(simulate(100.0, 5.0, 300.0, film=e, **kw), sharp, t_min=30.0) for e in films]
    )
    above = dev > NOISE_MARGIN * noise
    assert np.all(above[:3]), (dev, noise)  # at least two ratios above the floor
    ratios = dev[above][:-1] / dev[above][1:]
    np.testing.assert_allclose(ratios, np.sqrt(2.0) ** 8, rtol=0.05)


@pytest.mark.slow
def test_contact_time_scales_as_eps_to_minus_sixteen_ninths():
    """Gamma = 100, H_inf = 5: t_c = 1080, 3701, 12700 for eps = 1e-3, 5e-4, 2.5e-4
    (ratios 3.43 = 2^(16/9)), within 3 % of (hmin_coef/(2 h_f))^2."""
    t_c = []
    for eps in (1e-3, 5e-4):
        r = simulate(100.0, 5.0, 1e4, film=eps, mesh=160)
        t_c.append(fs.contact_time(r))
        assert t_c[-1] == pytest.approx(af.contact_time_prediction(100.0, 5.0, Physics(film=eps)).t_film, rel=0.05)
    assert t_c[1] / t_c[0] == pytest.approx(2.0 ** (16 / 9), rel=0.03)


@pytest.mark.slow
def test_dimple_drain_time_scaling():
    """After contact the dimple leaks through a film ~h_f thick: t_d ~ eps^-k.  The volume left at
    contact (~h_f^(1/2)) through a ring of fixed length (flux ~eps^(8/3)) gives k = 20/9
    (ratio 4.66); measured ratios 4.36-4.55 at Gamma = 10, 4.04-4.44 at Gamma = 100 (k = 2.1)."""
    t_d = [fs.drain_time(simulate(10.0, 2.5, 3e4, film=eps, mesh=160)) for eps in (1e-3, 5e-4)]
    ratio = t_d[1] / t_d[0]
    assert 2.0 ** (16 / 9) < ratio < 2.0 ** (20 / 9) * 1.05  # 3.43 < 4.48 < 4.89


@pytest.mark.slow
def test_touchdown_end_state_and_seal_reopening():
    """Gamma = 1000, H_inf = 5, eps = 1e-3 on a meniscus-resolving mesh: the seal reopens where
    the sealed-meniscus law gives H_M = 10 eps (R_M = 0.9105), and the force then levels off at
    F_open = 0.3646 (measured 0.3610 at t = 100; the statics' 0.3734 is reached only as the
    dimple drains).  The sealed stage lasts ~28 (27.8, 43.6, 64.3, 87.1 for eps = 1e-3 ...
    1.25e-4)."""
    g, h, eps = 1000.0, 5.0, 1e-3
    model = Physics(film=eps)
    mesh = Mesh.graded(320, refinement=1350.0, width=2e-3, neck=default_mesh(g, h).spec["neck"])
    r = simulate(g, h, 100.0, physics=model, mesh=mesh)
    assert r.status == "completed" and np.max(np.abs(r.volume_error)) < 1e-14
    t_open = fs.reopen_time(r)
    assert 20.0 < t_open < 40.0
    r_at = float(np.interp(t_open, r.t, r.r_m))
    # radius where the law's H_M reaches 10 eps
    lo, hi = 0.85, af.reopening_radius(g, h)[0]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if af.sealed_meniscus_height(g, h, mid, model) < 10 * eps else (lo, mid)
    assert r_at == pytest.approx(0.5 * (lo + hi), rel=5e-3)
    assert r.force[-1] == pytest.approx(af.reopening_radius(g, h)[1], rel=0.015)


def test_default_mesh_resolves_the_sealed_stage():
    """The solver regrades the meniscus once it seals (``remesh.seal_mesh``) and back once it
    reopens: on the default meshes the sealed stage then lasts as long as on a mesh graded for
    it from the start (27.8 at Gamma = 1000, H_inf = 5, eps = 1e-3; measured 27.1 and 27.8 on
    160 and 320 cells, against 38 and 96 with the default grading kept throughout)."""
    from elastocap.dynamics.remesh import SEAL_REFINEMENT

    g, h = 1000.0, 5.0
    coarse = simulate(g, h, 1e4, film=1e-3, mesh=160)
    fine = simulate(g, h, 100.0, film=1e-3, mesh=320)
    for r in (coarse, fine):
        assert r.status == "completed" and np.max(np.abs(r.volume_error)) < 1e-14
        assert fs.reopen_time(r) == pytest.approx(27.8, rel=0.05)
    # the force while sealed is the same on both meshes (without the regrading: 0.119 vs 0.089)
    f10 = [float(np.interp(10.0, r.t, r.force)) for r in (coarse, fine)]
    assert f10[0] == pytest.approx(f10[1], rel=0.04)
    # once reopened the default grading is back (its cells serve the neck), and the end state is
    # that of the 320- and 640-cell runs (0.369853, 0.369883; statics 0.373437)
    assert coarse.stats["nremesh"] >= 2 and coarse.mesh.spec["refinement"] < SEAL_REFINEMENT
    assert coarse.force[-1] == pytest.approx(0.36985, rel=1e-3)


def test_default_run_completes_at_the_largest_deformability():
    """Gamma = 1e5 from the flat start with no option given (H_inf = 30 has one stable
    contacting equilibrium): the sharp model seals there; with the default film the run
    completes, keeps the gap above the film (measured min H = 1.016 eps) and the volume."""
    from elastocap.contact import DEFAULT_FILM

    r = simulate(1e5, 30.0, 10.0)
    assert [e.contact for e in ec.equilibria(1e5, 30.0) if e.stable] == [True]
    assert r.status == "completed" and np.max(np.abs(r.volume_error)) < 1e-13
    assert 0.9 * DEFAULT_FILM < r.h_min.min() < 3.0 * DEFAULT_FILM  # it touched down, on the film
    sharp = simulate(1e5, 30.0, 10.0, film=0)
    assert sharp.status == "failed"


def test_film_page_examples_run(capsys):
    """Every ```python block of docs/film.md runs and prints what its comments say."""
    import os
    import re

    page = os.path.join(os.path.dirname(__file__), os.pardir, "docs", "film.md")
    blocks = re.findall(r"```python\n(.*?)```", open(page, encoding="utf-8").read(), flags=re.S)
    assert blocks
    for i, code in enumerate(blocks):
        exec(compile(code, f"docs/film.md[block {i}]", "exec"), {"__name__": "__film__"})
    out = capsys.readouterr().out.split("\n")
    assert float(out[0]) == pytest.approx(0.373277, abs=1e-6)
    assert "0.9174" in out[1] and "0.3645" in out[1]
    assert float(out[2]) == pytest.approx(1100, rel=0.01)


@pytest.mark.slow
def test_adhesive_run_ends_at_the_statics_with_the_same_adhesion():
    """Gamma = 100, H_inf = 5, W = 0.01, eps = 2e-3: the neck reaches the film sooner than
    without adhesion (measured t_c = 130 against 317), the trapped pocket drains (t_d = 3.1e5)
    and the run ends at the statics with W = 0.01 up to O(eps) (measured -9.4e-4), i.e. at the
    regularised steady state of the asymptotics (measured within 1e-6)."""
    model = Physics(film=2e-3, adhesion=0.01)
    r = simulate(100.0, 5.0, 1e6, physics=model, mesh=160)
    assert r.status == "completed" and np.max(np.abs(r.volume_error)) < 1e-14
    assert fs.contact_time(r) < 0.6 * af.contact_time_prediction(100.0, 5.0, Physics(film=2e-3)).t_film
    assert fs.drain_time(r) < 1e6
    statics = [e for e in ec.equilibria(100.0, 5.0, adhesion=0.01) if e.contact and e.stable][-1]
    assert abs(r.force[-1] / statics.force - 1) < 1.0 * model.film
    asym = af.regularised_equilibrium_asymptotic(100.0, 5.0, model)
    assert r.force[-1] == pytest.approx(asym.force, rel=1e-5)
    assert fs.regularised_steady_state(100.0, 5.0, model, start=r).start == "run"


@pytest.mark.slow
def test_sealed_stage_lasts_longer_for_thinner_films_but_not_like_a_film_flux():
    """The seal's duration does not converge as eps -> 0, nor does it scale like a flux through
    the film (eps^-2 or eps^-(8/3): ratios 4, 6.35): measured 27.8 and 43.6 (ratio 1.57) for
    eps = 1e-3 and 5e-4 on meshes whose last cells are eps/90 wide."""
    t_open = []
    for eps in (1e-3, 5e-4):
        mesh = Mesh.graded(
            320, refinement=1350.0 * 1e-3 / eps, width=2 * eps, neck=default_mesh(1000.0, 5.0).spec["neck"]
        )
        t_open.append(fs.reopen_time(simulate(1000.0, 5.0, 60.0, film=eps, mesh=mesh)))
    assert 20.0 < t_open[0] < 40.0
    assert 1.2 < t_open[1] / t_open[0] < 2.0


@pytest.mark.slow
def test_adhesive_touchdown_newton_matrix_in_the_frame_of_the_step_start():
    """Gamma = 1000, H_inf = 5, W = 1, eps = 2e-3 to t = 1e4 (the hardest point of
    ``benchmarks/dynamics_map.py``): with the Newton matrix in the frame of the step's start
    (``solver.FRAME_FROM_STEP_START``) the simplified Newton iteration fails in < 8 % of the steps
    (the exact Jacobian at the prediction: 17 %, 4347 in 25750 steps, most of them in the sealed
    stage t = 1e3..2.5e3), and the force at t = 10, 1e3, 1e4 agrees with a run at rtol = 1e-8,
    atol = 1e-9 to 1e-4 (measured 2.7e-5, 5.6e-5, 1.2e-5; 9e-7 at t = 1e3 before the mesh followed
    the adhered edge, whose moves come at slightly different times at another tolerance)."""
    times = [10.0, 1e3, 1e4]
    run = simulate(1000.0, 5.0, 1e4, times=times, film=2e-3, adhesion=1.0)
    ref = simulate(1000.0, 5.0, 1e4, times=times, film=2e-3, adhesion=1.0, rtol=1e-8, atol=1e-9)
    assert run.status == ref.status == "completed"
    assert run.stats["nnewton_failures"] < 0.08 * run.stats["nsteps"]
    np.testing.assert_allclose(run.force[1:], ref.force[1:], rtol=1e-4)
