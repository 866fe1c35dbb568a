"""The example protocols shipped with the package, ``lab examples``, ``lab run`` and ``lab --preset``."""

import inspect
import json
import os
import re
import textwrap
import tomllib

import pytest

from elastocap.cli import main
from elastocap.lab import example_names, example_path, example_text, read_protocol

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
EXPECTED = {"experiment-1", "experiment-2", "experiment-3", "tension-change", "adhesion-test"}

#: shortening of the examples' steps for a fast run; each replacement must apply (else the
#: example changed and the shortened run would silently be the long one)
SHORTEN = {
    "experiment-1": [
        ("until the force rises sharply or 1 hour", "2 times"),
        ("hold for 10 minutes", "hold for 20 s"),
        ("retract at 5 um/s until detached", "retract at 5 um/s for 20 s"),
    ],
    "tension-change": [("hold for 5 minutes", "hold for 20 s")],
    "adhesion-test": [("until detached or 1 hour", "for 20 s")],
}


def test_the_paper_experiments_are_shipped():
    assert set(example_names()) == EXPECTED


def test_package_data_declares_the_protocols():
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as fh:
        data = tomllib.load(fh)["tool"]["setuptools"]["package-data"]
    assert data["elastocap.lab.protocols"] == ["*.toml"]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_parses_and_compiles(name):
    from elastocap.lab import PRESETS

    with example_path(name) as path:
        protocol, options = read_protocol(path)
    doc = tomllib.loads(example_text(name))
    base = PRESETS[doc["system"]["preset"]]
    assert protocol.system.tension == base.system.tension and protocol.system.volume == base.system.volume
    assert [s.text for s in protocol.steps] == doc["protocol"]["steps"]
    compiled = protocol.compile()
    assert compiled.t_end > 0 and len(compiled.boundaries) == len(protocol.steps) + 1
    assert options["initial"] in ("flat", "contact", "noncontact")
    if options["initial"] != "flat":
        protocol._initial(options["initial"])  # the requested starting equilibrium exists


def test_loading_protocol_follows_the_paper():
    """sec:expts: steps of a few um settling ~100 s, ~10 minutes hold, retraction at 5 um/s."""
    for i in (1, 2, 3):
        with example_path(f"experiment-{i}") as path:
            protocol, _ = read_protocol(path)
        stairs, hold, retract = protocol.steps
        assert stairs.kind == "stairs" and stairs.until == "sharp_rise"
        assert 1e-6 <= stairs.si("distance") <= 1e-5 and stairs.si("period") == pytest.approx(100.0)
        assert hold.kind == "hold" and hold.si("duration") == pytest.approx(600.0)
        assert retract.kind == "move" and retract.si("speed") == pytest.approx(5e-6) and retract.until == "detached"
        # it starts non-contacting just above the lower fold, so the lowering reaches contact
        from elastocap.statics import fold_points

        lower = min(f.hinf for f in fold_points(protocol.system.gamma))
        assert lower < protocol.system.hinf < 1.1 * lower


def test_the_documented_example_is_the_shipped_file():
    import elastocap.lab

    text = example_text("experiment-1")
    guide = open(os.path.join(ROOT, "docs", "guide.md"), encoding="utf-8").read()
    assert f"```toml\n{text}```" in guide
    literal = inspect.cleandoc(elastocap.lab.__doc__).split("::\n", 1)[1]
    assert textwrap.dedent(literal).strip() == text.strip()


def test_examples_list_print_and_copy(tmp_path, capsys):
    assert main(["lab", "examples"]) == 0
    out = capsys.readouterr().out
    assert all(re.search(rf"^{n}\s+\S", out, flags=re.M) for n in EXPECTED)
    assert main(["lab", "examples", "tension-change"]) == 0
    assert capsys.readouterr().out == example_text("tension-change")
    target = tmp_path / "copy.toml"
    assert main(["lab", "examples", "adhesion-test", "-o", str(target)]) == 0
    assert target.read_text() == example_text("adhesion-test")
    assert not [p for p in os.listdir(tmp_path) if p != "copy.toml"], "no temporary left behind"
    assert main(["lab", "examples", "nope"]) == 2
    assert "allowed: adhesion-test" in capsys.readouterr().err


def test_lab_run_help_points_to_the_format(capsys):
    assert main(["lab", "run", "--help"]) == 0
    out = capsys.readouterr().out
    for text in ("[system]", "[protocol]", "[run]", "docs/guide.md", "lab examples", "--example", "seconds"):
        assert text in out


def test_lab_run_needs_a_file_or_an_example(capsys):
    assert main(["lab", "run"]) == 2
    assert main(["lab", "run", "x.toml", "--example", "experiment-1"]) == 2
    assert main(["lab", "run", "--example", "nope"]) == 2


def _shortened(name, tmp_path):
    text = example_text(name).replace("cells = 320", "cells = 80")
    for old, new in SHORTEN[name]:
        assert old in text, f"{name}: {old!r} no longer in the example"
        text = text.replace(old, new)
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("name", sorted(SHORTEN))
def test_shortened_example_runs_until_done_or_its_first_failure(name, tmp_path, capsys):
    """Exit 0 when the protocol ends, 1 with a clear message (in seconds) when it stops early."""
    path = _shortened(name, tmp_path)
    out_nc = tmp_path / "out.nc"
    rc = main(["lab", "run", str(path), "-o", str(out_nc), "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert rc == (0 if summary["completed"] else 1)
    assert out_nc.exists(), "the (partial) record is written either way"
    assert summary["time_unit"] == "s"
    # every time in the message is in seconds, and the stop time agrees with the record
    assert not re.search(r"\bt(_end)? = [-+\d.e]+(?![-+\d.e]| s\b)", summary["message"])
    import xarray as xr

    with xr.open_dataset(out_nc) as ds:
        assert float(ds.time[-1]) == pytest.approx(summary["t_stop_s"])
        assert ds.time.attrs["units"] == "s"
    rc2 = main(["lab", "run", str(path), "-o", str(out_nc)])
    text = capsys.readouterr().out
    assert rc2 == rc
    status = text.strip().splitlines()[-1]
    if rc:
        assert re.match(
            r"status: (failed|flooded|detached) at t = [\d.e+-]+ s in step \d+ \('.+'\): .+"
            r"; partial record written to ",
            status,
        ), status
    else:
        assert status.startswith("status: completed at t = ")


def test_message_in_seconds():
    from elastocap.cli.lab import message_in_seconds

    assert message_in_seconds("reached t_end = 0.5", 400.0) == "reached t_end = 200 s"
    assert (
        message_in_seconds("gap closed (H <= 0) near t = 2.5e-3; 12 consecutive rejected steps", 400.0)
        == "gap closed (H <= 0) near t = 1 s; 12 consecutive rejected steps"
    )
    assert message_in_seconds("H_inf reached 3.5 at t = 1", 10.0) == "H_inf reached 3.5 at t = 10 s"
    done = "gap closed near t = 60.0774 s"
    assert message_in_seconds(done, 400.0) == done  # seconds stay seconds


def test_preset_header_shows_the_overrides_not_the_preset_values(capsys):
    assert main(["lab", "--preset", "experiment-1", "--gap", "0.6 mm", "--tension", "5 N/m"]) == 0
    out = capsys.readouterr().out
    head = out.splitlines()[0]
    assert "T = 5 N/m (preset: 4.9 N/m)" in head and "h_inf = 0.6 mm (preset: 0.75 mm)" in head
    assert "(paper: 1100)" not in out  # the paper's Gamma belongs to T = 4.9 N/m
    assert main(["lab", "--preset", "experiment-1", "--gap", "0.6 mm", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["paper_gamma"] == 1100 and rep["changed"] == ["gap"]
    assert main(["lab", "--preset", "experiment-1"]) == 0
    assert capsys.readouterr().out.splitlines()[0].endswith("(paper: Gamma = 1100)")
