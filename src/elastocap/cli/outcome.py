"""What a command's outcome means: exit statuses, bad input, one-line messages.

* exit status 0: done; 1: a run that did not complete (the command's ``EXIT_1``), or an
  unexpected error; 2: bad input (:data:`EXIT_STATUS`, :func:`exit_status_help`);
* bad input is a :class:`UsageError` or a ``ValueError`` the package raises on purpose
  (:func:`is_bad_input`); anything else is an internal error;
* every message is one line (:func:`one_line`).
"""

from __future__ import annotations

import os
import re

__all__ = [
    "EXIT_OK",
    "EXIT_INCOMPLETE",
    "EXIT_USAGE",
    "EXIT_INTERRUPTED",
    "EXIT_STATUS",
    "DEBUG_ENV",
    "UsageError",
    "exit_status_help",
    "is_bad_input",
    "one_line",
]

#: exit statuses of every subcommand
EXIT_OK, EXIT_INCOMPLETE, EXIT_USAGE = 0, 1, 2
#: exit status after Ctrl-C (128 + SIGINT, the shell's convention)
EXIT_INTERRUPTED = 130
#: what each status means (status 1 is refined by a command's ``EXIT_1``)
EXIT_STATUS = {
    EXIT_OK: "done",
    EXIT_INCOMPLETE: "a run that did not complete, or an internal error (one line on stderr)",
    EXIT_USAGE: "bad input: a one-line message naming the option, file or key",
}
#: environment variable that makes unexpected errors print their traceback
DEBUG_ENV = "ELASTOCAP_DEBUG"


class UsageError(Exception):
    """Bad input detected by a command; printed as one line, exit status 2."""


def exit_status_help(meaning_of_1: str | None = None) -> str:
    """The exit-status paragraph of a subcommand's ``--help``."""
    one = f"{meaning_of_1}, or an internal error" if meaning_of_1 else "an internal error (one line on stderr)"
    return (
        f"exit status: {EXIT_OK} {EXIT_STATUS[EXIT_OK]}; {EXIT_INCOMPLETE} {one}; "
        f"{EXIT_USAGE} {EXIT_STATUS[EXIT_USAGE]}."
    )


def one_line(text: str) -> str:
    """``text`` on one line (line breaks and the indentation around them become one space)."""
    return re.sub(r"\s*\n\s*", " ", str(text).strip()) or "(no message)"


_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def is_bad_input(exc: BaseException) -> bool:
    """Bad input by the package's convention: a ``ValueError`` the package raised on purpose.

    elastocap refuses bad input with ``raise ValueError(...)`` naming the parameter.  A
    ``ValueError`` that escapes from numpy, scipy or another library (its innermost frame is
    outside the package), one raised by a builtin inside the package (``math.sqrt`` of a
    negative number: "math domain error"), or a ``LinAlgError`` (a singular matrix) is a
    numerical failure, not bad input.
    """
    import linecache

    import numpy as np

    if isinstance(exc, UsageError):
        return True
    if not isinstance(exc, ValueError) or isinstance(exc, np.linalg.LinAlgError):
        return False
    tb = exc.__traceback__
    if tb is None:
        return True
    while tb.tb_next is not None:
        tb = tb.tb_next
    filename = os.path.abspath(tb.tb_frame.f_code.co_filename)
    if not filename.startswith(_PACKAGE_DIR + os.sep):
        return False
    return linecache.getline(filename, tb.tb_lineno).lstrip().startswith("raise")


def caused_by_interrupt(exc: BaseException) -> bool:
    """True if a ``KeyboardInterrupt`` is among the causes or contexts of ``exc``."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False
