"""The README and the guide are true: their code runs, their commands parse, their durations are measured.

* every ```python block of README.md is executed, in order, each in a fresh namespace;
* every ```bash block is checked command by command: ``elastocap ...`` is parsed by the real
  parser (not run: the main job takes minutes), ``pip install -e ".[X]"`` names an extra that
  pyproject.toml defines, and nothing else appears;
* every duration stated in the prose of README.md, docs/guide.md and the ``--help`` of every
  subcommand either is a physical time (of an experiment or a protocol) or cites the
  ``benchmarks/`` script that measures it; the README carries the main-job time (or the
  ``<!-- main-job-time -->`` placeholder it is filled in at).
"""

import os
import re
import shlex
import tomllib

import pytest

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
README = os.path.join(ROOT, "README.md")
GUIDE = os.path.join(ROOT, "docs", "guide.md")


def _read(path):
    return open(path, encoding="utf-8").read()


def _blocks(text, lang):
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_readme_has_python_and_shell_blocks():
    text = _read(README)
    assert _blocks(text, "python") and _blocks(text, "bash")
    assert not re.findall(r"```(?!python|bash|\n)(\w+)", text), "a README block in a language no test runs"


@pytest.mark.parametrize("index", range(len(_blocks(_read(README), "python"))))
def test_readme_python_block_runs(index, capsys):
    code = _blocks(_read(README), "python")[index]
    exec(compile(code, f"README.md[python {index}]", "exec"), {"__name__": "__readme__"})
    assert capsys.readouterr().out.strip()


def _extras():
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as fh:
        return set(tomllib.load(fh)["project"].get("optional-dependencies", {}))


ALLOWED_SHELL = (
    re.compile(r"^python3 -m venv \.venv$"),
    re.compile(r"^\. \.venv/bin/activate$"),
    re.compile(r"^python -m pytest( -m slow)?$"),
    re.compile(r"^ruff (check|format --check)$"),
)


@pytest.mark.parametrize("index", range(len(_blocks(_read(README), "bash"))))
def test_readme_shell_block_commands_are_valid(index):
    from elastocap.cli import build_parser

    block = _blocks(_read(README), "bash")[index]
    for line in block.strip().splitlines():
        for cmd in (c.strip() for c in line.split("&&")):
            words = shlex.split(cmd)
            if words[:1] == ["elastocap"]:
                args = build_parser().parse_args(words[1:])  # UsageError on anything invalid
                assert getattr(args, "func", None), cmd
            elif words[:3] == ["pip", "install", "-e"]:
                m = re.fullmatch(r"\.(?:\[(\w+)\])?", words[3])
                assert m, cmd
                assert m.group(1) is None or m.group(1) in _extras(), f"unknown extra in {cmd!r}"
            else:
                assert any(p.match(cmd) for p in ALLOWED_SHELL), f"README command not checked: {cmd!r}"


# ----------------------------------------------------------------- durations
_UNIT = r"(?:ms|milliseconds?|s|sec|seconds?|min|minutes?|h|hours?)"
DURATION = re.compile(
    rf"(?:\b\d+(?:\.\d+)?(?:\s*[-–]\s*\d+(?:\.\d+)?)?\s*{_UNIT}\b(?!/)"
    r"|\b(?:a|one|a few|few|several|under a|within a|well under a)\s+(?:second|minute|hour)s?\b)",
    re.I,
)
#: words that mark a sentence as about physical time (an experiment, a protocol, the model's t*)
PHYSICAL = re.compile(
    r"t\*|time scale|\bhold|\blower|retract|ramp|\bwait|load|tension|experiment|"
    r"protocol|settl|stage|every|over|t_wait|t_hold",
    re.I,
)
BENCHMARK = re.compile(r"benchmarks/(\w+)\.py")


def _prose(text):
    text = re.sub(r"```.*?```", "", text, flags=re.S)  # code blocks are run, not read
    text = re.sub(r"^ {4}.*$", "", text, flags=re.M)  # indented shell examples
    text = re.sub(r"`[^`]*`", "CODE", text)  # inline code: commands and expressions
    return [s for s in re.split(r"(?<=[.!?])\s+|\n\s*\n|\n\s*[-|]", text) if s.strip()]


def _help_texts():
    import argparse

    from elastocap.cli import build_parser

    def walk(parser):
        yield parser.format_help()
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    yield from walk(sub)

    return "\n\n".join(walk(build_parser()))


def _unmeasured(sentences):
    bad = []
    for s in sentences:
        if not DURATION.search(s) or PHYSICAL.search(s):
            continue
        cited = BENCHMARK.findall(s)
        if not cited or not all(os.path.exists(os.path.join(ROOT, "benchmarks", f"{c}.py")) for c in cited):
            bad.append(" ".join(s.split()))
    return bad


@pytest.mark.parametrize("source", ["README.md", "docs/guide.md", "--help"])
def test_every_stated_duration_is_measured_by_a_benchmark(source):
    text = _help_texts() if source == "--help" else _read(os.path.join(ROOT, source))
    assert _unmeasured(_prose(text)) == [], f"{source}: durations without a benchmark"


def test_duration_scanner_catches_unmeasured_claims():
    claims = [
        "It does the same on coarser meshes in well under a minute.",
        "The run takes 124 s on two cores.",
        "About 20-50 ms per call.",
    ]
    assert _unmeasured(claims) == claims
    assert _unmeasured(["The run takes 124 s on two cores (benchmarks/cli.py)."]) == []
    assert _unmeasured(["Hold for 10 minutes, then retract."]) == []


def test_readme_states_the_main_job_time_or_keeps_its_placeholder():
    text = _read(README)
    quick = text.index("## Quick start")
    section = text[quick : text.index("\n## ", quick + 1)]
    filled = [s for s in _prose(section) if "paper" in s and DURATION.search(s) and BENCHMARK.search(s)]
    assert "<!-- main-job-time -->" in section or filled
    assert "under a minute" not in text
