"""A full disk is a clean error: one line, exit status 1, nothing at the final name.

``simulate -o run.nc`` on a 200 kB tmpfs used to crash the process (exit 139) inside the HDF5
close.  The NetCDF file is now serialised in memory and written through
:func:`elastocap.safe_write.write_bytes`, which turns ``ENOSPC`` and ``EDQUOT`` (at the write, the
flush or the fsync) into :class:`~elastocap.safe_write.NoSpaceError`.  The tests simulate the full
disk by making the write fail (a tmpfs cannot be mounted in the tests); the real 200 kB tmpfs was
checked by hand: exit 1, "no space left on device writing 2115183 bytes to '/mnt/x/run.nc'
(nothing was written there)", the directory empty.
"""

from __future__ import annotations

import builtins
import errno
import os

import pytest

from elastocap import safe_write
from elastocap.cli import main
from elastocap.safe_write import NoSpaceError, write_bytes


class _FailingFile:
    """A file whose writes fail with ``code`` (only for the temporary files of safe_write)."""

    def __init__(self, fh, code):
        self.fh, self.code = fh, code

    def write(self, data):
        raise OSError(self.code, os.strerror(self.code))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.fh.close()


def _full_disk(monkeypatch, code=errno.ENOSPC):
    real_open = builtins.open

    def full_open(file, mode="r", *args, **kwargs):
        fh = real_open(file, mode, *args, **kwargs)
        return _FailingFile(fh, code) if "w" in mode and str(file).endswith(safe_write.TEMP_SUFFIX) else fh

    monkeypatch.setattr(builtins, "open", full_open)


@pytest.mark.parametrize(
    "code, words", [(errno.ENOSPC, "no space left on device"), (errno.EDQUOT, "disk quota exceeded")]
)
def test_write_bytes_names_a_full_disk_and_keeps_the_old_file(code, words, tmp_path, monkeypatch):
    path = tmp_path / "out.bin"
    path.write_bytes(b"before")
    _full_disk(monkeypatch, code)
    with pytest.raises(NoSpaceError, match=f"{words} writing 5 bytes to") as info:
        write_bytes(path, b"after")
    assert info.value.errno == code and isinstance(info.value, OSError)
    assert path.read_bytes() == b"before" and os.listdir(tmp_path) == ["out.bin"]


def test_a_full_disk_at_the_fsync_is_named_too(tmp_path, monkeypatch):
    def no_space(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(safe_write.os, "fsync", no_space)
    with pytest.raises(NoSpaceError, match="no space left on device"):
        write_bytes(tmp_path / "out.bin", b"data")
    assert os.listdir(tmp_path) == []


def test_other_write_errors_pass_through_unchanged(tmp_path, monkeypatch):
    _full_disk(monkeypatch, errno.EIO)
    with pytest.raises(OSError) as info:
        write_bytes(tmp_path / "out.bin", b"data")
    assert info.value.errno == errno.EIO and not isinstance(info.value, NoSpaceError)


def test_simulate_on_a_full_disk_is_one_line_exit_1_and_leaves_nothing(tmp_path, monkeypatch, capsys):
    _full_disk(monkeypatch)
    out = tmp_path / "run.nc"
    rc = main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-3", "--cells", "20", "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1, err
    assert "no space left on device" in err[0] and str(out) in err[0], err
    assert os.listdir(tmp_path) == []  # neither the file nor its temporary
