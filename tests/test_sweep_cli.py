"""``elastocap sweep`` command line."""

import json

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.sweep import load_sweep


def test_cli_run_json_and_resume(tmp_path, capsys):
    store = str(tmp_path / "s")
    rc = main(
        [
            "sweep",
            "selftest",
            "--param",
            "x=linspace:-1:2:4",
            "--param",
            "y=1,10",
            "--set",
            "sleep=0",
            "-o",
            store,
            "--workers",
            "2",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert rc == 1  # x = -1 fails on purpose: exit status 1, the others ran
    assert out["n_total"] == 8 and out["n_run"] == 8 and out["n_failed"] == 2 and out["workers"] == 2
    ds = load_sweep(store)
    np.testing.assert_array_equal(ds.x.values, np.linspace(-1, 2, 4))
    np.testing.assert_array_equal(ds.y.values, [1, 10])
    assert ds.attrs["n_ok"] == 6 and json.loads(ds.attrs["fixed"]) == {"sleep": 0}
    rc = main(["sweep", "--resume", "-o", store, "--workers", "1"])
    table = dict(line.rsplit(None, 1) for line in capsys.readouterr().out.splitlines())
    # nothing to run, but the store still holds the 2 failed points: the status says so
    assert table["already done"] == "8" and table["run now"] == "0" and table["failed"] == "0"
    assert table["failed in store"] == "2" and rc == 1


@pytest.mark.parametrize(
    "argv, match",
    [
        (["sweep", "selftest", "-o", "X"], "--param"),
        (["sweep", "-o", "X"], "FUNCTION is required"),
        (["sweep", "selftest", "--param", "x", "-o", "X"], "NAME=SPEC"),
        (["sweep", "selftest", "--param", "x=1", "--set", "oops", "-o", "X"], "NAME=VALUE"),
        (["sweep", "selftest", "--param", "x=1", "-o", "X", "--retry-failed"], "needs --resume"),
        (["sweep", "selftest", "--param", "x=1", "-o", "X", "--scheduler", "nowhere"], "tcp://HOST:PORT"),
        (["sweep", "selftest", "--param", "x=1", "--points", "pts.json", "-o", "X"], "not both"),
        (["sweep", "selftest", "--points", "missing.json", "-o", "X"], "missing.json"),
        (["sweep", "selftest", "--points", "bad.json", "-o", "X"], "list of parameter dicts"),
        (["sweep", "selftest", "--param", "x=1,2", "--param", "x=3", "-o", "X"], "`--param x` is given twice"),
        (["sweep", "selftest", "--param", "x=1", "--set", "y=1", "--set", "y=2", "-o", "X"], "given twice"),
        (["sweep", "selftest", "--param", "x=1", "-o", ""], "`store` must be a directory name"),
    ],
)
def test_cli_usage_errors(tmp_path, monkeypatch, capsys, argv, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pts.json").write_text('[{"x": 1.0}, {"x": 2.0}]')
    (tmp_path / "bad.json").write_text('{"x": 1.0}')
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "X" / "sweep.json").exists()


def test_cli_scheduler_path(tmp_path, capsys):
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=1, processes=True, threads_per_worker=1, dashboard_address=":0", host="127.0.0.1", silence_logs=50
    ) as c:
        rc = main(
            [
                "sweep",
                "equilibria",
                "--param",
                "gamma=logspace:0:2:3",
                "--param",
                "hinf=2,5,8",
                "-o",
                str(tmp_path / "s"),
                "--scheduler",
                c.scheduler_address,
                "--json",
            ]
        )
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["scheduler"] == c.scheduler_address and out["workers"] == 1 and out["n_run"] == 9
    ds = load_sweep(tmp_path / "s")
    np.testing.assert_allclose(ds.gamma.values, [1, 10, 100], rtol=1e-15)
    # Gamma = 100: three equilibria only inside the folds 6.7086 < H_inf < 8.3427
    np.testing.assert_array_equal(ds.n_equilibria.sel(gamma=100.0).values, [0, 1, 3])
