"""A full disk while a sweep commits or a lab run saves: NoSpaceError, one line, exit 1, the rest kept.

The full disk is simulated by making the writes of the store (its ``os.write``) or of
:func:`elastocap.safe_write.write_bytes` fail with ``ENOSPC``; what was committed before stays,
nothing half-written is left, and a resume with space again completes the sweep.
"""

from __future__ import annotations

import builtins
import errno
import json
import os
from collections import Counter

import pytest

from elastocap import safe_write
from elastocap.cli import main
from elastocap.safe_write import NoSpaceError
from elastocap.sweep import engine, fs, load_sweep, run_sweep
from elastocap.sweep.store import read_manifest

N = 20


class _FullDisk:
    """``os`` for the store's module, but writes to files whose name contains ``full`` fail (ENOSPC)
    once ``allowed`` of them succeeded."""

    def __init__(self, full: str, allowed: int):
        self.full, self.allowed = full, allowed

    def __getattr__(self, name):
        return getattr(os, name)

    def write(self, fd, data):
        if self.full in os.readlink(f"/proc/self/fd/{fd}"):
            if self.allowed <= 0:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            self.allowed -= 1
        return os.write(fd, data)


def _recorded(store) -> Counter:
    return Counter(pid for rec in read_manifest(store)[0] for pid in rec["points"])


def _sweep_argv(store):
    return ["sweep", "selftest", "--param", f"x=linspace:0:1:{N}", "--set", "sleep=0.1", "-o", str(store)]


pytestmark = pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="finds the written file in /proc")


@pytest.mark.parametrize("full", ["shards", "manifest.jsonl"])
def test_a_full_disk_at_a_commit_is_one_line_exit_1_and_the_sweep_resumes(tmp_path, monkeypatch, capsys, full):
    """The shard write, or the manifest line after it, hits a full disk after one commit: the CLI says
    so in one line (exit 1); the first commit stays, no shard or torn line is left of the failed one."""
    store = tmp_path / "s"
    monkeypatch.setattr(engine, "COMMIT_POINTS", 2)  # a commit per batch finished: the first one alone
    monkeypatch.setattr(fs, "os", _FullDisk(full, allowed=1))
    rc = main([*_sweep_argv(store), "--workers", "1", "--batch-size", "2", "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1, err
    assert err[0].startswith("elastocap: error: no space left on device writing ") and str(store) in err[0], err
    assert err[0].endswith("(nothing was written there)")
    monkeypatch.undo()
    records, _ = read_manifest(store)
    assert len(records) == 1  # the commit before the disk was full
    listed = {os.path.basename(r["shard"]) for r in records}
    assert set(os.listdir(store / "shards")) == listed  # no temporary, no unlisted shard
    assert (store / "manifest.jsonl").read_bytes().endswith(b"\n")  # no torn line
    ds = load_sweep(store)
    kept = ds.attrs["n_ok"]
    assert 0 < kept < N and ds.attrs["n_pending"] == N - kept
    report = run_sweep(store=store, resume=True, workers=1, progress=False)
    assert report.complete and report.n_run == N - kept and report.n_damaged == 0
    assert sorted(_recorded(store).values()) == [1] * N


def test_the_api_raises_no_space_error_naming_the_shard(tmp_path, monkeypatch):
    monkeypatch.setattr(fs, "os", _FullDisk("shards", allowed=0))
    with pytest.raises(NoSpaceError, match=r"no space left on device writing \d+ bytes to .*shards") as info:
        run_sweep("selftest", grid={"x": [1.0, 2.0]}, store=tmp_path / "s", workers=1, progress=False)
    assert info.value.errno == errno.ENOSPC
    assert os.listdir(tmp_path / "s" / "shards") == []


def _lab_protocol(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text('steps = ["hold for 2 s"]\n[system]\npreset = "tension-change"\n[run]\nsamples = 4\ncells = 40\n')
    return p


def _full_write_bytes(monkeypatch):
    real_open = builtins.open

    class Full:
        def __init__(self, fh):
            self.fh = fh

        def write(self, data):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.fh.close()

    def full_open(file, mode="r", *args, **kwargs):
        fh = real_open(file, mode, *args, **kwargs)
        return Full(fh) if "w" in mode and str(file).endswith(safe_write.TEMP_SUFFIX) else fh

    monkeypatch.setattr(builtins, "open", full_open)


def test_lab_run_on_a_full_disk_is_one_line_exit_1_and_leaves_nothing(tmp_path, monkeypatch, capsys):
    """``lab run -o r.nc`` used to let the NetCDF library write the file itself: a full disk was
    whatever HDF5 made of it.  The file is now serialised in memory and written by write_bytes."""
    protocol = _lab_protocol(tmp_path)
    out = tmp_path / "out" / "r.nc"
    out.parent.mkdir()
    _full_write_bytes(monkeypatch)
    rc = main(["lab", "run", str(protocol), "-o", str(out)])
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert rc == 1 and len(err) == 1, err
    assert "no space left on device" in err[0] and str(out) in err[0], err
    assert os.listdir(out.parent) == []  # neither the file nor its temporary
    # what was computed is not lost with the file: the run's table is printed, saying it was not saved
    assert "force [mN]" in captured.out and f"NOT written to {out}" in captured.out, captured.out
    rc = main(["lab", "run", str(protocol), "-o", str(out), "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert rc == 1 and summary["output"] is None and "no space left on device" in summary["output_error"]
    assert summary["completed"] and summary["steps"], summary
    monkeypatch.undo()
    assert main(["lab", "run", str(protocol), "-o", str(out)]) == 0  # with space: the same command works
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds["force"].attrs["units"] == "N" and float(ds["time"].values[-1]) == pytest.approx(2.0)
