"""The figure registry: one entry per figure, everything it names exists; the layers import downwards."""

import ast
import inspect
from pathlib import Path

import pytest

from elastocap.figures import FIGURES, figure_entry

SRC = Path(__file__).resolve().parents[1] / "src" / "elastocap"


@pytest.mark.parametrize("name", list(FIGURES))
def test_every_entry_names_functions_that_exist_and_take_its_quick_options(name):
    entry = FIGURES[name]
    assert entry.name == name and entry.label.startswith(("fig:", "Ap:")) and len(entry.caption) > 30
    data, draw = entry.data_function(), entry.draw_function()
    assert callable(data) and callable(draw) and entry.draw_cost > 0
    for fn in (data, draw):
        assert set(entry.quick) <= set(inspect.signature(fn).parameters), (name, fn.__name__)
    units = entry._paperdata("units")
    if units is not None:  # the units take the data's arguments
        assert list(inspect.signature(units).parameters) == list(inspect.signature(data).parameters)
    assert entry.parameters(False) == {} and entry.parameters(True) == dict(entry.quick)


def test_unknown_names_are_refused_with_the_allowed_ones():
    with pytest.raises(ValueError, match="unknown figure '99'; allowed: 2a, 2b"):
        figure_entry("99")


def test_the_cli_lists_the_registry(capsys):
    from elastocap.cli import main

    assert main(["figure", "--help"]) == 0
    assert ", ".join(FIGURES)[:40] in " ".join(capsys.readouterr().out.split())


def _imports(path: Path, module: str, modules):
    """The elastocap modules ``path`` imports anywhere (top level or inside functions): for
    ``from X import name`` the submodule ``X.name`` if there is one, else ``X``."""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            for a in node.names:
                yield f"{target}.{a.name}" if f"{target}.{a.name}" in modules else target
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def _graph():
    modules = {}
    for path in SRC.rglob("*.py"):
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    edges = {m: {t for t in _imports(p, m, modules) if t in modules and t != m} for m, p in modules.items()}
    return modules, edges


@pytest.mark.parametrize(
    "packages",
    [("elastocap.figures", "elastocap.paperdata"), ("elastocap.explorer",), ("elastocap.paper", "elastocap.cli")],
)
def test_no_import_circle(packages):
    """No module of these packages reaches itself again through imports, local ones included, and
    paperdata never imports the figures (a package-level circle)."""
    modules, edges = _graph()
    for start in (m for m in modules if m.startswith(packages)):
        seen, todo = set(), list(edges[start])
        while todo:
            m = todo.pop()
            assert m != start, f"{start} imports itself back"
            if m not in seen:
                seen.add(m)
                todo.extend(edges[m])
    for m in (m for m in modules if m.startswith("elastocap.paperdata")):
        assert not any(
            t.startswith(("elastocap.figures", "elastocap.paper.", "elastocap.explorer")) or t == "elastocap.paper"
            for t in edges[m]
        ), m


@pytest.mark.parametrize("package", ["figures", "paperdata", "explorer", "cli"])
def test_package_init_only_re_exports(package):
    tree = ast.parse((SRC / package / "__init__.py").read_text(encoding="utf-8"))
    for node in tree.body:
        assert isinstance(node, (ast.Expr, ast.ImportFrom, ast.Import, ast.Assign)), (package, ast.dump(node)[:80])
        if isinstance(node, ast.Assign):
            assert [t.id for t in node.targets] == ["__all__"], package
