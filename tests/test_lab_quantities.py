"""Quantity strings are parsed by one strict grammar at every entry point, never evaluated.

Entry points: ``PhysicalSystem(...)`` and ``to_si`` (Python), ``[system]`` keys, ``[run]
detach_gap`` and step sentences of protocol files, and ``lab --gap/--tension``.  Every refusal
is a ValueError naming the parameter (Python) or one line naming the file and key or step
(exit status 2).
"""

from __future__ import annotations

import math
import subprocess
import sys
import time

import pint
import pytest

from elastocap.cli import main
from elastocap.lab import PhysicalSystem, parse_step, preset
from elastocap.lab.files import read_protocol
from elastocap.lab.units import MAX_QUANTITY_LENGTH, parse_quantity, to_si

BASE = '[system]\npreset = "experiment-1"\n'


# ------------------------------------------------------------------ the grammar
@pytest.mark.parametrize(
    "text, kind",
    [
        ("0.62 mm", "length"),
        ("5um", "length"),
        ("5 µm", "length"),
        ("5 μm", "length"),
        (".5e-3 m", "length"),
        ("+7.8 uL", "volume"),
        ("7.8 mm^3", "volume"),
        ("7.8 mm**3", "volume"),
        ("4.9 N/m", "tension"),
        ("4900 mN / m", "tension"),
        ("2 N m^-1", "tension"),
        ("2 N*m^-1", "tension"),
        ("0.15 Pa*s", "viscosity"),
        ("0.15 Pa s", "viscosity"),
        ("150 cP", "viscosity"),
        ("1 kg/m/s", "viscosity"),
        ("10 minutes", "time"),
        ("1 h", "time"),
        ("1.5E3 ms", "time"),
        ("23.5 deg", "angle"),
        ("23.5 °", "angle"),
        ("0.3 mJ/m^2", "energy_per_area"),
        ("5 um/s", "speed"),
        ("2.7 g", "mass"),
        ("26 mN", "force"),
        ("200 kPa", "modulus"),
    ],
)
def test_valid_quantities_agree_with_pints_own_parser(text, kind):
    """The oracle is pint's expression parser, safe on these trusted strings."""
    ureg = pint.UnitRegistry()
    from elastocap.lab.units import KINDS

    want = ureg.Quantity(text.replace("°", "degree")).to(KINDS[kind][1]).magnitude
    assert to_si("x", text, kind) == pytest.approx(want, rel=1e-14)


@pytest.mark.parametrize(
    "text, why",
    [
        ("10**400 mm", "arithmetic is not read"),
        ("2*3 mm", "'*3 mm'"),
        ("(5) mm", "does not start with a number"),
        ("5 (mm)", "arithmetic is not read"),
        ("5 mm)", "arithmetic is not read"),
        ("__import__('os') mm", "does not start with a number"),
        ("1e400 mm", "not a finite number"),
        ("1e3000000 m", "not a finite number"),
        ("1e-400 mm", "too small to represent"),
        ("inf mm", "does not start with a number"),
        ("nan mm", "does not start with a number"),
        ("1_000 um", "'_' is not a unit"),
        ("0x10 mm", "'x' is not a unit"),
        ("5 blorps", "'blorps' is not a unit"),
        ("5 m/", "a unit is missing"),
        ("5 m^99999999", "powers of units must be integers"),
        ("5 m^0", "powers of units must be integers"),
        ("1" * 1000 + " mm", f"at most {MAX_QUANTITY_LENGTH} characters"),
    ],
)
def test_malformed_strings_name_the_parameter(text, why):
    t0 = time.perf_counter()
    with pytest.raises(ValueError) as err:
        PhysicalSystem(**{**_fields(), "gap": text})
    assert time.perf_counter() - t0 < 1.0
    assert str(err.value).startswith("`gap` must be ") and why in str(err.value), str(err.value)


@pytest.mark.parametrize(
    "text, why", [("10**10**10 mm", "arithmetic is not read"), ("1" * 100_000 + " mm", "at most 64 characters")]
)
def test_strings_that_cost_an_evaluator_minutes_are_refused_at_once(text, why):
    """``"10**10**10 mm"`` (13 characters) hung pint's evaluator and 100 000 digits took minutes:
    run them in a child process so that a regression fails by its timeout instead of hanging."""
    code = (
        "import sys, time\nfrom elastocap.lab import preset\ns = preset('experiment-1')\n"
        "t = time.perf_counter()\ntry:\n    s.with_(gap=sys.stdin.read())\n"
        "except ValueError as e:\n    print(f'{time.perf_counter() - t:.3f}', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], input=text, capture_output=True, text=True, timeout=60)
    seconds, message = out.stdout.split(" ", 1)
    assert message.startswith("`gap` must be") and why in message and float(seconds) < 0.5


def test_parse_quantity_returns_the_number_and_the_unit():
    value, unit = parse_quantity("gap", "0.62 mm")
    assert value == 0.62 and str(unit) == "millimeter"
    assert parse_quantity("tension", " 0.1 ") == (0.1, None)


def _fields(**kw):
    return {
        "surface_tension": "32.1 mN/m",
        "contact_angle": "23.5 deg",
        "tension": "4.9 N/m",
        "volume": "7.8 uL",
        "radius": "15 mm",
        "gap": "0.75 mm",
        "viscosity": "0.15 Pa*s",
        **kw,
    }


# --------------------------------------------------------------- physical ranges
@pytest.mark.parametrize(
    "key, value",
    [
        ("gap", "1e-30 m"),
        ("gap", "1e308 km"),
        ("tension", "1e300 N/m"),
        ("tension", "1e-300 N/m"),
        ("volume", "1e-300 m^3"),
        ("volume", "1e40 L"),
        ("radius", "1e-300 m"),
        ("viscosity", "1e300 Pa*s"),
        ("surface_tension", "1e-300 N/m"),
        ("youngs_modulus", "1e300 Pa"),
        ("thickness", "1e-300 m"),
        ("adhesion_energy", "1e300 J/m^2"),
        ("contact_angle", "50 %"),
    ],
)
def test_absurd_system_values_are_refused_naming_the_key(tmp_path, capsys, key, value):
    with pytest.raises(ValueError, match=f"`{key}` must be"):
        PhysicalSystem(**_fields(**{key: value}))
    path = tmp_path / "p.toml"
    path.write_text(f'steps = ["hold for 1 s"]\n{BASE}{key} = "{value}"\n', encoding="utf-8")
    assert main(["lab", "run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"protocol file {str(path)!r}: [system] `{key}` must be" in err[0], err
    assert not (tmp_path / "p.nc").exists()


@pytest.mark.parametrize(
    "step, names",
    [
        ("hold for 1e300 s", ["'duration'", "1e+08 s"]),
        ("hold for 1e-300 s", ["'duration'", "1e-06"]),
        ("hold at 1e-30 m for 1 s", ["'gap'"]),
        ("hold at 0 mm for 1 s", ["'gap'"]),
        ("lower 1e-300 um every 1 s 3 times", ["'distance'"]),
        ("retract at 1e300 m/s until detached", ["'speed'"]),
        ("ramp tension to 1e-300 N/m over 1 s", ["'tension'"]),
        ("lift a 1e300 kg load until detached", ["'load'"]),
        ("hold for " + "9" * 100_000 + " s", ["at most 200 characters"]),
        ("retract at 1e-12 m/s until detached", ["would last 1.5e+09 s", "more than 1e+08 s"]),
        ("ramp tension to 1e-7 N/m over 1 s", ["Gamma", "above 1e+09"]),
    ],
)
def test_absurd_steps_are_refused_naming_the_step_number_and_text(tmp_path, capsys, step, names):
    path = tmp_path / "p.toml"
    path.write_text(f'steps = ["hold for 1 s", "{step}"]\n{BASE}', encoding="utf-8")
    with pytest.raises(ValueError) as err:
        read_protocol(path)
    message = str(err.value)
    assert message.startswith(f"protocol file {str(path)!r}: steps[1]") and step[:30] in message, message
    for name in names:
        assert name in message, message
    assert main(["lab", "run", str(path)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_a_step_found_impossible_during_the_run_names_file_and_step(tmp_path, capsys):
    """Where the run decides the gap (after a sharp-rise lowering) a step is compiled when it is
    reached: still exit 2 naming the file and the step."""
    path = tmp_path / "p.toml"
    path.write_text(
        'steps = ["lower 5 um every 1 s 2 times until the force rises sharply", '
        '"lower to 0.5 mm at 1e-12 m/s"]\n' + BASE + "[run]\ncells = 40\n",
        encoding="utf-8",
    )
    assert main(["lab", "run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"protocol file {str(path)!r}: steps[1] 'lower to 0.5 mm" in err[0], err
    assert "more than 1e+08 s" in err[0]


@pytest.mark.parametrize(
    "value, why",
    [('"1e-30 m"', "from 1e-10 to 1000 m"), ('"1e400 m"', "not a finite"), ('"10**10 m"', "arithmetic is not read")],
)
def test_detach_gap_is_parsed_and_bounded(tmp_path, value, why):
    path = tmp_path / "p.toml"
    path.write_text(f'steps = ["hold for 1 s"]\n{BASE}[run]\ndetach_gap = {value}\n', encoding="utf-8")
    with pytest.raises(ValueError, match="detach_gap") as err:
        read_protocol(path)
    assert why in str(err.value) and "[run]" in str(err.value)


def test_a_missing_starting_equilibrium_is_refused_before_running(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(
        f'steps = ["hold for 1 s"]\n{BASE}gap = "0.2 mm"\n[run]\ninitial = "noncontact"\n', encoding="utf-8"
    )
    with pytest.raises(ValueError, match=r"\[run\] `initial`: no stable noncontact equilibrium"):
        read_protocol(path)


# ----------------------------------------------------- bare numbers are SI everywhere
def test_bare_numbers_are_si_in_files_strings_and_on_the_command_line(tmp_path, capsys):
    paths = []
    for i, text in enumerate(["tension = 0.1", 'tension = "0.1"', 'tension = "0.1 N/m"', 'tension = "100 mN/m"']):
        path = tmp_path / f"p{i}.toml"
        path.write_text(f'steps = ["hold for 1 s"]\n{BASE}{text}\n', encoding="utf-8")
        paths.append(path)
    tensions = {read_protocol(p)[0].system.tension for p in paths}
    assert len(tensions) == 1 and math.isclose(tensions.pop(), 0.1, rel_tol=1e-15)
    outs = []
    for value in ("0.1", "0.1 N/m", "100 mN/m"):
        assert main(["lab", "--preset", "experiment-1", "--tension", value, "--json"]) == 0
        outs.append(capsys.readouterr().out)
    assert outs[0] == outs[1] == outs[2]
    assert preset("experiment-1").with_(gap="0.0006").gap == 0.0006


@pytest.mark.parametrize(
    "argv, names",
    [
        (["--gap", "10**10**10 mm"], ["--gap:", "arithmetic is not read"]),
        (["--gap", "1e-30 m"], ["--gap:", "from 1e-10 to 1000 m"]),
        (["--tension", "3 mm"], ["--tension:", "must be a tension"]),
        (["--tension", "1e-7"], ["Gamma", "above 1e+09"]),
    ],
)
def test_lab_options_are_parsed_like_file_keys(capsys, argv, names):
    assert main(["lab", "--preset", "experiment-1", *argv]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if "warning:" not in ln]
    assert len(err) == 1 and all(n in err[0] for n in names), err


def test_step_quantities_use_the_same_parser():
    assert parse_step("hold at 0.5 mm for 10 s").si("gap") == pytest.approx(5e-4)
    assert parse_step("lower to 0.5 mm at 0.1 mm/s").si("speed") == pytest.approx(1e-4)
    with pytest.raises(ValueError, match="'blorps' is not a unit"):
        parse_step("hold for 10 blorps")


@pytest.mark.parametrize(
    "extra, names",
    [
        (
            'gap = "1 um"\n',
            [
                "[run] `initial` = 'flat'",
                "pi H_inf > 1",
                f"above V/(pi L^2) = {7.8e-9 / (math.pi * 0.015**2) * 1e3:.4g} mm",
            ],
        ),
        ('[run]\ndetach_gap = "0.1 mm"\n', ["[run] `detach_gap` = '0.1 mm'", "above the starting gap 0.75 mm"]),
        ('gap = "3 mm"\n', ["`detach_gap` (the gap limit, 2.25 mm; default 0.15 L", "above the starting gap 3 mm"]),
        ("gap = inf\n", ["[system] `gap` must be finite in SI units (m), got inf."]),
    ],
)
def test_a_start_the_run_cannot_take_is_refused_before_running(tmp_path, capsys, extra, names):
    """A flat start whose drop floods the clamp, or a gap limit at or below the starting gap, used
    to fail inside the run without naming the file."""
    path = tmp_path / "p.toml"
    path.write_text(f'steps = ["hold for 1 s"]\n{BASE}{extra}', encoding="utf-8")
    assert main(["lab", "run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"protocol file {str(path)!r}: " in err[0], err
    for name in names:
        assert name in err[0], err[0]
