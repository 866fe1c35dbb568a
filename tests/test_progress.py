"""Progress on stderr: a bar in a terminal, one line per finished stage otherwise."""

import io
import re

import pytest

from elastocap._progress import StageProgress


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_lines_when_not_a_terminal():
    out = io.StringIO()
    p = StageProgress(2, stream=out)
    assert p.mode == "lines"
    p.stage("figure 9b", 4.1)
    p.stage("run simulate(1, 5)", 0.25, failed=True)
    p.close()
    lines = out.getvalue().splitlines()
    assert re.fullmatch(r"\[\s*\d+\.\d s\] figure 9b done \(4\.1 s\)", lines[0])
    assert re.fullmatch(r"\[\s*\d+\.\d s\] run simulate\(1, 5\) FAILED \(0\.2 s\)", lines[1])
    assert "\r" not in out.getvalue()


def test_bar_in_a_terminal():
    out = _Terminal()
    p = StageProgress(4, stream=out)
    assert p.mode == "bar"
    for k in range(4):
        p.stage(f"figure {k}", 0.1)
    p.close()
    text = out.getvalue()
    assert "\r" in text and "4/4" in text and "figure 3 done" in text
    assert not re.search(r"^\[\s*\d+\.\d s\]", text, re.M)


def test_off_writes_nothing_and_modes_are_checked():
    out = _Terminal()
    p = StageProgress(1, stream=out, mode="off")
    p.stage("x", 1.0)
    p.note("y")
    p.close()
    assert out.getvalue() == ""
    with pytest.raises(ValueError, match="mode"):
        StageProgress(1, mode="loud")
