"""Figures of the asymptotics: the Jones-Wilson neck solution (``Ap:SimSoln``) and `fig:ForceDynamics` (11).

The data come from :mod:`elastocap.paperdata.asymptotics`; these functions only plot.
"""

from __future__ import annotations

import numpy as np

from ..paperdata import asymptotics as data
from ..paperdata.asymptotics import CELLS_11, GAMMA_11, HINF_11, T_END_11, T_INSET, Z_DERIV, Z_PROFILE  # noqa: F401
from .style import new_figure


def figure_jones_wilson(z_profile: float = Z_PROFILE, z_deriv: float = Z_DERIV, n: int = 600):
    """``g(z)`` of ``g^3 g''' = 1`` with its asymptotes; its slope and curvature.

    (a) ``g`` with the far-left line ``-z + c`` (and its logarithmic correction
    ``-z + c - log(-z)/2``) and the far-right parabola ``k z^2/2 + b z + d``;
    (b) the approach of ``g'`` to ``-1`` (left) and of ``g''`` to ``k`` (right) on
    log-log axes, against the leading far-field corrections ``1/(2|z|)`` and
    ``8/(5 k^3 z^5)``.
    """
    d = data.data_jones_wilson(z_profile, z_deriv, n)
    jw = d.solution
    fig, (ax, bx) = new_figure(1, 2, size=(8.6, 3.6))
    z = d.z
    ax.plot(z, d.g, color="k", lw=2.0, label=r"$g(z)$")
    zl = z[z < -0.5]
    ax.plot(
        z[z < 2], -z[z < 2] + jw.c_left, color="tab:blue", ls="--", lw=1.1, label=rf"$-z + c$, $c = {jw.c_left:.4f}$"
    )
    ax.plot(
        zl,
        -zl + jw.c_left - 0.5 * np.log(-zl),
        color="tab:blue",
        ls=":",
        lw=1.3,
        label=r"$-z + c - \frac{1}{2}\ln(-z)$",
    )
    zr = z[z > -1.0]
    ax.plot(
        zr,
        0.5 * jw.k * zr**2 + jw.b_right * zr + jw.d_right,
        color="tab:red",
        ls="--",
        lw=1.1,
        label=rf"$\frac{{k}}{{2}} z^2 + b z + d$, $k = {jw.k:.6f}$",
    )
    ax.plot([0.0], [jw.g_min], "o", color="k", ms=4)
    ax.annotate(rf"$g_{{\min}} = {jw.g_min:.4f}$", (0.0, jw.g_min), xytext=(0.8, 0.4), fontsize=8)
    ax.set_xlim(-z_profile, z_profile)
    ax.set_ylim(0.0, 2.0 * z_profile)
    ax.set_xlabel(r"$z$")
    ax.set_ylabel(r"$g$")
    ax.legend(loc="upper center", frameon=False, fontsize=7)
    ax.set_title(r"(a) $g^3 g''' = 1$: profile and asymptotes", fontsize=10)

    u, left, right = d.u, d.left, d.right
    bx.loglog(u, left, color="tab:blue", lw=1.8, label=r"$1 + g'(-|z|)$")
    bx.loglog(u, 0.5 / u, color="tab:blue", ls="--", lw=1.0, label=r"$1/(2|z|)$")
    bx.loglog(u, right, color="tab:red", lw=1.8, label=r"$k - g''(|z|)$")
    bx.loglog(u, 8.0 / (5.0 * jw.k**3 * u**5), color="tab:red", ls="--", lw=1.0, label=r"$8/(5 k^3 |z|^5)$")
    bx.set_xlim(1.0, z_deriv)
    bx.set_xlabel(r"$|z|$")
    bx.set_ylabel(r"distance to the far field")
    bx.legend(loc="lower left", frameon=False, fontsize=7)
    bx.set_title(rf"(b) $g' \to -1$, $g'' \to k$ ($A = (2^9 k)^{{-1/4}} = {jw.A:.5f}$)", fontsize=10)
    return fig


def figure_11(gamma: float = GAMMA_11, hinf: float = HINF_11, t_end: float = T_END_11, cells: int = CELLS_11):
    """`fig:ForceDynamics`: ``F_inf - F(t)`` from the numerics against ``F1 t^{-1/4}``.

    The numerics (``elastocap.asymptotics.compare.force_approach``: two meshes,
    ``cells`` and ``2 cells``, whose refinement follows the neck, Richardson-extrapolated)
    are solid; the asymptotic theory ``eq:algFdecay`` is dashed.  Inset: the error of
    the two-term expansion, ``(F_inf - F1 t^{-1/4}) - F``, against ``t^{-1/2}``,
    with the line through the origin fitted to it.  Defaults: ``t_end = 1e7``, 160 + 320
    cells (wall times of these runs: ``benchmarks/asymptotics.py``).  Converged: at ``t = 1e7`` this extrapolation
    differs from the one of 320 + 640 cells by 1.8e-4 of ``F_inf - F``
    (``benchmarks/asymptotics.py``), while the raw 320-cell deficit is still 10 % low.
    """
    d = data.data_11(gamma, hinf, t_end, cells)
    fa = d.approach
    p = fa.prediction
    fig, ax = new_figure(size=(5.4, 4.0))
    t = fa.t
    ax.loglog(t, fa.deficit_coarse, color="0.65", lw=0.9, label=f"numerics, {cells} cells")
    ax.loglog(t, fa.deficit_fine, color="0.35", lw=0.9, label=f"numerics, {2 * cells} cells")
    ax.loglog(t, fa.deficit, color="k", lw=2.0, label="numerics, extrapolated")
    tt = t[t >= 1.0]
    ax.loglog(
        tt, p.f1 * tt**-0.25, color="tab:red", ls="--", lw=1.4, label=rf"theory $F_1 t^{{-1/4}}$, $F_1 = {p.f1:.4g}$"
    )
    ax.set_xlabel(r"time $t$")
    ax.set_ylabel(r"$F_\infty - F(t)$")
    ax.set_xlim(t[0], t[-1])
    ax.legend(loc="lower left", frameon=False, fontsize=7)
    ax.set_title(rf"$\Gamma = {gamma:g}$, $H_\infty = {hinf:g}$, $F_\infty = {p.force_inf:.5g}$", fontsize=10)
    x, err, slope = d.inset_x, d.inset_err, d.inset_slope
    ins = ax.inset_axes([0.58, 0.58, 0.38, 0.36])
    ins.plot(x, err, color="k", lw=1.5)
    xs = np.array([0.0, x.max()])
    ins.plot(xs, slope * xs, color="k", lw=0.7, ls="-", alpha=0.6)
    ins.set_xlim(0.0, x.max() * 1.05)
    ins.set_xlabel(r"$t^{-1/2}$", fontsize=7, labelpad=0)
    ins.set_ylabel(r"$F_\infty - F_1 t^{-1/4} - F$", fontsize=7, labelpad=1)
    ins.tick_params(labelsize=6)
    ins.ticklabel_format(axis="both", style="sci", scilimits=(-2, 2))
    ins.xaxis.get_offset_text().set_fontsize(6)
    ins.yaxis.get_offset_text().set_fontsize(6)
    return fig
