"""docs/design.md is true: its Python blocks run (in order, each in a fresh namespace) and its shell
commands parse with the real parser."""

import os
import re
import shlex

import pytest

DOC = os.path.join(os.path.dirname(__file__), os.pardir, "docs", "design.md")


def _blocks(lang):
    return re.findall(rf"```{lang}\n(.*?)```", open(DOC, encoding="utf-8").read(), flags=re.S)


def test_the_chapter_has_python_and_shell_blocks():
    assert len(_blocks("python")) >= 3 and len(_blocks("bash")) >= 3


@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_design_doc_example_runs(index, capsys):
    code = _blocks("python")[index]
    exec(compile(code, f"docs/design.md[block {index}]", "exec"), {"__name__": "__main__"})
    assert capsys.readouterr().out.strip(), "each example prints something a reader can compare"


@pytest.mark.parametrize("index", range(len(_blocks("bash"))))
def test_design_doc_commands_parse(index):
    from elastocap.cli import build_parser

    for line in _blocks("bash")[index].strip().splitlines():
        words = shlex.split(line)
        assert words[0] == "elastocap", line
        args = build_parser().parse_args(words[1:])  # UsageError on anything invalid
        assert getattr(args, "func", None), line
