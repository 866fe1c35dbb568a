"""File operations confined to one sweep store directory: never through a link, never out of it.

A store may come from someone else (a copy, an archive), so its entries are untrusted: a
``shards`` that is a symbolic link to another directory would make the clean-up after a kill
delete that directory's files, a ``manifest.jsonl`` hard-linked to a file elsewhere would make
every append change that file too.  :class:`StoreDir` therefore

* opens the store directory once (the path the user named may itself be a link: the user
  chose it) and reaches every entry *relative to that descriptor* with ``O_NOFOLLOW``
  (``os.open(..., dir_fd=...)``, ``os.rename(..., src_dir_fd=..., dst_dir_fd=...)``), so that no
  operation ever resolves a link inside the store;
* refuses, before anything is read or written (:meth:`StoreDir.audit`), a store that holds a
  symbolic link, a device, pipe or socket, a directory where a file belongs (or in ``shards/``),
  an entry on another file system (a mount point), or a manifest with more than one hard link:
  :class:`UnsafeStoreError`, a ``ValueError`` (exit status 2 on the command line);
* accepts as file names inside ``shards/`` and ``damaged/`` only plain names
  (:data:`SHARD_NAME`): never ``..``, a separator, an absolute path or an empty name.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import re
import secrets
import stat
from pathlib import Path

from ..safe_write import no_space

__all__ = ["StoreDir", "UnsafeStoreError", "SHARD_NAME", "is_shard_name"]

#: a file name a shard may have: letters, digits, ``_`` and ``-`` (at most 64), then ``.nc``
SHARD_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]{0,63}\.nc")
#: a temporary file left by a killed write (``.NAME.PID-HEX.tmp``, as :mod:`elastocap.safe_write` names them)
TEMP_NAME = re.compile(r"\.[A-Za-z0-9_.-]{1,80}\.[0-9]+-[0-9a-f]+\.tmp")
#: the subdirectories of a store
SUBDIRS = ("shards", "damaged")

_NOFOLLOW = os.O_NOFOLLOW | os.O_CLOEXEC
_READ = os.O_RDONLY | _NOFOLLOW | os.O_NONBLOCK  # a FIFO opens without blocking and is then refused


class UnsafeStoreError(ValueError):
    """A store entry that is a link, a special file or leads out of the store: refused, nothing touched."""


def is_shard_name(name) -> bool:
    """True if ``name`` is a plain shard file name (see :data:`SHARD_NAME`)."""
    return isinstance(name, str) and SHARD_NAME.fullmatch(name) is not None


def _kind(mode: int) -> str:
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISREG(mode):
        return "a file"
    return "a device, pipe or socket"


class StoreDir:
    """The directory of one store, every entry reached relative to its descriptor.

    Parameters
    ----------
    path : path
        The store directory (it must exist).
    files : sequence of str
        Names at the top level that must be regular files if present.
    in_place : sequence of str
        Of those, the files written in place (appended, truncated): they must have one link.
    """

    def __init__(self, path, files=(), in_place=()):
        self.path = Path(path)
        self.files, self.in_place = tuple(files), tuple(in_place)
        self.fd = os.open(self.path, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
        self._dev = os.fstat(self.fd).st_dev
        self._subs: dict[str, int] = {}

    # ------------------------------------------------------------ descriptors
    def close(self) -> None:
        for fd in [*self._subs.values(), self.fd]:
            with contextlib.suppress(OSError):
                os.close(fd)
        self._subs.clear()
        self.fd = -1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def where(self, name: str, sub: str | None = None) -> str:
        """The entry's path as a user reads it (for messages)."""
        return str(self.path / sub / name if sub else self.path / name)

    def _refuse(self, rel: str, what: str) -> UnsafeStoreError:
        return UnsafeStoreError(
            f"sweep store {str(self.path)!r} is refused, nothing in it was touched: "
            f"{rel} {what}; a store holds only its own regular files and directories "
            "(copy it without links, e.g. `cp -rL`, or start a new store)."
        )

    def dir_fd(self, sub: str | None, create: bool = False) -> int:
        """Descriptor of the store or of its subdirectory ``sub`` (never through a link)."""
        if sub is None:
            return self.fd
        if sub not in SUBDIRS:
            raise ValueError(f"not a store subdirectory: {sub!r}")
        if sub not in self._subs:
            if create:
                with contextlib.suppress(FileExistsError):
                    os.mkdir(sub, 0o777, dir_fd=self.fd)
            try:
                fd = os.open(sub, os.O_RDONLY | os.O_DIRECTORY | _NOFOLLOW, dir_fd=self.fd)
            except OSError as exc:
                if exc.errno in (errno.ELOOP, errno.ENOTDIR):
                    raise self._refuse(f"{sub}/", "is not a directory of the store (a link or a file)") from None
                raise
            if os.fstat(fd).st_dev != self._dev:
                os.close(fd)
                raise self._refuse(f"{sub}/", "is on another file system (a mount point)")
            self._subs[sub] = fd
        return self._subs[sub]

    def lstat(self, name: str, sub: str | None = None):
        """``lstat`` of an entry, or None if it does not exist (a missing subdirectory too)."""
        if sub is not None and self.lstat(sub) is None:
            return None
        try:
            return os.stat(name, dir_fd=self.dir_fd(sub), follow_symlinks=False)
        except FileNotFoundError:
            return None

    def exists(self, name: str, sub: str | None = None) -> bool:
        return self.lstat(name, sub) is not None

    def listdir(self, sub: str | None = None) -> list[str]:
        """Names in the store or in ``sub`` (empty if ``sub`` does not exist)."""
        if sub is not None and self.lstat(sub) is None:
            return []
        return sorted(os.listdir(self.dir_fd(sub)))

    # ------------------------------------------------------------ the audit
    def audit(self) -> None:
        """Refuse (:class:`UnsafeStoreError`) a store with any entry that could lead out of it.

        Checked without following anything: every top-level entry, and every entry of
        ``shards/`` and ``damaged/``.  Unknown regular files and directories at the top level
        are allowed (and never touched); links, devices, pipes and sockets are not, anywhere.
        """
        for name in self.listdir():
            st = self.lstat(name)
            if st is None:  # removed meanwhile
                continue
            kind = _kind(st.st_mode)
            if stat.S_ISLNK(st.st_mode) or kind == "a device, pipe or socket":
                raise self._refuse(name, f"is {kind}")
            if st.st_dev != self._dev:
                raise self._refuse(name, "is on another file system (a mount point)")
            if name in self.files and not stat.S_ISREG(st.st_mode):
                raise self._refuse(name, f"is {kind}, not a file")
            if name in self.in_place and st.st_nlink != 1:
                raise self._refuse(
                    name,
                    f"has {st.st_nlink} hard links: appending to it would change the same file under its other names",
                )
            if name in SUBDIRS:
                if not stat.S_ISDIR(st.st_mode):
                    raise self._refuse(f"{name}/", f"is {kind}, not a directory")
                self._audit_sub(name)

    def _audit_sub(self, sub: str) -> None:
        for name in self.listdir(sub):
            st = self.lstat(name, sub)
            if st is None:
                continue
            if not stat.S_ISREG(st.st_mode):
                raise self._refuse(f"{sub}/{name}", f"is {_kind(st.st_mode)}, not a file")
            if st.st_dev != self._dev:
                raise self._refuse(f"{sub}/{name}", "is on another file system (a mount point)")

    # ------------------------------------------------------------ reading
    def open_regular(self, name: str, sub: str | None, flags: int, mode: int = 0o666) -> int:
        """``os.open`` an entry with ``O_NOFOLLOW``; refuse it unless it is a regular file."""
        try:
            fd = os.open(name, flags | _NOFOLLOW | os.O_NONBLOCK, mode, dir_fd=self.dir_fd(sub))
        except OSError as exc:
            if exc.errno in (errno.ELOOP, errno.ENXIO, errno.EISDIR):
                raise self._refuse(f"{sub}/{name}" if sub else name, "is not a regular file") from None
            raise
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_dev != self._dev:
            os.close(fd)
            raise self._refuse(f"{sub}/{name}" if sub else name, "is not a regular file of the store")
        if name in self.in_place and sub is None and flags & (os.O_WRONLY | os.O_RDWR) and st.st_nlink != 1:
            os.close(fd)
            raise self._refuse(name, f"has {st.st_nlink} hard links")
        return fd

    def read(self, name: str, sub: str | None = None) -> bytes:
        """The whole content of a regular file of the store."""
        fd = self.open_regular(name, sub, os.O_RDONLY)
        try:
            chunks = []
            while chunk := os.read(fd, 1 << 20):
                chunks.append(chunk)
            return b"".join(chunks)
        finally:
            os.close(fd)

    def size(self, name: str, sub: str | None = None) -> int | None:
        st = self.lstat(name, sub)
        return None if st is None else st.st_size

    # ------------------------------------------------------------ writing
    def write_atomic(self, name: str, data: bytes, sub: str | None = None, *, replace: bool = True) -> None:
        """Write ``data`` to a temporary file, fsync it and rename it onto ``name`` (then fsync the directory).

        With ``replace=False`` an existing ``name`` raises ``FileExistsError`` (nothing written).
        The new file's mode follows the umask.
        """
        dfd = self.dir_fd(sub, create=True)
        if not replace and self.exists(name, sub):
            raise FileExistsError(errno.EEXIST, "exists", self.where(name, sub))
        tmp = f".{name[:80]}.{os.getpid()}-{secrets.token_hex(4)}.tmp"
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, 0o666, dir_fd=dfd)
        try:
            try:
                view = memoryview(data)
                while view:
                    view = view[os.write(fd, view) :]
                os.fsync(fd)
            finally:
                os.close(fd)
            os.replace(tmp, name, src_dir_fd=dfd, dst_dir_fd=dfd)
        except BaseException as exc:
            with contextlib.suppress(OSError):
                os.unlink(tmp, dir_fd=dfd)
            full = no_space(exc, len(data), self.where(name, sub))
            if full is not None:
                raise full from None
            raise
        os.fsync(dfd)

    def append(self, name: str, data: bytes) -> None:
        """Append ``data`` to a top-level file (created if missing), then fsync it.

        A write that fails leaves the file as it was (cut back to its former size); a full file
        system raises :class:`~elastocap.safe_write.NoSpaceError`.
        """
        fd = self.open_regular(name, None, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
        try:
            size = os.fstat(fd).st_size
            try:
                view = memoryview(data)
                while view:
                    view = view[os.write(fd, view) :]
                os.fsync(fd)
            except OSError as exc:
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, size)  # no torn line left behind
                full = no_space(exc, len(data), self.where(name))
                if full is not None:
                    raise full from None
                raise
        finally:
            os.close(fd)

    def truncate(self, name: str, size: int) -> None:
        """Cut a top-level file to ``size`` bytes (a torn last line), then fsync it."""
        fd = self.open_regular(name, None, os.O_WRONLY)
        try:
            os.ftruncate(fd, size)
            os.fsync(fd)
        finally:
            os.close(fd)

    def unlink(self, name: str, sub: str | None = None) -> None:
        """Remove a file of the store (a link would only lose its own name: nothing is followed)."""
        os.unlink(name, dir_fd=self.dir_fd(sub))

    def move(self, name: str, src: str, dst: str) -> str:
        """Move ``src/name`` to ``dst/`` (created if needed) under a name not taken yet; return that name."""
        dfd = self.dir_fd(dst, create=True)
        stem, k, new = name[:-3] if name.endswith(".nc") else name, 1, name
        while self.exists(new, dst):
            new, k = f"{stem}-{k}.nc", k + 1
        os.rename(name, new, src_dir_fd=self.dir_fd(src), dst_dir_fd=dfd)
        os.fsync(dfd)
        return new

    def lock(self, name: str) -> int:
        """An exclusive ``flock`` on file ``name`` (created if missing); ``ValueError`` if it is held."""
        fd = self.open_regular(name, None, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ValueError(f"sweep store {str(self.path)!r} is in use by another running sweep.") from None
        return fd

    def probe_writable(self, subs=("shards",)) -> None:
        """Create and remove a file in the store and in ``subs``: ``OSError`` if the store is read-only."""
        for sub in (None, *subs):
            dfd = self.dir_fd(sub, create=sub is not None)
            probe = f".elastocap-probe-{secrets.token_hex(6)}.tmp"
            fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, 0o600, dir_fd=dfd)
            os.close(fd)
            with contextlib.suppress(OSError):
                os.unlink(probe, dir_fd=dfd)
