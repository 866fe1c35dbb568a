"""Sweep inputs refused before anything starts (exit 2 naming what is wrong), parameters passed through.

* every task takes the parameters of the function it runs, checked against its signature
  before the store is created;
* a ``--points`` file nested too deeply, a read-only store: exit status 2 naming the file or path;
* a batched task (arrays in, arrays out) gives the numbers its point-by-point twin gives.
"""

import errno
import os

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.sweep import load_sweep, run_sweep
from elastocap.sweep.tasks import TASKS


def _run(argv, store):
    return main(["sweep", *argv, "-o", str(store), "--workers", "1", "--no-progress", "--json"])


def test_equilibria_takes_adhesion_and_gives_the_statics_numbers(tmp_path, capsys):
    from elastocap import statics

    store = tmp_path / "s"
    assert _run(["equilibria", "--param", "gamma=10,100", "--param", "hinf=5,8", "--set", "adhesion=0.1"], store) == 0
    ds = load_sweep(store)
    for g in (10.0, 100.0):
        for h in (5.0, 8.0):
            eqs = statics.equilibria(g, h, adhesion=0.1)
            point = ds.sel(gamma=g, hinf=h)
            assert int(point.n_equilibria) == len(eqs)
            for k, e in enumerate(eqs):
                assert float(point[f"force_{k}"]) == pytest.approx(e.force, rel=1e-12)
    dry = [e.force for e in statics.equilibria(100.0, 5.0)]
    wet = [float(ds.sel(gamma=100.0, hinf=5.0)[f"force_{k}"]) for k in range(len(dry))]
    assert not np.allclose(wet, dry, rtol=1e-6)  # the adhesion did reach the solver


@pytest.mark.parametrize(
    "task, allowed, not_allowed",
    [
        ("equilibria", {"gamma", "hinf", "adhesion", "bending", "edge"}, {"hinf0", "physics"}),
        (
            "simulate",
            {"gamma", "hinf", "t_end", "film", "adhesion", "bending", "rtol", "atol", "mesh", "stop_hinf"},
            {"times", "controls", "progress", "initial", "options", "physics"},
        ),
        ("detachment", {"gamma", "hinf", "n_scan"}, {"hinf0"}),
        ("selftest", {"x", "y", "sleep", "crash"}, set()),
    ],
)
def test_each_task_takes_the_parameters_of_its_function(task, allowed, not_allowed):
    from elastocap.sweep.tasks import task_parameters

    required, optional = task_parameters(TASKS[task])
    assert allowed <= set(required) | set(optional) and not (not_allowed & (set(required) | set(optional)))


@pytest.mark.parametrize(
    "argv, match",
    [
        (
            ["equilibria", "--param", "gamma=10", "--param", "hinf=5", "--set", "adhesoin=0.1"],
            "unknown parameter `adhesoin`; allowed: gamma, hinf, adhesion",
        ),
        (
            ["equilibria", "--param", "gamma=10", "--param", "hinf=5", "--param", "bogus=1,2"],
            "unknown parameter `bogus`",
        ),
        (["simulate", "--param", "gamma=10", "--param", "hinf=5"], "parameter `t_end` is missing"),
        (
            ["simulate", "--param", "gamma=10", "--param", "hinf=5", "--set", "t_end=1", "--set", "times=1"],
            "unknown parameter `times`",
        ),
        (["detachment", "--param", "gamma=10", "--param", "hinf0=5"], "unknown parameter `hinf0`"),
        (["selftest", "--param", "y=1,2"], "parameter `x` is missing"),
    ],
)
def test_parameters_a_task_does_not_take_are_refused_before_the_store_exists(tmp_path, capsys, argv, match):
    store = tmp_path / "s"
    assert _run(argv, store) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.splitlines()) == 1 and not store.exists()


def test_a_list_sweep_checks_every_point_for_the_required_parameters(tmp_path):
    with pytest.raises(ValueError, match="parameter `x` is missing at point"):
        run_sweep("selftest", points=[{"x": 1.0}, {"y": 2.0}], store=tmp_path / "s", workers=1)
    assert not (tmp_path / "s").exists()
    from elastocap.sweep.tasks import check_arguments

    check_arguments("selftest", ["x", "y"])  # the names alone are fine


def test_a_deeply_nested_points_file_is_bad_input_naming_the_option(tmp_path, capsys):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    assert _run(["selftest", "--points", str(deep)], tmp_path / "s") == 2
    err = capsys.readouterr().err
    assert "`--points`" in err and "nested too deeply" in err and len(err.splitlines()) == 1
    (tmp_path / "nested.json").write_text('[{"x": [1, 2]}]')
    assert _run(["selftest", "--points", str(tmp_path / "nested.json")], tmp_path / "s") == 2
    assert "`--points`" in capsys.readouterr().err


def _read_only(store, monkeypatch):
    """Make every write into ``store`` fail as on a read-only store (root ignores file modes)."""
    real_open, real_mkdir = os.open, os.mkdir
    inside = str(store.resolve())
    writes = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_TRUNC

    def in_store(path, dir_fd):
        if dir_fd is not None:
            return os.path.realpath(f"/proc/self/fd/{dir_fd}").startswith(inside)
        return os.path.realpath(os.fspath(path)).startswith(inside)

    def fake_open(path, flags, mode=0o777, *, dir_fd=None):
        if flags & writes and in_store(path, dir_fd):
            raise PermissionError(errno.EACCES, "Permission denied", os.fspath(path))
        return real_open(path, flags, mode, dir_fd=dir_fd)

    def fake_mkdir(path, mode=0o777, *, dir_fd=None):
        if in_store(path, dir_fd):
            raise PermissionError(errno.EACCES, "Permission denied", os.fspath(path))
        return real_mkdir(path, mode, dir_fd=dir_fd)

    monkeypatch.setattr(os, "open", fake_open)
    monkeypatch.setattr(os, "mkdir", fake_mkdir)


def test_a_read_only_store_on_resume_is_bad_input_naming_the_path(tmp_path, monkeypatch, capsys):
    store = tmp_path / "s"
    assert _run(["selftest", "--param", "x=1,2,3", "--set", "sleep=0"], store) == 0
    (store / "manifest.jsonl").write_bytes((store / "manifest.jsonl").read_bytes().splitlines(True)[0])
    capsys.readouterr()
    with monkeypatch.context() as m:
        _read_only(store, m)
        rc = main(["sweep", "--resume", "-o", str(store), "--workers", "1", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and str(store) in err and "Permission denied" in err and len(err.splitlines()) == 1
    (tmp_path / "new").mkdir()
    with monkeypatch.context() as m:  # a new store there is refused the same way
        _read_only(tmp_path / "new", m)
        assert _run(["selftest", "--param", "x=1"], tmp_path / "new") == 2
    assert str(tmp_path / "new") in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="file modes do not stop root (the test above covers it)")
def test_a_store_made_read_only_by_its_modes(tmp_path, capsys):
    store = tmp_path / "s"
    assert _run(["selftest", "--param", "x=1,2,3"], store) == 0
    (store / "manifest.jsonl").write_bytes((store / "manifest.jsonl").read_bytes().splitlines(True)[0])
    capsys.readouterr()
    entries = [store, *store.rglob("*")]
    for p in entries:
        p.chmod(0o555 if p.is_dir() else 0o444)
    try:
        rc = main(["sweep", "--resume", "-o", str(store), "--no-progress"])
    finally:
        for p in entries:
            p.chmod(0o755 if p.is_dir() else 0o644)
    err = capsys.readouterr().err
    assert rc == 2 and str(store) in err and len(err.splitlines()) == 1


def test_a_batched_task_gives_the_numbers_of_its_point_by_point_twin(tmp_path, capsys):
    grid = ["--param", "x=linspace:-1:2:7", "--param", "y=1,10"]
    assert _run(["selftest", *grid], tmp_path / "one") == 1  # x = -1 fails on purpose
    assert _run(["selftest_batched", *grid, "--batch-size", "5"], tmp_path / "many") == 1
    a, b = load_sweep(tmp_path / "one"), load_sweep(tmp_path / "many")
    np.testing.assert_array_equal(a.status.values, b.status.values)
    ok = a.status.values == "ok"
    for k in ("sum", "product", "sin_x"):
        np.testing.assert_array_equal(a[k].values[ok], b[k].values[ok])
        assert np.isnan(b[k].values[~ok]).all()
    assert all("x < 0" in e for e in b.error.values[~ok])
    # a batch whose vectorised call raises is run point by point: the same numbers again
    assert _run(["selftest_batched", *grid, "--set", "fail_batch=1", "--batch-size", "4"], tmp_path / "iso") == 1
    c = load_sweep(tmp_path / "iso")
    np.testing.assert_array_equal(c["sum"].values[ok], a["sum"].values[ok])
