"""``python -m elastocap.apidoc``: --help is help (not a file named so), a bad OUTPUT is one line, exit 2."""

import pytest

from elastocap import apidoc


def test_help_prints_usage_and_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        apidoc.main(["--help"])
    assert info.value.code == 0 and "usage: python -m elastocap.apidoc" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("output", ["missing/api.md", "."])
def test_an_output_that_cannot_be_written_is_one_line_exit_2_before_rendering(tmp_path, monkeypatch, capsys, output):
    """A missing directory used to end in a FileNotFoundError traceback naming the temporary file."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(apidoc, "render", lambda: pytest.fail("rendered before the path was checked"))
    with pytest.raises(SystemExit) as info:
        apidoc.main([output])
    err = capsys.readouterr().err.strip().splitlines()
    assert info.value.code == 2 and len(err) == 1 and err[0].startswith("python -m elastocap.apidoc: error: OUTPUT")
    assert ".tmp" not in err[0]


def test_a_good_output_gets_the_rendered_reference(tmp_path, monkeypatch):
    monkeypatch.setattr(apidoc, "render", lambda: "# API\n")
    assert apidoc.main([str(tmp_path / "api.md")]) == 0
    assert (tmp_path / "api.md").read_text() == "# API\n"
