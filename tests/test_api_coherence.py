"""One coherent API: presets, growth rates of contacting states, timings, cheap imports, Jupyter."""

import base64
import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

import elastocap as ec
from elastocap.lab import PRESETS, preset

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)


# ------------------------------------------------------------------ presets: one way
def test_preset_is_the_system_of_the_record():
    for name, record in PRESETS.items():
        assert preset(name) is record.system
    assert ec.preset is preset


def test_docs_get_systems_with_preset_not_through_the_records():
    for doc in ("README.md", os.path.join("docs", "guide.md")):
        text = open(os.path.join(ROOT, doc), encoding="utf-8").read()
        used = re.findall(r"PRESETS\[[^\]]*\]\.system(?! is preset\()", text)  # the identity may be stated
        assert not used, f"{doc} reaches a system through PRESETS"
        assert "preset(" in text


def test_presets_docstring_examples_run():
    import doctest

    import elastocap.lab.presets

    result = doctest.testmod(elastocap.lab.presets)
    assert result.attempted > 0 and result.failed == 0


# ------------------------------------------------------- growth rate of a contacting state
def test_contacting_state_gets_one_honest_message_naming_what_to_use():
    import elastocap.asymptotics
    from elastocap.dynamics.linstab import CONTACT_MESSAGE

    contact = ec.equilibria(100, 8)[-1]
    assert contact.contact and contact.stable
    for method in ("bvp", "spectral"):
        with pytest.raises(ValueError) as info:
            ec.growth_rate(contact, method=method)
        assert str(info.value) == CONTACT_MESSAGE
    # what the message points to exists and answers the question
    assert "Equilibrium.stable" in CONTACT_MESSAGE and "stable" in type(contact).__dataclass_fields__
    assert "elastocap.asymptotics.dimple_prediction" in CONTACT_MESSAGE
    assert elastocap.asymptotics.dimple_prediction(100.0, 8.0).f1 > 0  # F_inf - F ~ f1 t^(-1/4)
    # and it no longer sends the user to a function that refuses too
    assert "discrete Jacobian" not in CONTACT_MESSAGE


# ------------------------------------------------------------------ timings
def test_cli_simulate_reports_loop_and_total_wall_time(capsys):
    from elastocap.cli import main

    assert main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-3", "--cells", "40", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert 0 < info["wall_time"] <= info["wall_time_total"] <= info["wall_time_command"]
    assert info["cells"] == 40


def test_simulate_records_the_whole_call():
    run = ec.simulate(1.0, 5.0, 1e-3, mesh=40)
    assert run.stats["wall_time"] <= run.stats["wall_time_total"]


def _imported_after(code):
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport sys, json\nprint(json.dumps(sorted(m for m in sys.modules)))"],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def test_equilibria_command_does_not_import_tables_or_maps():
    mods = _imported_after(
        "from elastocap.cli import main\n"
        "import contextlib, io\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['equilibria', '--gamma', '100', '--hinf', '8', '--json'])"
    )
    assert "elastocap.statics.solve" in mods
    assert not {"pandas", "xarray", "dask", "matplotlib", "elastocap.statics.regime"} & mods


def test_equilibria_command_does_not_import_scipy_optimize():
    mods = _imported_after("import elastocap as ec\nec.equilibria(100.0, 8.0)")
    assert "scipy.optimize" not in mods


def test_version_imports_no_numerics():
    mods = _imported_after("from elastocap.cli import build_parser\nbuild_parser()")
    assert not {"numpy", "scipy", "pandas", "pint"} & mods


def test_lazy_statics_keeps_submodules_reachable():
    import elastocap.statics as st

    assert callable(st.regime.cusp) and callable(st.branch_table)
    assert sorted(st.__all__) == sorted(dir(st))
    with pytest.raises(AttributeError):
        _ = st.no_such_name


# ------------------------------------------------------------------ Jupyter
def _svgs(html):
    out = []
    for data in re.findall(r'src="data:image/svg\+xml;base64,([^"]+)"', html):
        out.append(ET.fromstring(base64.b64decode(data)))
    return out


def _texts(svg):
    return [t.text for t in svg.iter("{http://www.w3.org/2000/svg}text")]


def test_equilibrium_html_table_and_profile():
    eq = ec.equilibria(100, 8)[-1]
    html = eq._repr_html_()
    for value in (eq.r_m, eq.c, eq.force, eq.energy):
        assert f"{value:.6g}" in html
    assert "contact, stable" in html
    (svg,) = _svgs(html)
    assert {"R", "H"} <= set(_texts(svg)) and "contact" in _texts(svg)
    lines = svg.findall("{http://www.w3.org/2000/svg}polyline")
    membrane = max(lines, key=lambda e: len(e.get("points").split()))
    pts = [tuple(map(float, p.split(","))) for p in membrane.get("points").split()]
    # R = 1 is the right edge of the axes, at the top: H(1) = H_inf is the largest height
    assert pts[-1][0] == pytest.approx(max(p[0] for p in pts)) and pts[-1][1] == pytest.approx(min(p[1] for p in pts))
    # the contact disc lies on the plate H = 0: the lowest points of the membrane
    flat = [p for p in pts if p[1] == pytest.approx(max(q[1] for q in pts))]
    assert len(flat) >= 0.2 * len(pts)


def test_result_system_and_detachment_html():
    run = ec.simulate(1.0, 5.0, 1e-3, mesh=40)
    html = run._repr_html_()
    assert "completed" in html and f"{run.force[-1]:.6g}" in html and len(_svgs(html)) == 2
    assert "t (log)" in _texts(_svgs(html)[1])
    system = preset("experiment-1")
    html = system._repr_html_()
    assert "32.1 mN/m" in html and f"{system.gamma:.6g}" in html and "marginal" in html
    assert f"{system.equilibria()[-1].force * 1e3:.6g}" in html and len(_svgs(html)) == 1
    best = ec.optimal_detachment(100, 5)
    html = best._repr_html_()
    assert f"{best.work:.6g}" in html and "path pieces" in html and "snaps" in html
    html = ec.yank(100, 5)._repr_html_()
    assert "yank" in html and "saving" not in html


def test_every_promised_class_renders():
    from elastocap import _html
    from elastocap.detachment.dynamic import DynamicDetachment
    from elastocap.detachment.strategies import Detachment, OptimalDetachment
    from elastocap.dynamics import Result
    from elastocap.lab import PhysicalSystem
    from elastocap.statics import Equilibrium

    for cls in (Equilibrium, Result, PhysicalSystem, Detachment, OptimalDetachment, DynamicDetachment):
        assert cls._repr_html_ is _html.repr_html, cls
