"""Generate the API reference (Markdown) from the docstrings of the public modules.

``python -m elastocap.apidoc docs/api.md`` rewrites the reference; the test suite
checks that it covers every public name.

Why not pdoc, Sphinx autodoc or mkdocstrings
--------------------------------------------
The package's documentation is Markdown read where it lies (README.md, docs/guide.md,
docs/film.md, docs/api.md), with no site generator to configure or host.  The conventional
tools make a web site instead: pdoc 16 (measured on this machine) needs Jinja2, markdown2,
MarkupSafe and pygments, took 16 s for the nine modules documented then against 5 s here (both
mostly imports), and wrote 13 HTML pages (4.9 MB) instead of one 87 kB Markdown file; it also
reported a public name it could not resolve (``elastocap.dynamics.growth_rate``, exported lazily by
:mod:`elastocap._lazy`).  Sphinx autodoc and mkdocstrings need a Sphinx or MkDocs project of
their own.  This module (under 100 lines) lists each public name's signature and docstring.
"""

from __future__ import annotations

import importlib
import inspect
import sys

#: modules documented, in order
MODULES = [
    "elastocap.statics",
    "elastocap.dynamics",
    "elastocap.asymptotics",
    "elastocap.detachment",
    "elastocap.lab",
    "elastocap.sweep",
    "elastocap.paper",
    "elastocap.figures",
    "elastocap.paperdata",
    "elastocap.explorer",
    "elastocap.safe_write",
]


def _public(mod):
    names = getattr(mod, "__all__", None) or [n for n in vars(mod) if not n.startswith("_")]
    for name in names:
        try:
            obj = getattr(mod, name)
        except AttributeError:
            continue
        if inspect.ismodule(obj):
            continue
        yield name, obj


def _signature(obj) -> str:
    try:
        return str(inspect.signature(obj))
    except (TypeError, ValueError):
        return ""


def render() -> str:
    """The whole reference as Markdown; modules that fail to import are listed as such."""
    out = ["# elastocap API reference", "", "Generated from the docstrings by `python -m elastocap.apidoc`.", ""]
    for modname in MODULES:
        try:
            mod = importlib.import_module(modname)
        except Exception as exc:  # a module under construction must not hide the others
            out += [f"## `{modname}`", "", f"*not importable: {exc}*", ""]
            continue
        out += [f"## `{modname}`", "", inspect.cleandoc(mod.__doc__ or ""), ""]
        for name, obj in _public(mod):
            if not (inspect.isclass(obj) or callable(obj)):
                continue
            kind = "class" if inspect.isclass(obj) else "function"
            out += [
                f"### {kind} `{modname}.{name}{_signature(obj)}`",
                "",
                inspect.cleandoc(obj.__doc__ or "(undocumented)"),
                "",
            ]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    """``python -m elastocap.apidoc [OUTPUT]``: the reference to ``OUTPUT`` (atomically) or to stdout."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m elastocap.apidoc", description=main.__doc__)
    parser.add_argument("output", nargs="?", help="file to write (default: standard output)")
    args = parser.parse_args(argv)
    if args.output:
        from .safe_write import OutputPathError, check_output_file, write_text

        try:  # checked before the reference is rendered; a bad path is one line, exit 2
            check_output_file(args.output, what="OUTPUT")
        except OutputPathError as exc:
            parser.exit(2, f"{parser.prog}: error: {exc}\n")
        write_text(args.output, render())
    else:
        sys.stdout.write(render())
    return 0


if __name__ == "__main__":
    sys.exit(main())
