"""docs/fit.md is true: its python blocks run (in order, in one namespace, in a fresh directory) and
its shell commands parse with the real parser."""

import os
import re
import shlex

FIT_MD = os.path.join(os.path.dirname(__file__), os.pardir, "docs", "fit.md")


def _blocks(lang):
    return re.findall(rf"```{lang}\n(.*?)```", open(FIT_MD, encoding="utf-8").read(), flags=re.S)


def test_fit_page_examples_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__main__"}
    blocks = _blocks("python")
    assert len(blocks) == 3
    for k, code in enumerate(blocks):
        exec(compile(code, f"docs/fit.md[block {k}]", "exec"), namespace)
        assert capsys.readouterr().out.strip(), f"block {k} prints something a reader can compare"


def test_fit_page_commands_parse():
    from elastocap.cli import build_parser

    (block,) = _blocks("bash")
    for line in block.strip().splitlines():
        words = shlex.split(line)
        assert words[0] == "elastocap"
        args = build_parser().parse_args(words[1:])
        assert args.func.__module__ == "elastocap.cli.fit"
