"""The curve structure and the equilibria of one point of the sheet with bending, compiled.

:func:`structure_arrays` is :func:`.structure.structure` (the sampled runs of both branches, the
flooding crossings, the folds refined by Brent's bounded minimisation, the mode count across each
fold) and :func:`solve_point` is :func:`.solve.find_bending_equilibria`, step for step, on the
compiled closed forms of :mod:`.kernel_forms`: the same equilibria bit for bit (the tests check
it), at the cost of their arithmetic.  The sample positions (which depend on the sample counts of
:mod:`.structure`) come in as arrays computed there.

Arrays
------
``pieces`` rows: ``branch`` (0 non-contacting, 1 contacting), ``p_lo, p_hi, h_lo, h_hi, modes,
lo_open, hi_open, first node, node count``; the nodes of a piece (its ends and interior samples,
the bracket points of its roots) are ``node_p, node_h, node_w`` from its first node on (``node_h``
of the first node is the piece's ``h_lo``, ``inf`` at the small-drop end).  ``folds`` rows:
``branch, parameter, kind`` (0 lower, 1 upper), ``corner, hinf, r_m, h_m, c``.  ``info``: ``r_on``
(NaN: none), ``h_on``, ``flood_hinf``, the numbers of pieces, nodes and folds, and a status (0:
done; 1: a step where the Python path raises -- it then answers).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..._numba_cache import recover_damaged_entries
from . import kernel_forms as kf

__all__ = ["structure_arrays", "solve_point", "solve_points", "ROW"]

NONCONTACT, CONTACT = 0, 1
LOWER, UPPER = 0, 1
#: params: ROUNDOFF, MODE_PROBE, FD_STEP, FOLD_XTOL of :mod:`.structure`; ONSET_TIE of :mod:`.solve`
ROUNDOFF, MODE_PROBE, FD_STEP, FOLD_XTOL, ONSET_TIE = range(5)
#: columns of the rows of :func:`solve_point`
ROW = (
    "branch",
    "parameter",
    "hinf",
    "r_m",
    "h_m",
    "c",
    "force",
    "modes",
    "energy",
    "pressure",
    "A",
    "B",
    "c_coef",
    "d",
    "log_contact_ratio",
    "contact_line_force",
    "width",
)

_jit = njit(cache=True, error_model="numpy")


@_jit
def _hinf(branch, x, ctx):
    if branch == NONCONTACT:
        return kf.noncontact_state(x, ctx)[1]
    return kf.hinf_width(x, ctx)[0]


@_jit
def _hinf_width(branch, x, ctx):
    if branch == NONCONTACT:
        return kf.noncontact_state(x, ctx)[1], math.nan
    return kf.hinf_width(x, ctx)


@_jit
def _seed(w, ctx):
    if w == w:
        ctx[kf.LAST] = w


@_jit
def state_at(branch, p, w, ctx):
    """:meth:`.structure.Model.state_at`: ``(H_inf, F)``."""
    if branch == NONCONTACT:
        s = kf.noncontact_state(p, ctx)
        return s[1], 2.0 * math.pi * p * p / s[0]
    if w != w:
        ctx[kf.FAIL] = 1.0  # the Python path has no width here (None) and raises
    r_m, _, _, hinf, q, coef = kf.contact_state(p, w, ctx)
    return hinf, 2.0 * math.pi * (0.5 * q * r_m * r_m + coef[1]) / ctx[kf.GAMMA]


@_jit
def _force(branch, p, ctx):
    w = math.nan if branch == NONCONTACT else kf.contact_width(p, ctx)[0]
    return state_at(branch, p, w, ctx)[1]


@_jit
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@_jit
def fminbound(branch, sign, a, b, xatol, ctx):
    """:func:`.._roots.fminbound` of ``-sign H_inf`` on ``[a, b]``, step for step: ``x``."""
    sqrt_eps = math.sqrt(2.2e-16)
    golden_mean = 0.5 * (3.0 - math.sqrt(5.0))
    fulc = a + golden_mean * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    x = xf
    fx = -sign * _hinf(branch, x, ctx)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = sqrt_eps * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if (abs(p) < abs(0.5 * q * r)) and (p > q * (a - xf)) and (p < q * (b - xf)):
                rat = (p + 0.0) / q
                x = xf + rat
                if ((x - a) < tol2) or ((b - x) < tol2):
                    rat = tol1 * (_sign(xm - xf) + (1.0 if xm - xf == 0.0 else 0.0))
            else:
                golden = True
        if golden:
            e = a - xf if xf >= xm else b - xf
            rat = golden_mean * e
        x = xf + (_sign(rat) + (1.0 if rat == 0.0 else 0.0)) * max(abs(rat), tol1)
        fu = -sign * _hinf(branch, x, ctx)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if (fu <= fnfc) or (nfc == xf):
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= 500:
            break
    return xf


@_jit
def onset_radius(ctx):
    """:func:`.branches.onset_radius` (NaN: none)."""
    hi = 1.0 - 1e-12
    if kf.noncontact_state(hi, ctx)[3] > 0.0:
        return math.nan
    lo = 0.5 * hi
    while kf.noncontact_state(lo, ctx)[3] <= 0.0:
        lo *= 0.5
    r, ok = kf.brent_plain(kf.CENTRE, lo, hi, 1e-15, 8.9e-16, ctx, kf.NO_TERMS, 0.0)
    if not ok:
        ctx[kf.FAIL] = 1.0
    return r


@_jit
def ulp(x):
    """:func:`.structure.ulp`."""
    return math.ldexp(1.0, math.frexp(x)[1] - 53)


@_jit
def flood_crossing(outside, inside, w_inside, ctx):
    """:func:`.structure._flood_crossing`: ``(theta, w, found)``."""
    f_out, f_in = kf.flood_residual(outside, ctx), kf.flood_residual(inside, ctx)
    if not (f_out > 0.0 > f_in):
        return 0.0, 0.0, False
    t, ok = kf.brent_plain(kf.FLOOD, min(outside, inside), max(outside, inside), 1e-15, 8.9e-16, ctx, kf.NO_TERMS, 0.0)
    if not ok:
        ctx[kf.FAIL] = 1.0
    step = 4.0 * ulp(t) * (1.0 if inside > t else -1.0)  # _inside
    _seed(w_inside, ctx)
    for _ in range(60):
        w, ok = kf.contact_width(t, ctx)
        if not ok:
            ctx[kf.FAIL] = 1.0
        if w == w:
            return t, w, True
        t += step
        step *= 2.0
    return inside, w_inside, True


@_jit
def refine_fold(branch, a, b, sign, guess, xtol, ctx):
    """:func:`.structure._refine_fold`: ``(p, H_inf, w)``."""
    _seed(guess, ctx)
    p = fminbound(branch, sign, a, b, xtol * max(1.0, abs(b)), ctx)
    h, w = _hinf_width(branch, p, ctx)
    return p, h, w


# --------------------------------------------------------------------------- pieces
@_jit
def _end_width(row, at_end, pieces, node_w):
    first, count = int(pieces[row, 8]), int(pieces[row, 9])
    return node_w[first + count - 1] if at_end else node_w[first]


@_jit
def solve_piece_state(row, hinf, strict, pieces, node_p, node_h, node_w, ctx):
    """:func:`.structure.solve_piece_state`: ``(p, w, found)``."""
    branch = int(pieces[row, 0])
    h_lo, h_hi = pieces[row, 3], pieces[row, 4]
    lo, hi = min(h_lo, h_hi), max(h_lo, h_hi)
    if not lo <= hinf <= hi:
        return 0.0, math.nan, False
    if strict and ((pieces[row, 7] != 0.0 and hinf == h_hi) or (pieces[row, 6] != 0.0 and hinf == h_lo)):
        return 0.0, math.nan, False
    first, count = int(pieces[row, 8]), int(pieces[row, 9])
    k = -1
    for i in range(first, first + count - 1):
        if (node_h[i] - hinf) * (node_h[i + 1] - hinf) <= 0.0:
            k = i
            break
    if k < 0:
        ctx[kf.FAIL] = 1.0  # StopIteration in Python
        return 0.0, math.nan, False
    a, h_a, w_a = node_p[k], node_h[k], node_w[k]
    b, h_b, w_b = node_p[k + 1], node_h[k + 1], node_w[k + 1]
    if math.isinf(h_a):
        a = min(0.5 / math.sqrt(math.pi * hinf), 0.5 * b)
        while _hinf(branch, a, ctx) < hinf:
            a *= 0.5
        h_a = _hinf(branch, a, ctx)
    fa, fb = h_a - hinf, h_b - hinf
    if fa == 0.0:
        return a, w_a, True
    if fb == 0.0:
        return b, w_b, True
    if fa * fb > 0.0:
        return 0.0, math.nan, False
    xtol = 1e-15 * min(1.0, abs(a)) if a > 0.0 else 1e-300
    if branch == CONTACT:
        _seed(w_a, ctx)
        p, w, ok = kf.brent_contact(a, b, fa, fb, w_a, w_b, xtol, 8.9e-16, ctx, hinf)
    else:
        p, ok = kf.brent_kind(kf.NC_HINF, a, b, fa, fb, xtol, 8.9e-16, ctx, kf.NO_TERMS, hinf)
        w = math.nan
    if not ok:
        ctx[kf.FAIL] = 1.0
    return p, w, True


@_jit
def mode_change(before, after, kind, corner, pieces, node_p, node_h, node_w, ctx, params):
    """:func:`.structure._mode_change`: +1 or -1."""
    sign = 1.0 if kind == UPPER else -1.0
    b_branch, a_branch = int(pieces[before, 0]), int(pieces[after, 0])
    if not corner:
        p = pieces[after, 1]
        dp = params[FD_STEP] * max(
            min(pieces[after, 2] - pieces[after, 1], pieces[before, 2] - pieces[before, 1]), 1e-300
        )
        _seed(_end_width(after, False, pieces, node_w), ctx)
        f_after = _force(a_branch, p + dp, ctx)
        _seed(_end_width(before, True, pieces, node_w), ctx)
        df = f_after - _force(b_branch, p - dp, ctx)
        if df != 0.0:
            return 1 if sign * df < 0.0 else -1
    span = min(abs(pieces[before, 4] - pieces[before, 3]), abs(pieces[after, 4] - pieces[after, 3]))
    h_probe = pieces[after, 3] - sign * params[MODE_PROBE] * span
    p, w, found = solve_piece_state(before, h_probe, False, pieces, node_p, node_h, node_w, ctx)
    if not found:
        ctx[kf.FAIL] = 1.0  # a TypeError in Python
    f_before = state_at(b_branch, p, w, ctx)[1]
    p, w, found = solve_piece_state(after, h_probe, False, pieces, node_p, node_h, node_w, ctx)
    if not found:
        ctx[kf.FAIL] = 1.0
    f_after = state_at(a_branch, p, w, ctx)[1]
    return 1 if sign * (f_after - f_before) < 0.0 else -1


@_jit
def _cuts(branch, ps, hs, ws, cp, ch, cw, ck, ctx, params):
    """:func:`.structure._cuts` of one run into ``cp, ch, cw, ck`` (kind -1: none): the number of cuts."""
    n = ps.shape[0]
    cp[0], ch[0], cw[0], ck[0] = ps[0], hs[0], ws[0], -1
    m = 1
    for i in range(1, n - 1):
        d0, d1 = hs[i] - hs[i - 1], hs[i + 1] - hs[i]
        noise = params[ROUNDOFF] * abs(hs[i])
        if d0 * d1 < 0.0 and abs(d0) > noise and abs(d1) > noise:
            sign = 1.0 if d0 > 0.0 else -1.0
            p, h, w = refine_fold(branch, ps[i - 1], ps[i + 1], sign, ws[i], params[FOLD_XTOL], ctx)
            if cp[m - 1] < p < ps[i + 1]:
                cp[m], ch[m], cw[m], ck[m] = p, h, w, UPPER if sign > 0 else LOWER
                m += 1
    cp[m], ch[m], cw[m], ck[m] = ps[n - 1], hs[n - 1], ws[n - 1], -1
    return m + 1


@_jit
def _fold_row(branch, p, w, kind, corner, folds, j, ctx):
    """:func:`.structure._fold` into row ``j`` of ``folds``."""
    if branch == NONCONTACT:
        s = kf.noncontact_state(p, ctx)
        hinf, r_m, h_m, c = s[1], p, s[0], 0.0
    else:
        r_m, h_m, c, hinf, _, _ = kf.contact_state(p, w, ctx)
    folds[j, 0], folds[j, 1], folds[j, 2], folds[j, 3] = branch, p, kind, 1.0 if corner else 0.0
    folds[j, 4], folds[j, 5], folds[j, 6], folds[j, 7] = hinf, r_m, h_m, c


@_jit
def assemble_run(branch, ps, hs, ws, open_lo, open_hi, store, counts, ctx, params):
    """:func:`.structure._assemble` for one run: its pieces, nodes and folds appended to ``store``
    (``pieces, node_p, node_h, node_w, folds``); ``counts``: pieces, nodes, folds, modes, previous
    piece (-1: none)."""
    pieces, node_p, node_h, node_w, folds = store
    n = ps.shape[0]
    cp, ch, cw, ck = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1), np.empty(n + 1, dtype=np.int64)
    ncut = _cuts(branch, ps, hs, ws, cp, ch, cw, ck, ctx, params)
    h_first = math.inf if branch == NONCONTACT else ch[0]
    for k in range(ncut - 1):
        p0, h0, w0, kind0 = cp[k], ch[k], cw[k], ck[k]
        p1, h1, w1 = cp[k + 1], ch[k + 1], cw[k + 1]
        row, node = counts[0], counts[1]
        h_lo = h_first if k == 0 else h0
        node_p[node], node_h[node], node_w[node] = p0, h_lo, w0
        m = node + 1
        for i in range(n):
            if p0 < ps[i] < p1:
                node_p[m], node_h[m], node_w[m] = ps[i], hs[i], ws[i]
                m += 1
        node_p[m], node_h[m], node_w[m] = p1, h1, w1
        m += 1
        pieces[row, 0], pieces[row, 1], pieces[row, 2], pieces[row, 3], pieces[row, 4] = branch, p0, p1, h_lo, h1
        pieces[row, 5] = counts[3]
        pieces[row, 6] = 1.0 if (open_lo and k == 0) else 0.0
        pieces[row, 7] = 1.0 if (open_hi and k == ncut - 2) else 0.0
        pieces[row, 8], pieces[row, 9] = node, m - node
        counts[0], counts[1] = row + 1, m
        prev = counts[4]
        corner = k == 0 and prev >= 0 and branch == CONTACT and not open_lo
        if corner:
            d_prev = pieces[prev, 4] - pieces[prev, 3]
            d_here = h1 - h0
            kind0 = (UPPER if d_prev > 0.0 else LOWER) if d_prev * d_here < 0.0 else -1
        if kind0 >= 0 and prev >= 0:
            counts[3] += mode_change(prev, row, kind0, corner, pieces, node_p, node_h, node_w, ctx, params)
            pieces[row, 5] = counts[3]
            _fold_row(branch, p0, w0, kind0, corner, folds, counts[2], ctx)
            counts[2] += 1
        counts[4] = row
    if open_hi:
        counts[4] = -1


# --------------------------------------------------------------------------- the curve
@njit(cache=True, error_model="numpy")
def structure_arrays(gamma, beta, adhesion, pinned, nu, nc_fractions, grid, params):
    """:func:`.structure.structure`: ``(pieces, node_p, node_h, node_w, folds, info, ctx)`` (module
    docstring; ``ctx`` the curve's numbers for :func:`solve_point`)."""
    ctx = kf.context(gamma, beta, adhesion, pinned, nu)
    r_on = onset_radius(ctx)
    has_onset = r_on == r_on
    h_on = kf.noncontact_state(r_on, ctx)[1] if has_onset else math.nan
    r_end = r_on if has_onset else 1.0
    n_nc = nc_fractions.shape[0] if has_onset else nc_fractions.shape[0] - 1
    n_grid = grid.shape[0]
    size = n_nc + 3 * n_grid + 4
    run_p, run_h, run_w = np.empty(size), np.empty(size), np.empty(size)
    runs = np.zeros((n_grid + 1, 5), dtype=np.int64)  # start, count, branch, open_lo, open_hi
    for i in range(n_nc):
        run_p[i] = r_end * nc_fractions[i]
        run_h[i] = kf.noncontact_state(run_p[i], ctx)[1]
        run_w[i] = math.nan
    runs[0, 0], runs[0, 1], runs[0, 2], runs[0, 3], runs[0, 4] = 0, n_nc, NONCONTACT, 0, 0 if has_onset else 1
    n_runs, used = 1, n_nc
    gh, gw = np.empty(n_grid), np.empty(n_grid)
    for i in range(n_grid):
        gh[i], gw[i] = kf.hinf_width(grid[i], ctx)
    k = 0
    while k < n_grid:
        if gw[k] != gw[k]:
            k += 1
            continue
        j = k
        while j + 1 < n_grid and gw[j + 1] == gw[j + 1]:
            j += 1
        open_lo, open_hi = k > 0, j < n_grid - 1
        start = used
        if open_lo:
            t, w, found = flood_crossing(grid[k - 1], grid[k], gw[k], ctx)
            if found:
                run_p[used], run_h[used], run_w[used] = t, state_at(CONTACT, t, w, ctx)[0], w
                used += 1
        for i in range(k, j + 1):
            run_p[used], run_h[used], run_w[used] = grid[i], gh[i], gw[i]
            used += 1
        if open_hi:
            t, w, found = flood_crossing(grid[j + 1], grid[j], gw[j], ctx)
            if found:
                run_p[used], run_h[used], run_w[used] = t, state_at(CONTACT, t, w, ctx)[0], w
                used += 1
        runs[n_runs, 0], runs[n_runs, 1], runs[n_runs, 2] = start, used - start, CONTACT
        runs[n_runs, 3], runs[n_runs, 4] = 1 if open_lo else 0, 1 if open_hi else 0
        n_runs += 1
        k = j + 1
    store = (
        np.zeros((used + 2, 10)),
        np.empty(3 * used + 4),
        np.empty(3 * used + 4),
        np.empty(3 * used + 4),
        np.zeros((used + 2, 8)),
    )
    counts = np.array([0, 0, 0, 0, -1], dtype=np.int64)
    for r in range(n_runs):
        a, m = runs[r, 0], runs[r, 1]
        assemble_run(
            runs[r, 2],
            run_p[a : a + m],
            run_h[a : a + m],
            run_w[a : a + m],
            runs[r, 3] != 0,
            runs[r, 4] != 0,
            store,
            counts,
            ctx,
            params,
        )
    pieces = store[0]
    last = counts[0] - 1
    flood = pieces[last, 4] if pieces[last, 7] != 0.0 else math.nan
    info = np.array([r_on, h_on, flood, counts[0], counts[1], counts[2], ctx[kf.FAIL]])
    return store[0], store[1], store[2], store[3], store[4], info, ctx


# --------------------------------------------------------------------------- one point
@_jit
def _state_row(branch, p, w, modes, ctx, out, n):
    """:func:`.solve.bending_state` (with its width) into row ``n`` of ``out`` (:data:`ROW`)."""
    gamma, adhesion = ctx[kf.GAMMA], ctx[kf.ADHESION]
    if branch == NONCONTACT:
        h_m, hinf, q, _, c1 = kf.noncontact_state(p, ctx)
        force = 2.0 * math.pi * p * p / h_m
        a_coef = kf.noncontact_constant(p, h_m, q, c1, ctx)
        r_m, c, coef, lx, line = p, 0.0, (a_coef, 0.0, q * c1, 0.0), -math.inf, 0.0
    else:
        r_m, h_m, c, hinf, q, coef = kf.contact_state(p, w, ctx)
        force = 2.0 * math.pi * (0.5 * q * r_m * r_m + coef[1]) / gamma
        line = -(force - 2.0 * math.pi * w * (r_m + c) / h_m)
        lx = kf.log_xc(p)
    energy = 0.5 * force * hinf - 1.0 / h_m - 2.0 * math.pi * r_m * r_m - math.pi * adhesion * c * c
    row = (
        float(branch),
        p,
        hinf,
        r_m,
        h_m,
        c,
        force,
        float(modes),
        energy,
        q,
        coef[0],
        coef[1],
        coef[2],
        coef[3],
        lx,
        line,
        w,
    )
    for i in range(17):
        out[n, i] = row[i]


@_jit
def _solve(hinf, ctx, pieces, n_pieces, node_p, node_h, node_w, onset_tie, out):
    """:func:`.solve.find_bending_equilibria` into the rows of ``out``: their number."""
    n = 0
    for row in range(n_pieces):
        p, w, found = solve_piece_state(row, hinf, True, pieces, node_p, node_h, node_w, ctx)
        if not found:
            continue
        branch = int(pieces[row, 0])
        if branch == CONTACT and p <= onset_tie and n > 0 and out[n - 1, 0] == NONCONTACT:
            continue  # the onset point, already found on the non-contacting side
        _state_row(branch, p, w, pieces[row, 5], ctx, out, n)
        if n > 0 and abs(out[n, 3] - out[n - 1, 3]) <= 1e-12 * out[n, 3] and out[n, 0] == out[n - 1, 0]:
            continue  # the same root at the shared end of two pieces (a fold)
        n += 1
    for k in range(1, n):  # stable insertion sort by R_M
        m = k
        while m > 0 and out[m, 3] < out[m - 1, 3]:
            for col in range(17):
                out[m, col], out[m - 1, col] = out[m - 1, col], out[m, col]
            m -= 1
    return n


@_jit
def _fresh(curve_ctx):
    """A copy of a curve's ``ctx`` without a width guess or a failure: every width solve of a
    point is seeded from the structure, so nothing carries over from an earlier call."""
    ctx = curve_ctx.copy()
    ctx[kf.LAST], ctx[kf.FAIL] = math.nan, 0.0
    return ctx


@njit(cache=True, error_model="numpy")
def solve_point(hinf, curve_ctx, pieces, n_pieces, node_p, node_h, node_w, onset_tie):
    """:func:`.solve.find_bending_equilibria` on the arrays of :func:`structure_arrays`:
    ``(rows, status)``, rows of :data:`ROW` sorted by ``R_M``."""
    ctx = _fresh(curve_ctx)
    out = np.empty((max(n_pieces, 1), 17))
    n = _solve(hinf, ctx, pieces, n_pieces, node_p, node_h, node_w, onset_tie, out)
    return out[:n], int(ctx[kf.FAIL])


@njit(cache=True, error_model="numpy")
def solve_points(
    points,
    hinf,
    curve_ctx,
    pieces,
    n_pieces,
    node_p,
    node_h,
    node_w,
    onset_tie,
    r_m,
    h_m,
    c,
    force,
    energy,
    stable,
    contact,
    n_total,
    n_contact,
    n_stable,
):
    """:func:`solve_point` at each ``hinf[i]``, ``i`` in ``points`` (one curve), into the grid's
    outputs (:func:`elastocap.statics.grid.solve`): the status (1 if any point failed)."""
    ctx = _fresh(curve_ctx)
    out = np.empty((max(n_pieces, 1), 17))
    for i in points:
        n = _solve(hinf[i], ctx, pieces, n_pieces, node_p, node_h, node_w, onset_tie, out)
        nc = ns = 0
        for k in range(n):
            r_m[i, k], h_m[i, k], c[i, k], force[i, k], energy[i, k] = (
                out[k, 3],
                out[k, 4],
                out[k, 5],
                out[k, 6],
                out[k, 8],
            )
            stable[i, k], contact[i, k] = out[k, 7] == 0.0, out[k, 0] == CONTACT
            nc += out[k, 0] == CONTACT
            ns += out[k, 7] == 0.0
        n_total[i], n_contact[i], n_stable[i] = n, nc, ns
    return int(ctx[kf.FAIL])


recover_damaged_entries(globals())
