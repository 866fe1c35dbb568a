"""Atomic writes and up-front output checks (elastocap.safe_write), and SIGKILL during a write."""

import contextlib
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from elastocap.safe_write import (
    TEMP_SUFFIX,
    OutputPathError,
    atomic_path,
    check_output_dir,
    check_output_file,
    write_text,
)


def _leftovers(directory):
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(TEMP_SUFFIX))


def test_atomic_path_renames_when_complete_and_keeps_the_old_file_on_error(tmp_path):
    final = tmp_path / "out.txt"
    write_text(final, "old")
    with pytest.raises(RuntimeError):
        with atomic_path(final) as tmp:
            assert tmp.parent == tmp_path and tmp.name.startswith(".out.txt.")
            tmp.write_text("half")
            raise RuntimeError("killed half-way")
    assert final.read_text() == "old" and _leftovers(tmp_path) == []
    with atomic_path(final) as tmp:
        tmp.write_text("new")
        assert final.read_text() == "old"  # nothing at the final name changes before the rename
    assert final.read_text() == "new" and _leftovers(tmp_path) == []


def test_the_longest_allowed_name_can_be_written(tmp_path):
    final = tmp_path / ("x" * 252 + ".nc")  # 255 bytes: its temporary name must fit as well
    check_output_file(final)
    write_text(final, "data")
    assert final.read_text() == "data" and _leftovers(tmp_path) == []


def test_atomic_files_get_the_umask_mode_not_the_private_temp_mode(tmp_path):
    old = os.umask(0o022)
    try:
        write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o644


@pytest.mark.parametrize("mode", [0o600, 0o640, 0o755])
def test_replacing_a_file_keeps_its_mode_also_through_a_link(tmp_path, mode):
    old = os.umask(0o022)
    try:
        plain = tmp_path / "plain.txt"
        plain.write_text("old")
        plain.chmod(mode)
        write_text(plain, "new")
        target, link = tmp_path / "target.nc", tmp_path / "link.nc"
        target.write_text("old")
        target.chmod(mode)
        link.symlink_to(target)
        with atomic_path(link) as tmp:  # as a NetCDF writer would: the temporary replaced, not opened
            os.unlink(tmp)
            Path(tmp).write_text("new")
    finally:
        os.umask(old)
    assert plain.read_text() == "new" and stat.S_IMODE(plain.stat().st_mode) == mode
    assert link.is_symlink() and target.read_text() == "new"  # the target is replaced, the link stays
    assert stat.S_IMODE(target.stat().st_mode) == mode and _leftovers(tmp_path) == []


def test_new_files_follow_the_umask_and_set_id_bits_are_not_carried_over(tmp_path):
    old = os.umask(0o027)
    try:
        write_text(tmp_path / "new.txt", "x")
        setuid = tmp_path / "setuid"
        setuid.write_text("old")
        setuid.chmod(0o4755)
        write_text(setuid, "new")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.txt").stat().st_mode) == 0o640
    assert stat.S_IMODE(setuid.stat().st_mode) == 0o755


@pytest.mark.parametrize(
    "make, path, reason",
    [
        (lambda d: None, "no/such/dir/x.nc", "does not exist"),
        (lambda d: (d / "dir.png").mkdir(), "dir.png", "is a directory"),
        (lambda d: (d / "file").write_text(""), "file/x.nc", "is not a directory"),
        (lambda d: None, "/proc/x.nc", "cannot create files"),
        (lambda d: None, "", "must be a file name"),
        (lambda d: None, "x" * 300 + ".nc", "longer than the 255 bytes"),
    ],
)
def test_check_output_file_names_path_and_reason(tmp_path, make, path, reason):
    make(tmp_path)
    target = path if path.startswith("/") or not path else str(tmp_path / path)
    with pytest.raises(OutputPathError, match=reason) as err:
        check_output_file(target, what="-o/--output")
    assert str(err.value).startswith("-o/--output") and "\n" not in str(err.value)
    assert _leftovers(tmp_path) == []  # the probe file is gone


def test_devices_and_pipes_are_refused_and_links_written_through(tmp_path):
    """Renaming onto /dev/null as root would replace the device with a file: never do that."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OutputPathError, match="not a regular file"):
        check_output_file(fifo)
    with pytest.raises(OutputPathError, match="not a regular file"):
        with atomic_path(fifo):
            pass
    assert stat.S_ISFIFO(fifo.stat().st_mode) and _leftovers(tmp_path) == []
    target, link = tmp_path / "target.txt", tmp_path / "link.txt"
    target.write_text("old")
    link.symlink_to(target)
    assert check_output_file(link) == target
    write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"


def test_check_output_dir(tmp_path):
    (tmp_path / "file").write_text("")
    assert check_output_dir(tmp_path / "new") == tmp_path / "new" and not (tmp_path / "new").exists()
    with pytest.raises(OutputPathError, match="exists and is not a directory"):
        check_output_dir(tmp_path / "file")
    with pytest.raises(OutputPathError, match="does not exist"):
        check_output_dir(tmp_path / "a" / "b")
    with pytest.raises(OutputPathError, match="cannot create files"):
        check_output_dir("/proc/x")


# ----------------------------------------------------------------------------- SIGKILL during a write
# One child imports the package once and forks one process per writer.  Each pauses inside its
# atomic write (after the data went to the temporary file, just before the rename) and is killed
# there by the test: the final name must not exist, and an older file at the final name must
# survive untouched.  A writer that wrote to the final name directly would fail this test: it
# never reaches the pause, or leaves its partial file behind.
_CHILD = """
import os, sys, time
import elastocap.safe_write as sw
import elastocap.cli, elastocap.dynamics, elastocap.lab.files, elastocap.paper, elastocap.sweep.store
import elastocap.figures as figs
from elastocap.figures.style import new_figure
import xarray, matplotlib.figure

def paused_replace(src, dst, src_dir_fd=None, dst_dir_fd=None):
    marker = os.environ["MARKER"]
    size = os.stat(src, dir_fd=src_dir_fd).st_size
    if src_dir_fd is not None:  # a sweep store writes relative to its directory's descriptor
        src = os.path.join(os.readlink(f"/proc/self/fd/{src_dir_fd}"), src)
    with open(marker + ".tmp", "w") as fh:
        fh.write(f"{os.getpid()}\\n{src}\\n{size}")
    os.rename(marker + ".tmp", marker)
    time.sleep(60)

def tiny(name, quick=False):
    fig, ax = new_figure()
    ax.plot([0, 1], [0, 1])
    return fig

sw.os.replace = paused_replace
figs.make_figure = tiny
elastocap.paper.CLAIMS = []
main = elastocap.cli.main
writers = {
    "simulate": lambda out: main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-4",
                                  "--cells", "20", "-o", out]),
    "lab": lambda out: main(["lab", "run", out + ".toml", "-o", out]),
    "figure": lambda out: main(["figure", "2a", "-o", out]),
    "sweep": lambda out: elastocap.sweep.store.SweepStore.create(
        out, elastocap.sweep.spec.SweepSpec("selftest", axes={"x": [1.0, 2.0]})),
    "paper": lambda out: elastocap.paper.reproduce(out, figures=[]),
}
children = []
for name, out, marker in zip(sys.argv[1::3], sys.argv[2::3], sys.argv[3::3]):
    pid = os.fork()
    if pid == 0:
        os.environ["MARKER"] = marker
        try:
            writers[name](out)
        finally:
            os._exit(3)
    children.append(pid)
for pid in children:
    os.waitpid(pid, 0)
"""

#: writer -> (output given to it, file that must not appear at its final name)
_WRITERS = {
    "simulate": ("out.nc", "out.nc"),
    "lab": ("out.nc", "out.nc"),
    "figure": ("out.svg", "out.svg"),
    "sweep": ("store", "store/sweep.json"),
    "paper": ("paper", "paper/index.html"),
}


def test_sigkill_during_any_write_leaves_no_file_at_the_final_name(tmp_path):
    args = []
    for name, (out, _) in _WRITERS.items():
        d = tmp_path / name
        d.mkdir()
        args += [name, str(d / out), str(d / "paused")]
    (tmp_path / "lab" / "out.nc.toml").write_text(
        'steps = ["hold for 0.01 s"]\n[system]\npreset = "experiment-2"\n[run]\nsamples = 2\ncells = 20\n'
    )
    (tmp_path / "paper" / "paper").mkdir()
    (tmp_path / "paper" / "paper" / "index.html").write_text("previous page")  # must survive the kill
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    pids = []
    try:
        deadline = time.monotonic() + 60
        for name, (_out, final) in _WRITERS.items():
            marker = tmp_path / name / "paused"
            while not marker.exists():
                assert proc.poll() is None, f"{name}: ended before writing: {proc.stderr.read().decode()}"
                assert time.monotonic() < deadline, f"{name}: never reached the atomic rename"
                time.sleep(0.02)
            pid, tmp, size = marker.read_text().split("\n")
            pids.append(int(pid))
            os.kill(int(pid), signal.SIGKILL)
            final = tmp_path / name / final
            assert os.path.dirname(tmp) == str(final.parent) and int(size) > 0, name
            if name == "paper":
                assert final.read_text() == "previous page"
            else:
                assert not final.exists(), f"{name}: a killed write left {final}"
        proc.wait(timeout=20)
    finally:
        for pid in pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_cli_output_paths_are_checked_before_computing(tmp_path, monkeypatch, capsys):
    from elastocap import dynamics
    from elastocap.cli import main

    def no_computation(*args, **kwargs):
        raise AssertionError("computed before the output path was checked")

    monkeypatch.setattr(dynamics, "simulate", no_computation)
    (tmp_path / "dir.nc").mkdir()
    (tmp_path / "dir.png").mkdir()
    (tmp_path / "file").write_text("x")
    (tmp_path / "p.toml").write_text('steps = ["hold for 1 s"]\n[system]\npreset = "experiment-2"\n')
    for argv in (
        ["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1", "-o", "/no/such/dir/x.nc"],
        ["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1", "-o", str(tmp_path / "dir.nc")],
        ["lab", "run", str(tmp_path / "p.toml"), "-o", str(tmp_path)],
        ["lab", "run", str(tmp_path / "p.toml"), "-o", "/proc/x.nc"],
        ["figure", "2a", "-o", str(tmp_path / "dir.png")],
        ["paper", "-o", str(tmp_path / "file"), "--only", "2a"],
        ["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1", "-o", ""],  # not "no -o"
        ["lab", "run", str(tmp_path / "p.toml"), "-o", ""],
        ["sweep", "selftest", "--param", "x=1,2", "-o", "/proc/x"],
        ["sweep", "selftest", "--param", "x=1,2", "-o", str(tmp_path / "file")],
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("elastocap: error: ") and len(err.splitlines()) == 1, (argv, err)
        assert "Traceback" not in err
    assert json.dumps(sorted(p.name for p in tmp_path.iterdir())) == '["dir.nc", "dir.png", "file", "p.toml"]'
