"""The ``elastocap`` command.

One module per subcommand (``elastocap.cli.<name>``), each exposing ``register(subparsers)``
which adds its parser and sets ``func``, and optionally ``EXIT_1``: what exit status 1 means for
it.  :mod:`.commands` builds the parser and runs a command (:func:`main`: every outcome reaches
the user there, in one place); :mod:`.outcome` says what the outcomes mean (exit statuses, bad
input, one-line messages).
"""

from .commands import (
    COMMANDS,
    _command_module,  # noqa: F401 - re-exported for the tests
    build_parser,
    exit_status_table,
    main,
)
from .outcome import (
    DEBUG_ENV,
    EXIT_INCOMPLETE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_STATUS,
    EXIT_USAGE,
    UsageError,
    exit_status_help,
)

__all__ = [
    "main",
    "build_parser",
    "COMMANDS",
    "exit_status_table",
    "exit_status_help",
    "UsageError",
    "EXIT_OK",
    "EXIT_INCOMPLETE",
    "EXIT_USAGE",
    "EXIT_INTERRUPTED",
    "EXIT_STATUS",
    "DEBUG_ENV",
]
