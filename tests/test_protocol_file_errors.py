"""Every mistake in a protocol file is one line naming the file, the key or step, and what is allowed."""

import pytest

from elastocap.cli import main
from elastocap.lab.files import read_protocol

BASE = '[system]\npreset = "experiment-2"\n'


@pytest.mark.parametrize(
    "text, names",
    [
        ('protocol = "hold for 1 s"\n' + BASE, ["`protocol` must be a table"]),
        ('run = [1, 2]\nsteps = ["hold for 1 s"]\n' + BASE, ["`run` must be a table"]),
        ('system = "tension-change"\nsteps = ["hold for 1 s"]\n', ["`system` must be a table"]),
        ('steps = ["hold for 1 s"]\n' + BASE + '[run]\ncells = "abc"\n', ["[run] cells", "integer from 10 to 20000"]),
        ('steps = ["hold for 1 s"]\n' + BASE + '[run]\nrtol = "abc"\n', ["[run] rtol", "from 1e-13 to 0.1"]),
        ('steps = ["hold for 1 s"]\n' + BASE + "[run]\nsamples = 2.7\n", ["[run] samples", "integer", "2.7"]),
        ('steps = ["hold for 1 s"]\n' + BASE + "[run]\nsamples = true\n", ["[run] samples"]),
        ('steps = ["hold for 1 s"]\n' + BASE + '[run]\ninitial = "sideways"\n', ["[run] initial", "'flat'"]),
        ('steps = ["hold for 1 s"]\n' + BASE + '[run]\ndetach_gap = "3 s"\n', ["[run]", "detach_gap"]),
        ('steps = ["hold for 1 s", "hold for 1e400 s"]\n' + BASE, ["steps[1]", "1e400", "finite"]),
        ('steps = ["hold for 1 s", "jump"]\n' + BASE, ["steps[1]", "'jump'", "Valid examples"]),
        ('steps = ["lower 1 nm every 1 ms for 1 hour"]\n' + BASE, ["3.6e+06 stairs", "at most 10000"]),
        ('steps = ["lower 1 um every 1 s 20000 times"]\n' + BASE, ["2e+04 stairs"]),
        ("steps = []\n" + BASE, ["`steps` must be a non-empty list"]),
        ('steps = ["hold for 1 s"]\n[system]\npreset = "nope"\n', ["[system] preset", "experiment-1"]),
        ('steps = ["hold for 1 s"]\n[system]\npreset = 3\n', ["[system] preset"]),
        ('steps = ["hold for 1 s"]\n[protocol]\nsteps = ["hold for 2 s"]\n' + BASE, ["not both"]),
        ('steps = ["hold for 1 s"]\n[protocol]\nstep = ["hold for 2 s"]\n' + BASE, ["[protocol]", "step"]),
    ],
)
def test_bad_protocol_files_get_one_line_naming_file_and_key(tmp_path, capsys, text, names):
    path = tmp_path / "p.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError) as err:
        read_protocol(path)
    message = str(err.value)
    assert message.startswith(f"protocol file {str(path)!r}: ") and "\n" not in message
    for name in names:
        assert name in message, message
    assert main(["lab", "run", str(path)]) == 2
    cli = capsys.readouterr().err
    assert cli == f"elastocap: error: {message}\n" and not (tmp_path / "p.nc").exists()


@pytest.mark.parametrize(
    "make, why",
    [
        (lambda p: p.mkdir(), "is a directory"),
        (lambda p: p.write_text('steps = ["hold for 1 s"]\n' + BASE, encoding="utf-16"), "UTF-16"),
        (lambda p: p.write_bytes(b'steps = ["hold \xe9"]\n'), "not UTF-8"),
        (lambda p: None, "does not exist"),
    ],
)
def test_unreadable_protocol_files(tmp_path, capsys, make, why):
    path = tmp_path / "p.toml"
    make(path)
    assert main(["lab", "run", str(path)]) == 2
    err = capsys.readouterr().err
    assert why in err and str(path) in err and len(err.splitlines()) == 1


def test_an_empty_file_name_is_refused(capsys):
    assert main(["lab", "run", ""]) == 2
    assert capsys.readouterr().err == "elastocap: error: lab run: FILE must be the name of a protocol file, got ''\n"
    with pytest.raises(ValueError, match="give the name of a TOML file"):
        read_protocol("")


def test_valid_run_options_keep_their_types(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(
        'steps = ["hold for 1 s"]\n' + BASE + "[run]\ncells = 40\nsamples = 3\nrtol = 1e-7\n"
        'initial = "noncontact"\ndetach_gap = "2 mm"\n',
        encoding="utf-8",
    )
    _, options = read_protocol(path)
    assert options == {"cells": 40, "samples": 3, "rtol": 1e-7, "initial": "noncontact", "detach_gap": "2 mm"}
    path.write_text('\ufeffsteps = ["hold for 1 s"]\n' + BASE, encoding="utf-8")  # a BOM is tolerated
    assert read_protocol(path)[1] == {}


def test_protocol_run_refuses_absurd_sample_counts():
    from elastocap.lab import Protocol, preset

    proto = Protocol(["hold for 1 s"], preset("experiment-2"))
    for samples in (0, 2.7, 10**6, True):
        with pytest.raises(ValueError, match="`samples` must be an integer from 1 to 100000"):
            proto.run(samples=samples)


def test_film_thickness_key_reaches_the_system(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text(
        'steps = ["hold for 1 s"]\n[system]\npreset = "experiment-1"\nfilm_thickness = "20 nm"\n', encoding="utf-8"
    )
    protocol, _ = read_protocol(path)
    assert protocol.system.film_thickness == pytest.approx(20e-9)
    assert protocol.system.film == pytest.approx(20e-9 / protocol.system.vertical_scale)
    path.write_text(
        'steps = ["hold for 1 s"]\n[system]\npreset = "experiment-1"\nfilm_thickness = "-1 nm"\n', encoding="utf-8"
    )
    assert main(["lab", "run", str(path)]) == 2
    err = capsys.readouterr().err
    assert "film_thickness" in err and len(err.strip().splitlines()) == 1
