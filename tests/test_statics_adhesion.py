"""Statics with solid-solid adhesion W: equations, force, energy, virtual work, structure, stability."""

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reduced_energy import energy_contact, gradient_and_hessian
from scipy.integrate import quad

import elastocap as ec
from elastocap.contact import ContactModel
from elastocap.physics import PAPER, Physics
from elastocap.statics import branches as br
from elastocap.statics.structure import GAMMA_CORNER, structure

# (Gamma, H_inf, W): a lower corner (Gamma < 16.28), five equilibria after an upper corner,
# strong adhesion, an island below Gamma = 8/pi^2, large Gamma
POINTS = [
    (5.0, 1.9, 1.0),
    (5.0, 1.88, 1.0),
    (100.0, 8.25, 0.01),
    (100.0, 8.3, 0.01),
    (100.0, 8.1, 1.0),
    (100.0, 5.0, 0.3),
    (1e4, 50.0, 0.01),
    (1e4, 100.0, 10.0),
    (0.5, 0.64, 1.0),
    (16.0, 3.44, 0.1),
    (1e3, 20.0, 1e-3),
    (1.0, 0.75, 1.0),
    (30.0, 4.0, 3.0),
]


def adhesive_points():
    for g, h, w in POINTS:
        for e in ec.equilibria(g, h, adhesion=w):
            yield e


def decimal_residuals(e):
    """Residuals of the generalised eq:ContactCondition, eq:ContactGrad, eq:ContactVol, in 50-digit arithmetic."""
    getcontext().prec = 50
    g, h, r, hm, c = (Decimal(x) for x in (e.gamma, e.hinf, e.r_m, e.h_m, e.c))
    sig = (2 * g * Decimal(e.adhesion)).sqrt()
    lc = (c / r).ln()
    cond = g / (2 * hm) * (r * r - c * c + 2 * c * c * lc) - sig * c * lc
    grad = hm - (g / hm * (r * r - c * c) + sig * c) * r.ln()
    vol = Decimal(math.pi) * g / hm * ((r**4 - c**4) / 4 + c * c * r * r * lc) + Decimal(math.pi) * sig * c * (
        -r * r * lc - (r * r - c * c) / 2
    )
    return float((hm - cond) / hm), float((h - grad) / h), float(1 - vol)


def test_generalised_equations_hold_to_1e_10():
    kinds = set()
    for e in adhesive_points():
        kinds.add((e.contact, e.stable))
        if e.contact:
            assert max(abs(x) for x in decimal_residuals(e)) < 1e-10, e
        assert 0.0 < e.r_m < 1.0 and e.c < e.r_m
    assert kinds == {(True, True), (True, False), (False, True), (False, False)}


def test_volume_one_by_quadrature_profile_continuous_and_positive():
    r_fine = np.linspace(0.0, 1.0, 4001)
    for e in adhesive_points():
        vol = 2 * math.pi * quad(lambda r: r * e.profile(r), e.c, e.r_m, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
        assert vol == pytest.approx(1.0, abs=1e-10)
        assert e.profile(e.r_m) == pytest.approx(e.h_m, rel=1e-12)
        assert e.profile(1.0) == pytest.approx(e.hinf, rel=1e-12)
        assert np.all(e.profile(r_fine) >= 0.0)
        d = 1e-7
        left = (e.profile(e.r_m) - e.profile(e.r_m - d)) / d
        right = (e.profile(e.r_m + d) - e.profile(e.r_m)) / d
        assert left == pytest.approx(right, rel=1e-4)


def test_contact_edge_slope_is_young_dupre():
    """H'(C+) = sqrt(2 Gamma W), measured on the profile by a one-sided Richardson difference."""
    n = 0
    for e in adhesive_points():
        if not e.contact:
            continue
        d = 1e-6 * e.c
        d1 = (e.profile(e.c + d) - e.profile(e.c)) / d
        d2 = (e.profile(e.c + 2 * d) - e.profile(e.c)) / (2 * d)
        assert 2 * d1 - d2 == pytest.approx(math.sqrt(2 * e.gamma * e.adhesion), rel=1e-6)
        assert e.contact_slope == math.sqrt(2 * e.gamma * e.adhesion)
        n += 1
    assert n >= 10


def test_two_force_formulas_agree():
    """Pressure over the wet annulus plus the contact-line pull equals the dry-membrane tension."""
    for e in adhesive_points():
        sigma = math.sqrt(2 * e.gamma * e.adhesion) if e.contact else 0.0
        pressure_line = 2 * math.pi * (e.r_m**2 - e.c**2) / e.h_m + 2 * math.pi * e.c * sigma / e.gamma
        dry = 2 * math.pi / e.gamma * (e.h_m - e.hinf) / math.log(e.r_m)
        clamp = 2 * math.pi / e.gamma * float(e.slope(1.0))  # the clamp's pull, T h'(L) per length
        assert e.force == pytest.approx(pressure_line, rel=1e-12)
        assert pressure_line == pytest.approx(dry, rel=1e-9)
        assert clamp == pytest.approx(e.force, rel=1e-12)


def test_energy_matches_quadrature_with_the_adhesion_term():
    for e in adhesive_points():
        pts = [p for p in (e.c, e.r_m) if p > 0]
        integral = quad(
            lambda r: r * float(e.slope(r)) ** 2, 0.0, 1.0, points=pts, epsabs=1e-13, epsrel=1e-12, limit=400
        )[0]
        u = math.pi * integral / e.gamma - 2 * math.pi * e.r_m**2 - math.pi * e.adhesion * e.c**2
        assert e.energy == pytest.approx(u, rel=1e-8, abs=1e-10)


@pytest.mark.parametrize(
    "gamma,hinf,w", [(100.0, 8.25, 0.01), (5.0, 1.95, 1.0), (1e4, 100.0, 10.0), (0.5, 0.64, 1.0), (16.0, 3.44, 0.1)]
)
def test_virtual_work_with_adhesion_on_every_branch(gamma, hinf, w):
    """dU/dH_inf = F on every branch, stable or not, to 1e-6 (central differences)."""
    h = 1e-6 * hinf
    here, up, down = (ec.equilibria(gamma, x, adhesion=w) for x in (hinf, hinf + h, hinf - h))
    assert len(here) == len(up) == len(down)
    for e, eu, ed in zip(here, up, down):
        assert (e.contact, e.stable) == (eu.contact, eu.stable) == (ed.contact, ed.stable)
        assert (eu.energy - ed.energy) / (2 * h) == pytest.approx(e.force, rel=1e-6)
    if (gamma, hinf, w) == (100.0, 8.25, 0.01):
        assert [(e.contact, e.stable) for e in here] == [
            (False, True),
            (True, False),
            (True, False),
            (False, False),
            (True, True),
        ]


def test_stability_is_the_morse_index_of_the_reduced_energy():
    """The reduced energy (minimised over the shape, tests/reduced_energy.py) is stationary at every
    equilibrium -- the Laplace and Young-Dupre conditions are its natural conditions -- and the
    equilibrium is labelled stable exactly when its Hessian has no negative eigenvalue."""
    indices = set()
    for e in adhesive_points():
        grad, eig, _ = gradient_and_hessian(e)
        assert np.max(np.abs(grad)) < 1e-5 * max(1.0, np.max(np.abs(eig)))
        assert np.min(np.abs(eig)) > 1e-4 * np.max(np.abs(eig)), "too close to a fold to judge"
        n = int(np.sum(eig < 0.0))
        assert (n == 0) == e.stable, (e, eig)
        indices.add(n)
    assert indices == {0, 1, 2}  # the small contact after an upper corner has two unstable modes


def test_tau_family_energy_is_stationary_at_the_young_dupre_radius():
    """Along the constrained states of prescribed contact radius (slope tau free), dE/dC = (pi C/Gamma)
    (tau^2 - 2 Gamma W): the reduced energy is stationary in C exactly where tau = sqrt(2 Gamma W)."""
    e = [x for x in ec.equilibria(100.0, 5.0, adhesion=0.3) if x.contact][0]
    for dc in (1e-3, -1e-3):
        c = e.c * (1 + dc)
        r = e.r_m
        h = 1e-6 * c
        de = (energy_contact(r, c + h, e.gamma, e.hinf, 0.3)[0] - energy_contact(r, c - h, e.gamma, e.hinf, 0.3)[0]) / (
            2 * h
        )
        tau = energy_contact(r, c, e.gamma, e.hinf, 0.3)[1]
        assert de == pytest.approx(math.pi * c / e.gamma * (tau**2 - 2 * e.gamma * 0.3), rel=1e-5, abs=1e-9)
    assert energy_contact(e.r_m, e.c, e.gamma, e.hinf, 0.3)[1] == pytest.approx(math.sqrt(60.0), rel=1e-9)


@pytest.mark.parametrize("gamma,hinf", [(100.0, 5.0), (100.0, 8.0), (5.0, 1.5), (1e4, 30.0), (1.0, 5.0)])
def test_w_to_zero_is_continuous(gamma, hinf):
    """Away from the onset corner the states converge to the sharp ones like sqrt(W) (sigma ~ sqrt(W))."""
    sharp = ec.equilibria(gamma, hinf)
    errs = []
    for w in (1e-4, 1e-6, 1e-8, 1e-10):
        eqs = ec.equilibria(gamma, hinf, adhesion=w)
        assert [(e.contact, e.stable) for e in eqs] == [(e.contact, e.stable) for e in sharp]
        errs.append(
            max(max(abs(a.force - b.force) / b.force, abs(a.r_m - b.r_m), abs(a.c - b.c)) for a, b in zip(eqs, sharp))
        )
    ratios = [a / b for a, b in zip(errs, errs[1:]) if b > 0]
    assert all(5.0 < q < 20.0 for q in ratios)  # a factor 10 per factor 100 in W
    assert errs[-1] < 1e-4


def test_physics_object_is_the_shorthand_and_zero_adhesion_is_the_paper():
    """``physics=Physics(adhesion=W)`` is ``adhesion=W`` (the film does not enter the statics), W = 0 is
    the paper, and anything but a real number W >= 0 is refused naming `adhesion` (a ContactModel
    passed as the adhesion too: the physics travels under one name)."""
    a = ec.equilibria(100.0, 8.3, physics=Physics(film=1e-3, adhesion=0.01))
    b = ec.equilibria(100.0, 8.3, adhesion=0.01)
    assert a == b and len(a) == 3
    assert (
        ec.equilibria(100.0, 8.3, physics=Physics())
        == ec.equilibria(100.0, 8.3)
        == ec.equilibria(100.0, 8.3, physics=PAPER)
    )
    assert ec.equilibria(100.0, 8.3, adhesion=0.01) != ec.equilibria(100.0, 8.3)
    for bad in (-1.0, math.nan, math.inf, "0.1", True, ContactModel(adhesion=0.01)):
        with pytest.raises(ValueError, match="`adhesion`"):
            ec.equilibria(100.0, 8.3, adhesion=bad)
    with pytest.raises(ValueError, match="`physics`"):
        ec.equilibria(100.0, 8.3, physics=ContactModel(adhesion=0.01))


def test_onset_corner_kind_changes_at_8e3_over_pi2():
    """H_inf leaves the onset point like sigma R_on (1 + 2 log R_on)(-s log s): a lower corner below
    Gamma = 8 e^3/pi^2 = 16.2807, none (or an upper one) above, for every W > 0."""
    assert GAMMA_CORNER == pytest.approx(16.280723, rel=1e-7)
    for w in (1e-3, 1.0):
        on = ec.statics.onset_curve([2.0, 10.0, 16.0, 16.5, 20.0, 100.0, 1e4], adhesion=w)
        assert list(on.kind[:3]) == ["lower corner"] * 3
        assert "lower corner" not in list(on.kind[3:])
        assert "upper corner" in list(on.kind[3:])
    assert set(ec.statics.onset_curve([2.0, 100.0]).kind) == {"continuous"}
    # the asymptotic slope of H_inf(s) at the onset, including the next-order (1/log s) correction
    g, w = 5.0, 1.0
    sig, r_on = math.sqrt(2 * g * w), br.onset_radius(g)
    ratios = [
        br.adhesive_contact_dhinf(br.contact_logit(s), g, sig)
        / (s * (1 - s))
        / (-sig * r_on * (1 + 2 * math.log(r_on)) * (math.log(s) + 1))
        for s in (1e-6, 1e-9, 1e-12)
    ]
    assert all(abs(a - 1) > abs(b - 1) for a, b in zip(ratios, ratios[1:]))
    assert abs(ratios[-1] - 1) < 0.05


def test_onset_corner_is_a_cusp_of_the_force_curve():
    """Both branches reach the corner with the same dF/dH_inf = -4 pi / (Gamma (1 + 2 log R_on))."""
    for g in (5.0, 100.0):
        r_on = br.onset_radius(g)
        slope = -4 * math.pi / (g * (1 + 2 * math.log(r_on)))
        nc = br.noncontact_dforce(r_on, g) / br.noncontact_dhinf(r_on, g)
        assert nc == pytest.approx(slope, rel=1e-9)


def test_folds_closer_than_round_off_keep_the_stability_of_their_neighbours():
    """Just below Gamma_corner the upper non-contacting fold nears the lower corner, just above it
    a lower fold at s ~ 1e-11 follows the upper corner: the stretch between the two folds is too
    flat in H_inf to compare forces on.  The labels of every piece are those the resolved
    neighbours continue (the pair cancels), equilibria never fails there, and the states of a
    point in the band pass the Morse-index check."""
    below = [(False, True), (False, False), (False, True), (True, False), (True, True)]
    above = [(False, True), (False, False), (True, False), (True, False), (True, True)]
    allowed = (below, below[:2] + below[3:], above[:3] + above[4:], above)
    offsets = np.geomspace(1e-9, 1e-3, 13)
    gammas = np.concatenate([GAMMA_CORNER * (1 - offsets), GAMMA_CORNER * (1 + offsets), np.linspace(17.2, 17.7, 41)])
    for w in (0.01, 1.0):
        for g in gammas:
            labels = [(p.branch == "contact", p.stable) for p in structure(float(g), w).pieces]
            assert labels in allowed, (g, w, labels)
            assert ec.equilibria(float(g), 3.5, adhesion=w)
    for e in ec.equilibria(17.4, 3.58, adhesion=0.01):  # a lower fold at s = 2.6e-11 after the corner
        grad, eig, _ = gradient_and_hessian(e)
        assert (int(np.sum(eig < 0.0)) == 0) == e.stable


def test_island_just_below_8_over_pi2_starts_at_its_flooding_crossing():
    """Just below Gamma = 8/pi^2 the contacting branch leaves the onset point at R_on > 1 and
    crosses R_M = 1 at s < 1e-12, before the first sample of the branch: the island's unstable
    piece still starts there (flooded), and its states are found."""
    for w in (0.01, 1.0):
        for d in (1e-12, 1e-10, 1e-8, 1e-6):
            g = 8 / math.pi**2 * (1 - d)
            pieces = structure(g, w).pieces
            assert [(p.branch, p.stable, p.p_lo_open, p.p_hi_open) for p in pieces] == [
                ("non-contact", True, False, True),
                ("contact", False, True, False),
                ("contact", True, False, True),
            ]
            unstable = pieces[1]
            h = 0.5 * (unstable.h_lo + unstable.h_hi)
            eqs = ec.equilibria(g, h, adhesion=w)
            assert [(e.contact, e.stable) for e in eqs if e.contact] == [(True, False), (True, True)]
            assert all(e.r_m < 1.0 for e in eqs)


def test_adhesion_makes_contact_possible_below_8_over_pi2():
    """Gamma = 0.5 < 8/pi^2: no contact without adhesion; with W = 1 an island of contacting states,
    flooded at both ends, with a stable and an unstable part."""
    assert not any(e.contact for h in np.linspace(0.55, 0.7, 16) for e in ec.equilibria(0.5, float(h)))
    pieces = [p for p in structure(0.5, 1.0).pieces if p.branch == "contact"]
    assert len(pieces) == 2 and pieces[0].p_lo_open and pieces[1].p_hi_open
    assert [p.stable for p in pieces] == [False, True]
    eqs = ec.equilibria(0.5, 0.64, adhesion=1.0)
    assert sorted((e.contact, e.stable) for e in eqs) == [(False, True), (True, False), (True, True)]


def test_folds_are_exact_extrema_with_adhesion():
    for g, w in [(100.0, 0.01), (5.0, 1.0), (1e4, 10.0), (16.0, 0.1), (0.5, 1.0)]:
        folds = ec.fold_points(g, adhesion=w)
        sig = math.sqrt(2 * g * w)
        for f in folds:
            if f.corner:
                assert f.c == 0.0 and f.hinf == pytest.approx(ec.contact_onset_height(g), rel=1e-12)
                continue
            p = f.parameter
            assert (
                abs(br.adhesive_contact_dhinf(p, g, sig) if f.branch == "contact" else br.noncontact_dhinf(p, g)) < 1e-7
            )
            for d in (1e-4, -1e-4):
                q = p * (1 + d)
                h = br.adhesive_contact_state(q, g, sig)[3] if f.branch == "contact" else br.noncontact_state(q, g)[1]
                assert (h < f.hinf) == (f.kind == "upper")


def _count(params, r_m, hinf_of, target, state):
    """Sign changes of H_inf - target between neighbours inside the clamp; where the curve
    crosses R_M = 1 the flooded end is located by bisection and the inside part counted."""
    inside = r_m < 1.0
    f = hinf_of - target
    n = int(np.count_nonzero((f[:-1] * f[1:] < 0) & inside[:-1] & inside[1:]))
    for i in np.flatnonzero(inside[:-1] != inside[1:]):
        a, b = params[i], params[i + 1]
        for _ in range(200):
            m = 0.5 * (a + b)
            a, b = (m, b) if (state(m)[0] < 1.0) == inside[i] else (a, m)
        p_in = params[i] if inside[i] else params[i + 1]
        n += (state(p_in)[1] - target) * (state(0.5 * (a + b))[1] - target) < 0
    return n


def _brute_count(g, hinf, w, n=100_001):
    """Equilibria counted by sign changes of the explicit H_inf on dense grids (R_M < 1 only)."""
    sig = math.sqrt(2 * g * w)
    r_on = br.onset_radius(g)
    r = np.linspace(0.0, min(1.0, r_on), n)[1:] * (1 - 1e-15)

    def nc(x):
        return x, br.noncontact_state(x, g)[1]

    count = _count(r, r, br.noncontact_state(r, g)[1], hinf, nc)
    if r_on >= 1.0:  # the non-contacting branch floods at R_M = 1 exactly
        count += (br.noncontact_state(r[-1], g)[1] - hinf) * (br.noncontact_state(1.0, g)[1] - hinf) < 0

    def contact(q):
        out = br.adhesive_contact_state(q, g, sig)
        return out[0], out[3]

    q = np.linspace(math.log(1e-12), -math.log(1e-12), n)
    rm, hs = contact(q)
    return count + _count(q, rm, hs, hinf, contact)


@settings(max_examples=40, deadline=None)
@given(
    lg=st.floats(-0.5, 4.5),
    lw=st.floats(-4, 1.5),
    which=st.integers(0, 9),
    off=st.floats(-3, -0.5),
    sign=st.sampled_from([-1.0, 1.0]),
)
def test_no_root_missed_next_to_every_fold_against_dense_scan(lg, lw, which, off, sign):
    g, w = 10**lg, 10**lw
    marks = [f.hinf for f in ec.fold_points(g, adhesion=w)] + [ec.flooding_height(g, adhesion=w)]
    h = marks[which % len(marks)] * (1 + sign * 10**off)
    assert len(ec.equilibria(g, h, adhesion=w)) == _brute_count(g, h, w)


def test_regime_map_agrees_with_equilibria_with_adhesion():
    gs = np.geomspace(0.3, 1e4, 14)
    hs = np.geomspace(0.4, 200, 23)
    ds = ec.regime_map(gs, hs, adhesion=0.05)
    assert ds.attrs["adhesion"] == 0.05
    for i, g in enumerate(gs):
        for j, h in enumerate(hs):
            eqs = ec.equilibria(float(g), float(h), adhesion=0.05)
            assert int(ds.n_total[i, j]) == len(eqs)
            assert int(ds.n_contact[i, j]) == sum(e.contact for e in eqs)
            assert int(ds.n_stable[i, j]) == sum(e.stable for e in eqs)
    five = ec.regime_map([100.0], [8.25], adhesion=0.01)  # the band after an upper corner
    assert int(five.n_total[0, 0]) == 5 and int(five.n_stable[0, 0]) == 2
    assert ec.statics.classify(100.0, 8.25, adhesion=0.01) == "5 (3 C + 2 NC)"


def test_fold_curves_and_branch_tables_with_adhesion():
    fc = ec.statics.fold_curves(1e4, 40, adhesion=0.01)
    assert set(fc.fold) == {"lower", "upper"} and fc.corner.any()
    for _, row in fc.sample(10, random_state=1).iterrows():
        f = [x for x in ec.fold_points(row.gamma, adhesion=0.01) if x.kind == row.fold][row["rank"]]
        assert f.hinf == row.hinf
    df = ec.branch_table(100.0, hinf_max=20.0, n=300, adhesion=0.01)
    assert df.fold.sum() == 4  # lower (non-contact), upper corner, lower and upper on the contact branch
    for _, row in df.sample(30, random_state=2).iterrows():
        eqs = ec.equilibria(100.0, row.hinf, adhesion=0.01)
        assert any(abs(e.force - row.force) < 1e-9 * row.force for e in eqs)


def test_sharp_regime_outputs_keep_their_columns():
    fc = ec.statics.fold_curves(1e3, 30)
    assert list(fc.columns) == ["fold", "rank", "gamma", "hinf", "r_m", "h_m", "c", "branch", "corner"]
    assert (fc["rank"] == 0).all() and not fc.corner.any()


def test_fold_of_vocabulary():
    lower, upper = ec.fold_of(100, "lower"), ec.fold_of(100, "upper")
    assert (lower.kind, upper.kind) == ("lower", "upper") and lower.hinf < upper.hinf
    with pytest.warns(DeprecationWarning, match="use 'upper'"):
        assert ec.fold_of(100, "max") == upper
    with pytest.raises(ValueError, match="'lower' or 'upper'"):
        ec.fold_of(100, "top")
    assert ec.fold_of(5.0, "lower") is None  # below the cusp, without adhesion
    assert ec.fold_of(5.0, "lower", adhesion=1.0).corner  # with it, the onset corner
