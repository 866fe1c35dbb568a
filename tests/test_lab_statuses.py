"""Statuses of a protocol run mean what they say (elastocap.lab.conditions): flooded is flooded,
detached means the bridge let go, a run stopped at the gap limit says so, and a force above the
static capacity is explained.  The oracles are the statics (flooding gap, capacity), computed
independently of the dynamics."""

from __future__ import annotations

import json

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.lab import PhysicalSystem, Protocol, preset
from elastocap.lab.conditions import DETACHED_FRACTION, STATUSES, detachment

#: the issue's custom system: T = 0.1 N/m, L = 10 mm, 20 uL of water, theta = 30 deg, gap 0.5 mm
CUSTOM = """\
[system]
surface_tension = "72 mN/m"
contact_angle = "30 deg"
tension = "0.1 N/m"
volume = "20 uL"
radius = "10 mm"
gap = "0.5 mm"
viscosity = "1 mPa*s"
[run]
cells = 40
samples = 16
"""


def _custom() -> PhysicalSystem:
    return PhysicalSystem(
        surface_tension="72 mN/m",
        contact_angle="30 deg",
        tension="0.1 N/m",
        volume="20 uL",
        radius="10 mm",
        gap="0.5 mm",
        viscosity="1 mPa*s",
    )


def test_detachment_is_the_first_sample_below_the_fraction_of_the_running_peak():
    f = np.array([1.0, 5.0, 10.0, 3.0, 0.2, 0.03, 0.01])
    assert detachment(f, fraction=0.003) == 6  # 0.01 < 0.3 % of 10; 0.03 is not
    assert detachment(f[:6], fraction=0.003) is None
    assert detachment(f, fraction=0.01) == 5
    assert detachment([0.02, 0.01], peak=100.0, fraction=0.003) == 0  # the peak of earlier steps counts
    assert detachment([-1.0, -2.0]) is None  # never any adhesive force: nothing to let go
    assert DETACHED_FRACTION == 0.003


def test_the_custom_system_reports_flooding_the_capacity_transient_and_the_gap_limit(tmp_path, capsys):
    """The statics say the drop floods at 0.5 mm (no equilibrium below 0.87 mm) and gamma_s/T << 1
    is violated; the run used to exit 0 silently, its hold force above the capacity unexplained, and
    "detached" at 0.15 L with the force still near its peak."""
    s = _custom()
    assert s.equilibria() == [] and s.flooding_gap() > s.gap  # the oracle: statically flooded
    capacity = s.adhesive_capacity().force
    path = tmp_path / "custom.toml"
    path.write_text('steps = ["hold for 30 s", "retract at 50 um/s until detached"]\n' + CUSTOM)
    out = tmp_path / "custom.nc"
    assert main(["lab", "run", str(path), "-o", str(out), "--json"]) == 1
    captured = capsys.readouterr()
    summary = json.loads(captured.out)
    assert "gamma_s/T << 1 is violated" in captured.err
    assert summary["warnings"] == ["model assumption gamma_s/T << 1 is violated: ratio 0.72 > 0.5"]
    assert summary["validity"]["surface_tension"]["verdict"] == "violated"
    # the hold force exceeds the static capacity: said to be a transient of a flooding drop
    assert summary["peak_force_mN"] > 1e3 * capacity
    (note,) = summary["notes"]
    assert "exceeds the static capacity" in note and "transient" in note and "flooding" in note
    assert f"{1e3 * capacity:.4g} mN" in note and f"{1e3 * capacity:.3g}" == "9.55"
    assert any("below the flooding gap" in e for e in summary["events"])
    # the clamp reached 0.15 L with the bridge still holding: the gap limit, not a detachment
    assert summary["status"] == "gap_limit" and not summary["completed"]
    last = summary["steps"][-1]
    assert last["gap_mm"] == pytest.approx(0.15 * 10.0, rel=1e-9)
    assert last["force_mN"] == pytest.approx(0.90 * summary["peak_force_mN"], abs=0.01 * summary["peak_force_mN"])
    assert summary["peak_force_mN"] == pytest.approx(9.71, abs=0.01)  # the numbers docs/guide.md quotes
    assert "gap limit 1.5 mm" in summary["message"] and "still holds" in summary["message"]


def test_lowering_into_the_statically_flooded_range_ends_flooded(tmp_path, capsys):
    """experiment-1 lowered to 0.1 mm, below its flooding gap (0.139 mm): status flooded, exit 1."""
    s = preset("experiment-1")
    assert s.flooding_gap() > 1e-4 and s.with_(gap="0.1 mm").equilibria() == []
    path = tmp_path / "low.toml"
    path.write_text(
        'steps = ["lower to 0.1 mm at 5 um/s"]\n[system]\npreset = "experiment-1"\ngap = "0.62 mm"\n'
        '[run]\ninitial = "noncontact"\ncells = 40\nsamples = 8\n'
    )
    assert main(["lab", "run", str(path), "-o", str(tmp_path / "low.nc")]) == 1
    status = capsys.readouterr().out.strip().splitlines()[-1]
    assert status.startswith("status: flooded at t = 104 s in step 0")
    assert f"below the flooding gap {s.flooding_gap() * 1e3:.4g} mm" in status


def test_a_retraction_from_contact_detaches_when_the_force_has_gone():
    """From the contacting state at 0.6 mm, retracting at 20 um/s: detached once the force falls
    below 0.3 % of its peak, before the gap limit (0.15 L = 2.25 mm), and the record ends there."""
    s = preset("experiment-1").with_(gap="0.6 mm")
    res = Protocol(["retract at 20 um/s until detached"], s).run(initial="contact", mesh=80, samples=64)
    assert res.status == "detached", res.message
    force = res.force_N
    running = np.maximum.accumulate(force)
    assert force[-1] < DETACHED_FRACTION * running[-1]
    assert np.all(force[:-1] >= DETACHED_FRACTION * running[:-1])  # the first sample below ends it
    assert res.gap_m[-1] < 0.15 * s.radius * 0.9
    assert "0.3 % of its peak" in res.message and any("detached at" in e for e in res.events)


def test_a_retraction_past_the_gap_limit_says_so():
    s = preset("tension-change")  # 1.1 mm, non-contacting at T = 2.5 N/m
    res = Protocol(["retract at 100 um/s for 20 s"], s).run(mesh=40, samples=8)
    assert res.status == "gap_limit"
    assert res.gap_m[-1] == pytest.approx(0.15 * s.radius, rel=1e-9)
    assert "gap limit 2.25 mm" in res.message


def test_statuses_and_their_meanings_are_in_the_help(capsys):
    assert main(["lab", "run", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for name in STATUSES:
        assert f" {name} " in text
    assert "below 0.3 % of its peak" in text and "gap limit" in text
    assert main(["lab", "examples", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "lab run" not in text.split("exit status:")[1] and "1 an internal error" in text
