"""Output files that are either complete or absent: up-front path checks and atomic writes.

Every file elastocap writes -- NetCDF results (:meth:`elastocap.dynamics.Result.to_netcdf`,
:meth:`elastocap.lab.ProtocolResult.to_netcdf`), figures, the pages of
:func:`elastocap.paper.reproduce` -- goes through :func:`atomic_path` (the files of a sweep
store follow the same steps relative to the store's directory, never through a link:
:class:`elastocap.sweep.fs.StoreDir`): the data are written to a temporary file *in the same directory*, flushed
to disk (``fsync``), renamed onto the final name (``os.replace``, atomic on POSIX) and the
directory entry is flushed too.  A process killed at any moment therefore leaves at the final
name either what was there before or the complete new file, never a half-written one; at most a
hidden temporary ``.NAME.<random>.tmp`` remains next to it.

Permissions: a new file gets the mode the umask gives (``0o666 & ~umask``); a file that is
replaced keeps its permission bits (a ``0600`` file stays ``0600``; set-id and sticky bits are
not carried over to new content).  A symbolic link at the output path is written through: its
target is replaced (keeping the target's mode) and the link stays as it is.

:func:`check_output_file` and :func:`check_output_dir` answer, *before* any computation, whether
a file or directory can be created at a path (missing directory, a directory where a file is
wanted, no permission, a file system such as ``/proc`` that accepts no new files), with a
one-line :class:`OutputPathError` (a ``ValueError``) that names the path and the reason.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
from pathlib import Path

__all__ = [
    "OutputPathError",
    "NoSpaceError",
    "no_space",
    "check_output_file",
    "check_output_dir",
    "atomic_path",
    "write_bytes",
    "write_text",
    "fsync_dir",
    "TEMP_SUFFIX",
    "TEMP_STEM_CHARS",
]

#: suffix of the temporary files (hidden, next to the final name) that :func:`atomic_path` uses
TEMP_SUFFIX = ".tmp"


class OutputPathError(ValueError):
    """An output path that cannot be written (bad input: the message names path and reason)."""


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


#: longest part of the final name kept in a temporary name (which must fit the file system's limit)
TEMP_STEM_CHARS = 80


def _check_name_length(p: Path, what: str, path) -> None:
    try:
        limit = os.pathconf(p.parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        return
    if len(os.fsencode(p.name)) > limit:
        raise OutputPathError(
            f"{what} {str(path)!r}: the file name is longer than the {limit} bytes this file system allows."
        )


def _probe_directory(directory: Path, what: str, path) -> None:
    """Create and remove a file in ``directory``: the only reliable test that writing works."""
    probe = directory / f".elastocap-probe-{secrets.token_hex(6)}{TEMP_SUFFIX}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as exc:
        raise OutputPathError(
            f"{what} {str(path)!r}: cannot create files in directory {str(directory)!r} ({_reason(exc)})."
        ) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)


def check_output_file(path, *, what: str = "output") -> Path:
    """Check that a file can be written at ``path``; return it as a :class:`~pathlib.Path`.

    Parameters
    ----------
    path : str or os.PathLike
        The file to be written (it may exist: it will be replaced atomically).
    what : str
        How the path is named in the message (an option such as ``"-o/--output"``).

    Returns
    -------
    pathlib.Path
        The path with symbolic links resolved (where the file will really be written).

    Raises
    ------
    OutputPathError
        Empty path, a directory or anything but a regular file at ``path`` (a device such
        as ``/dev/null``, a pipe), a parent that does not exist or is not a directory, a
        read-only existing file, a name too long for the file system, or a directory that
        accepts no new files.
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise OutputPathError(f"{what} must be a file name, got {path!r}.")
    p = Path(path)
    _check_name_length(p, what, path)
    try:
        return _check_file(p, what, path)
    except OSError as exc:  # a path the system cannot even look at
        raise OutputPathError(f"{what} {str(path)!r}: {_reason(exc)}.") from None


def _check_file(p: Path, what: str, path) -> Path:
    if p.is_dir():
        raise OutputPathError(f"{what} {str(path)!r} is a directory; give a file name.")
    if p.exists() and not p.is_file():
        raise OutputPathError(
            f"{what} {str(path)!r} is not a regular file (a device, pipe or socket); give a file name."
        )
    p = _real(p)
    parent = p.parent
    if not parent.exists():
        raise OutputPathError(f"{what} {str(path)!r}: directory {str(parent)!r} does not exist.")
    if not parent.is_dir():
        raise OutputPathError(f"{what} {str(path)!r}: {str(parent)!r} is not a directory.")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputPathError(f"{what} {str(path)!r} exists and is read-only.")
    _probe_directory(parent, what, path)
    return p


def check_output_dir(path, *, what: str = "output directory") -> Path:
    """Check that ``path`` is, or can be created as, a directory that accepts new files.

    Nothing is created.  Raises :class:`OutputPathError` (see :func:`check_output_file`).
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise OutputPathError(f"{what} must be a directory name, got {path!r}.")
    p = Path(path)
    _check_name_length(p, what, path)
    try:
        return _check_dir(p, what, path)
    except OSError as exc:
        raise OutputPathError(f"{what} {str(path)!r}: {_reason(exc)}.") from None


def _check_dir(p: Path, what: str, path) -> Path:
    if p.exists():
        if not p.is_dir():
            raise OutputPathError(f"{what} {str(path)!r} exists and is not a directory.")
        _probe_directory(p, what, path)
        return p
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise OutputPathError(f"{what} {str(path)!r}: directory {str(parent)!r} does not exist.")
    _probe_directory(parent, what, path)
    return p


def _real(path: Path) -> Path:
    """``path`` with symbolic links resolved: a link is written through, not replaced."""
    return Path(os.path.realpath(path))


def fsync_dir(path) -> None:
    """Flush a directory entry (after a rename in it) to disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _temp_name(final: Path) -> Path:
    """A hidden name next to ``final`` that starts like it and fits any file-name limit."""
    return final.with_name(f".{final.name[:TEMP_STEM_CHARS]}.{os.getpid()}-{secrets.token_hex(4)}{TEMP_SUFFIX}")


@contextlib.contextmanager
def atomic_path(path):
    """Context manager yielding a temporary path to write instead of ``path``.

    On a normal exit the temporary file is fsynced and renamed onto ``path`` (and the directory
    fsynced); if the block raises, the temporary file is removed and ``path`` is untouched.
    A symbolic link at ``path`` is written through (its target is replaced, the link stays);
    anything but a regular file there (a device, a pipe) raises :class:`OutputPathError`.
    The temporary file is created empty (mode from the umask) before the block runs, so a
    writer may open it for writing or replace it; before the rename it gets the permission
    bits of the file it replaces, if there is one (see the module docstring).

    Examples
    --------
    >>> with atomic_path("run.nc") as tmp:           # doctest: +SKIP
    ...     dataset.to_netcdf(tmp)
    """
    final = _real(Path(path))
    if final.exists() and not final.is_file():  # renaming onto /dev/null would replace the device
        raise OutputPathError(f"{str(path)!r} is not a regular file (a device, pipe or socket).")
    tmp = _temp_name(final)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    os.close(fd)
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
            _keep_mode(fd, final)
        finally:
            os.close(fd)
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_dir(final.parent)


#: errors of a full file system (no space, quota exceeded): :func:`write_bytes` names them
_NO_SPACE = {errno.ENOSPC, errno.EDQUOT}


class NoSpaceError(OSError):
    """A write that a full file system refused (``ENOSPC``, ``EDQUOT``): nothing at the final name."""


def _keep_mode(fd: int, final: Path) -> None:
    """Give the open temporary file ``fd`` the permission bits of the file at ``final``, if any."""
    try:
        mode = os.stat(final, follow_symlinks=False).st_mode
    except FileNotFoundError:
        return  # a new file: the umask's mode stays
    os.fchmod(fd, stat.S_IMODE(mode) & 0o777)


def write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_path`).

    A full file system or an exceeded quota (at the write, the flush or the fsync) raises
    :class:`NoSpaceError`, whose message names the path and the size; the temporary file is removed
    and ``path`` keeps what it held before.
    """
    try:
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            fh.write(data)
    except OSError as exc:
        full = no_space(exc, len(data), path)
        if full is None:
            raise
        raise full from None


def no_space(exc: BaseException, size: int, path) -> NoSpaceError | None:
    """The :class:`NoSpaceError` naming ``path`` and ``size`` if ``exc`` is a full file system
    (``ENOSPC``, ``EDQUOT``) and the write left nothing at ``path``; None for any other error."""
    if not isinstance(exc, OSError) or exc.errno not in _NO_SPACE:
        return None
    what = "disk quota exceeded" if exc.errno == errno.EDQUOT else "no space left on device"
    return NoSpaceError(exc.errno, f"{what} writing {size} bytes to {str(path)!r} (nothing was written there)")


def write_text(path, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_path`)."""
    write_bytes(path, text.encode(encoding))
