"""Every default stated in ``--help`` is generated from the code, for every subcommand."""

import argparse
import re

import pytest

from elastocap.cli import _common, build_parser

#: options whose default lives in the library: the help must show exactly the library's value
LIBRARY_DEFAULTS = {
    ("simulate", "--cells"): ("elastocap.dynamics.mesh", "DEFAULT_CELLS"),
    ("simulate", "--rtol"): ("elastocap.dynamics.solver", "DEFAULT_RTOL"),
    ("equilibria", "--adhesion"): ("elastocap.params", "PAPER_ADHESION"),
    ("explore", "--output"): ("elastocap.explorer.page", "DEFAULT_OUTPUT"),
    ("explore", "--rows-per-decade"): ("elastocap.explorer.page", "DEFAULT_ROWS_PER_DECADE"),
    ("explore", "--cells"): ("elastocap.explorer.page", "DEFAULT_CELLS"),
}


def _parsers(parser, prog=()):
    yield prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, (*prog, name))


def _options():
    for prog, parser in _parsers(build_parser()):
        formatter = parser._get_formatter()
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._VersionAction, argparse._SubParsersAction)):
                continue
            yield prog, parser, action, formatter._expand_help(action) if action.help else ""


OPTIONS = list(_options())


def test_every_subcommand_is_walked():
    progs = {" ".join(p) for p, *_ in OPTIONS}
    assert {"equilibria", "simulate", "detach", "lab", "lab run", "lab examples", "sweep", "figure", "paper"} <= progs


@pytest.mark.parametrize(
    "prog, parser, action, text", OPTIONS, ids=[f"{' '.join(p)} {a.dest}" for p, _, a, _ in OPTIONS]
)
def test_stated_default_is_the_code_default(prog, parser, action, text):
    default = action.default
    has_default = default not in (None, False, [], argparse.SUPPRESS)
    stated = re.search(r"default:?\s*([^)]*)", text or "")
    if has_default and action.help:
        # a real default must reach the help through %(default)s, never be typed by hand
        assert "%(default)s" in action.help, f"{' '.join(prog)} {action.option_strings}: default {default!r} not shown"
        assert stated and stated.group(1).strip() == str(_common.resolve(default))
    elif stated:
        # a default described in words (e.g. 'CPU count'): no number may be typed by hand
        assert not re.search(r"\d", stated.group(1)), f"hand-typed default in {' '.join(prog)}: {text!r}"


@pytest.mark.parametrize("key", LIBRARY_DEFAULTS)
def test_library_defaults_reach_the_help(key, capsys):
    import importlib

    from elastocap.cli import main

    module, name = LIBRARY_DEFAULTS[key]
    value = getattr(importlib.import_module(module), name)
    command, option = key
    action = next(a for p, _, a, _ in OPTIONS if p == (command,) and option in a.option_strings)
    assert _common.resolve(action.default) == value
    assert main([command, "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert re.search(rf"{re.escape(option)} \S+ .*?\(default: {re.escape(str(value))}\)", out)


def test_simulate_uses_the_cells_it_advertises():
    from elastocap.dynamics import default_mesh

    action = next(a for p, _, a, _ in OPTIONS if p == ("simulate",) and "--cells" in a.option_strings)
    assert default_mesh(1.0, 5.0).n == _common.resolve(action.default)


def test_library_defaults_are_those_of_the_functions_the_commands_call():
    import inspect

    from elastocap import params
    from elastocap.explorer import page
    from elastocap.physics import Physics
    from elastocap.statics import equilibria

    # `adhesion=None` means "not given": the physics' own default, the paper's W = 0
    assert inspect.signature(equilibria).parameters["adhesion"].default is None
    assert Physics().adhesion == params.PAPER_ADHESION
    options = inspect.signature(page.explorer_data).parameters
    assert options["rows_per_decade"].default == page.DEFAULT_ROWS_PER_DECADE
    assert options["cells"].default == page.DEFAULT_CELLS
